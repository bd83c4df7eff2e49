#include <atomic>
#include <cstdio>

#include "core/error.h"
#include "core/photometry.h"
#include "core/vec.h"

namespace radsim {

namespace {
std::atomic<int> g_stop_signal{0};
}

void request_stop(int signal) { g_stop_signal.store(signal); }
int stop_signal() { return g_stop_signal.load(std::memory_order_relaxed); }

std::string to_string(const Vec3& v) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%g, %g, %g)", v.x, v.y, v.z);
    return buf;
}
std::string to_string(const Rgb& c) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "[%g, %g, %g]", c.r, c.g, c.b);
    return buf;
}

bool unit_scale(const std::string& name, double& metres) {
    if (name == "m")
        metres = 1.0;
    else if (name == "cm")
        metres = 0.01;
    else if (name == "mm")
        metres = 0.001;
    else if (name == "in")
        metres = 0.0254;
    else if (name == "ft")
        metres = 0.3048;
    else
        return false;
    return true;
}

}  // namespace radsim

#include "core/progress.h"
namespace radsim {
ProgressState& progress() {
    static ProgressState p;
    return p;
}
}  // namespace radsim
