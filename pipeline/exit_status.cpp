#include "pipeline/exit_status.h"

#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <new>
#include <string>

#include "core/error.h"

namespace radsim {

namespace {
void on_signal(int sig) { request_stop(sig); }
}  // namespace

void install_stop_handlers() {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
}

int run_with_exit_status(const char* program, const std::function<int()>& body) {
    try {
        return body();
    } catch (const InputError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    } catch (const LimitError& e) {
        std::fprintf(stderr, "%s: limit reached: %s\n", program, e.what());
        return 3;
    } catch (const Interrupted& e) {
        std::fprintf(stderr, "%s: interrupted\n", program);
        return 128 + e.signal;
    } catch (const std::bad_alloc&) {
        std::fprintf(
            stderr,
            "%s: limit reached: out of memory: raise --max-patch-area or lower --rays-per-patch\n",
            program);
        return 3;
    } catch (const std::exception& e) {
        if (int s = stop_signal()) {
            std::fprintf(stderr, "%s: interrupted\n", program);
            return 128 + s;
        }
        std::fprintf(stderr, "%s: error: %s\n", program, e.what());
        return 1;
    }
}

double available_memory() {
    std::ifstream in("/proc/meminfo");
    std::string key;
    double kb = 0;
    while (in >> key >> kb) {
        if (key == "MemAvailable:") return kb * 1024;
        in.ignore(256, '\n');
    }
    return 0;
}

double parse_bytes(const std::string& s) {
    if (s.empty()) return -1;
    size_t pos = 0;
    double v;
    try {
        v = std::stod(s, &pos);
    } catch (...) {
        return -1;
    }
    std::string suf = s.substr(pos);
    double mul = 1;
    if (suf == "" || suf == "B")
        mul = 1;
    else if (suf == "K" || suf == "KB" || suf == "KiB")
        mul = 1024;
    else if (suf == "M" || suf == "MB" || suf == "MiB")
        mul = 1024.0 * 1024;
    else if (suf == "G" || suf == "GB" || suf == "GiB")
        mul = 1024.0 * 1024 * 1024;
    else
        return -1;
    return v > 0 && std::isfinite(v) ? v * mul : -1;
}

}  // namespace radsim
