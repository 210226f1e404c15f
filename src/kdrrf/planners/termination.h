// Planners never read a clock: they poll a termination condition (as OMPL's), which the caller
// builds from a planning-time budget, a cancel flag, or both.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>

namespace kdrrf {

using TerminationCondition = std::function<bool()>;

// A monotonic time in seconds. The default is the steady wall clock; tests give a clock of their
// own (one that advances on every read, say) so that a budget cuts a run at a point that does not
// depend on the machine's load.
using TimeSource = std::function<double()>;

inline double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// A clock that advances by `seconds_per_read` at every read: a budget measured with it counts the
// planner's polls, so where it cuts a run does not depend on the machine (tests, reproducible cuts).
inline TimeSource pollClock(double seconds_per_read) {
  auto now = std::make_shared<double>(0.0);
  return [now, seconds_per_read] { return *now += seconds_per_read; };
}

// Adds the wall time of its scope to a total (a planning phase's, the executor's).
class PhaseTimer {
 public:
  explicit PhaseTimer(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~PhaseTimer() { total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  PhaseTimer(const PhaseTimer&) = delete;
  PhaseTimer& operator=(const PhaseTimer&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

// Accumulates the time spent planning across the cycles of a run (execution excluded).
class PlanningClock {
 public:
  explicit PlanningClock(TimeSource now = steadySeconds) : now_(now ? std::move(now) : TimeSource(steadySeconds)) {}
  void start() { started_ = now_(), running_ = true; }
  void stop() {
    if (running_) total_ += now_() - started_;
    running_ = false;
  }
  double elapsed() const { return total_ + (running_ ? now_() - started_ : 0.0); }

 private:
  TimeSource now_;
  double started_ = 0;
  double total_ = 0;
  bool running_ = false;
};

// True once the clock has used up `budget` seconds, or once `cancel` (if given) is set.
inline TerminationCondition planningBudget(const PlanningClock& clock, double budget,
                                           const std::atomic<bool>* cancel = nullptr) {
  return [&clock, budget, cancel] { return clock.elapsed() >= budget || (cancel && cancel->load()); };
}

}  // namespace kdrrf
