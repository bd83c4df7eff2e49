// radsim_bench: the benchmarks of `radsim bench`, as a program of their own.
//   radsim_bench solvers|views|switches|effort|scaling|direct|all [--out DIR] [--radiance DIR]
#include <string>

#include "cli/commands.h"

int main(int argc, char** argv) {
    radsim::BenchOptions b;
    if (argc > 1) b.what = argv[1];
    for (int i = 2; i + 1 < argc; ++i) {
        if (std::string(argv[i]) == "--out") b.out = argv[i + 1];
        if (std::string(argv[i]) == "--radiance") b.radiance = argv[i + 1];
    }
    return radsim::run_bench(b);
}
