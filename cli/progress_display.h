// Terminal progress line (stage, percentage, rate, time left) drawn from
// core/progress.h by a background thread; silent unless stderr is a terminal.
// A stage of unknown length (total 0) shows its count and, for a solve, the
// residual against the value it stops at.
#pragma once
#include <atomic>
#include <thread>

namespace radsim {

class ProgressDisplay {
  public:
    explicit ProgressDisplay(bool enabled);
    ~ProgressDisplay();
    void stop();

  private:
    void run();
    std::atomic<bool> running_{false};
    std::thread thread_;
};

}  // namespace radsim
