#include "cli/progress_display.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>

#include "core/progress.h"

namespace radsim {

ProgressDisplay::ProgressDisplay(bool enabled) {
    if (!enabled || !::isatty(2)) return;
    running_ = true;
    thread_ = std::thread([this] { run(); });
}

ProgressDisplay::~ProgressDisplay() { stop(); }

void ProgressDisplay::stop() {
    if (!running_.exchange(false)) return;
    thread_.join();
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
}

void ProgressDisplay::run() {
    using clock = std::chrono::steady_clock;
    const char* last_stage = nullptr;
    clock::time_point start = clock::now();
    while (running_) {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        ProgressState& p = progress();
        const char* stage = p.stage.load();
        if (stage != last_stage) {
            last_stage = stage;
            start = clock::now();
        }
        size_t done = p.done.load(), total = p.total.load();
        double el = std::chrono::duration<double>(clock::now() - start).count();
        if (!stage || !*stage || el < 1.0) continue;  // only stages that take over a second
        if (total == 0) {  // a stage of unknown length: the count, the residual if any
            const double target = p.target.load(), residual = p.residual.load();
            if (target > 0)
                std::fprintf(stderr, "\r\033[K%-14s %zu %s  residual %.2e (target %.1e)", stage,
                             done, p.unit.load(), residual, target);
            else if (done > 0)
                std::fprintf(stderr, "\r\033[K%-14s %zu %s  %.0f s", stage, done, p.unit.load(),
                             el);
            else
                std::fprintf(stderr, "\r\033[K%-14s %.0f s", stage, el);
            std::fflush(stderr);
            continue;
        }
        double frac = std::min(1.0, double(done) / double(total));
        double rate = done / std::max(el, 1e-9);
        double left = rate > 0 ? (total - std::min(done, total)) / rate : 0;
        std::fprintf(stderr, "\r\033[K%-14s %5.1f%%  %.3g %s/s  %.0f s left", stage, 100 * frac,
                     rate, p.unit.load(), left);
        std::fflush(stderr);
    }
}

}  // namespace radsim
