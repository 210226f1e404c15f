// One run of Alg. 1 in progress: the planner, the task, the executor, the planning clock, the
// observed state q* and the result being written. runClosedLoop (closed_loop.h) is the loop over
// its steps; the recovery strategies (recovery.h) move the arm through it too.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "kdrrf/execution/closed_loop.h"

namespace kdrrf {

// What moving the arm on its own (ClosedLoopRun::moveArm) came to.
enum class ArmMove { Moved, NoPath, Failed };

class ClosedLoopRun {
 public:
  // Starts the clock's record and observes the executor's state (q_s).
  ClosedLoopRun(ForestPlanner& planner, const Task& task, Executor& executor, const RunOptions& options);
  ClosedLoopRun(const ClosedLoopRun&) = delete;  // the budget's condition reads clock_ by reference
  ClosedLoopRun& operator=(const ClosedLoopRun&) = delete;

  ForestPlanner& planner() { return planner_; }
  Executor& executor() { return executor_; }
  const State& observed() const { return q_; }
  const TerminationCondition& budget() const { return ptc_; }
  bool cancelled() const { return options_.cancel && options_.cancel->load(); }
  bool budgetSpent() const { return clock_.elapsed() >= options_.budget_s; }

  // g(q) = 1 with every object on the table (one pushed off is lost).
  bool reached(const State& s);
  bool goalHolds() { return reached(q_); }
  // Whether the observed state is in Q_valid, and if not why.
  Validity validity();

  // Alg. 1, line 5: grow a forest from q* until a segment is chosen or the budget ends. The cycle
  // is recorded when none is (the run then ends: budget or cancel).
  std::optional<MotionSegment> plan(int cycle, CycleRecord& record);
  // Alg. 1, lines 7-8: follow the segment's transit path, execute its controls, settle, observe
  // q*, and record the cycle; false (the run failed, and says why) when the execution failed.
  bool execute(const MotionSegment& segment, CycleRecord& record);
  // A cycle of its own that moves the arm along the path `plan` finds (on the planning budget;
  // it sets the lift of a lift-move-descend path, or why it found none), then settles and
  // observes. Failed ends the run.
  using ArmPath = std::function<std::optional<JointPath>(double* lift, std::string* why)>;
  ArmMove moveArm(int cycle, const char* reason, const ArmPath& plan);

  // Ends the run with `outcome` and `message`.
  void end(RunOutcome outcome, std::string message = "");
  // The result, its totals computed, with the outcome Goal where `goal` holds and nothing failed.
  RunResult finish(bool goal);

 private:
  void record(CycleRecord record);
  // A transit as executed, into the cycle's record and the run's totals.
  void recordTransit(CycleRecord& record, const ExecutionReport& report, const JointPath& path, double lift_m);
  // The executor settles and is observed; an object lost meanwhile fails `report`.
  void settleAndObserve(ExecutionReport& report);
  // Runs an executor call, its wall time added to executor_wall_s.
  template <class Call>
  auto timed(Call&& call) {
    const PhaseTimer timer(result_.executor_wall_s);
    return call();
  }

  ForestPlanner& planner_;
  const Task& task_;
  Executor& executor_;
  const RunOptions& options_;
  PlanningClock clock_;
  double last_poll_s_ = 0;  // planning time at the budget's last read
  TerminationCondition ptc_;
  MjDataPtr scratch_;
  RunResult result_;
  State q_, first_;
};

}  // namespace kdrrf
