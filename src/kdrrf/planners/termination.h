// Planners never read a clock: they poll a termination condition (as OMPL's), which the caller
// builds from a planning-time budget, a cancel flag, or both.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>

namespace kdrrf {

using TerminationCondition = std::function<bool()>;

// Accumulates the wall time spent planning across the cycles of a run (execution excluded).
class PlanningClock {
 public:
  void start() { started_ = Clock::now(), running_ = true; }
  void stop() {
    if (running_) total_ += std::chrono::duration<double>(Clock::now() - started_).count();
    running_ = false;
  }
  double elapsed() const {
    return total_ + (running_ ? std::chrono::duration<double>(Clock::now() - started_).count() : 0.0);
  }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point started_{};
  double total_ = 0;
  bool running_ = false;
};

// True once the clock has used up `budget` seconds, or once `cancel` (if given) is set.
inline TerminationCondition planningBudget(const PlanningClock& clock, double budget,
                                           const std::atomic<bool>* cancel = nullptr) {
  return [&clock, budget, cancel] { return clock.elapsed() >= budget || (cancel && cancel->load()); };
}

}  // namespace kdrrf
