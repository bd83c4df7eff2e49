// The studies of `radsim bench` (radsim-bench): run time against error of the
// solvers, sensors and views, one file per study (bench_*.cpp).
#pragma once
#include <string>
#include <vector>

namespace radsim {

struct BenchOptions {
    std::string what =
        "all";  // solvers | views | switches | effort | scaling | direct | sensors | rooms | all
    std::string out = "bench-out";
    std::string radiance;  // directory of Radiance's binaries (rtrace, oconv) for `effort`
    std::vector<std::string>
        scenes;  // bundled scenes for `effort` and `scaling` (empty: their defaults)
    std::vector<int> rooms{1, 2, 4, 8};  // `rooms`: building sizes, in rooms
    double tolerance =
        0;  // `switches`: run at this --tolerance instead of each scene's (0: the scene's)
    // `sensors`: every length of the scenes times this (their illuminance is
    // the same where emission is given per area), and `defaults`: without
    // their max_patch_area (the patch size radsim chooses).
    double scale = 1;
    bool defaults = false;
    bool hierarchical = false;  // `sensors`: solve with --mesh hierarchical
    bool mesh_given = false;    // `rooms`: --mesh given (only that mesh; else both)
};
// `radsim bench WHAT`: tables to stdout and OUT/*.csv, charts OUT/*.png.
int run_bench(const BenchOptions& b);

// The studies; each returns an exit status (0: ran).
int bench_solvers(const std::string& out);
int bench_views(const std::string& out);
int bench_switches(const std::string& out, const std::vector<std::string>& scenes,
                   double tolerance);
int bench_effort(const std::string& out, const std::string& radiance_dir,
                 const std::vector<std::string>& scenes);
int bench_scaling(const std::string& out, const std::vector<std::string>& scenes);
int bench_direct(const std::string& out, const std::vector<std::string>& scenes);
int bench_sensors(const std::string& out, const std::vector<std::string>& scenes, double scale,
                  bool defaults, bool hierarchical = false);
// `meshes`: false for the uniform mesh, true for the hierarchical.
int bench_rooms(const std::string& out, const std::vector<int>& rooms,
                const std::vector<bool>& meshes);
int bench_hemicube(const std::string& out, const std::vector<std::string>& scenes);

}  // namespace radsim
