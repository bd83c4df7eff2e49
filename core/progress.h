// Progress of the current stage, as counters that the hot loops bump and a
// display thread (the command line's) reads. Costs one relaxed atomic add.
// A total of 0 is a stage of unknown length (loading; a solve, which ends on
// its residual, not a count): the display shows the count done, and the
// residual against its target when the stage reports one.
#pragma once
#include <atomic>
#include <cstddef>
#include <string>

namespace radsim {

struct ProgressState {
    std::atomic<size_t> done{0}, total{0};
    std::atomic<const char*> stage{""};
    std::atomic<const char*> unit{""};
    std::atomic<double> residual{0}, target{0};  // target 0: no residual to show
};
ProgressState& progress();

inline void progress_begin(const char* stage, size_t total, const char* unit = "items") {
    ProgressState& p = progress();
    p.done.store(0);
    p.total.store(total);
    p.unit.store(unit);
    p.residual.store(0);
    p.target.store(0);
    p.stage.store(stage);
}
inline void progress_add(size_t n = 1) { progress().done.fetch_add(n, std::memory_order_relaxed); }
// An iterative stage's residual and the value it stops at.
inline void progress_residual(double residual, double target) {
    ProgressState& p = progress();
    p.residual.store(residual, std::memory_order_relaxed);
    p.target.store(target, std::memory_order_relaxed);
}

}  // namespace radsim
