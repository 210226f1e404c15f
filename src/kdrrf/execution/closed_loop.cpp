#include "kdrrf/execution/closed_loop.h"

#include "kdrrf/execution/closed_loop_run.h"
#include "kdrrf/execution/recovery.h"

namespace kdrrf {

const char* toString(RunOutcome o) {
  switch (o) {
    case RunOutcome::Goal: return "goal";
    case RunOutcome::Budget: return "budget";
    case RunOutcome::OpenLoopMiss: return "open-loop-miss";
    case RunOutcome::ExecutionFailed: return "execution-failed";
    case RunOutcome::Cancelled: return "cancelled";
  }
  return "unknown";
}

// Alg. 1: plan a motion segment from the observed state q*, follow its transit, execute its
// controls, observe, and replan until q* is in the goal region or the budget is spent. The two
// recovery strategies (recovery.h) are called where the observation asks for them.
RunResult runClosedLoop(ForestPlanner& planner, const Task& task, Executor& executor, const RunOptions& options) {
  ClosedLoopRun run(planner, task, executor, options);
  LeaveContact leave_contact;
  ConfirmGoal confirm_goal(run.observed().robot());
  bool goal = run.goalHolds();
  for (int cycle = 0; !goal; ++cycle) {
    if (run.cancelled()) {
      run.end(RunOutcome::Cancelled);
      break;
    }
    // From an observed state outside Q_valid every rollout fails at once: leave a static contact
    // first, or end the run saying why.
    if (const Validity v = run.validity(); v != Validity::Valid) {
      if (!leave_contact.recover(run, cycle, v)) break;
      goal = run.goalHolds();
      continue;
    }
    if (run.budgetSpent()) {
      run.end(RunOutcome::Budget);
      break;
    }
    // Lines 4-5: ExpandForest and EvaluateProgress until a segment (transit, controls) is chosen.
    CycleRecord record;
    const std::optional<MotionSegment> segment = run.plan(cycle, record);
    if (!segment) break;
    leave_contact.reset();
    // Lines 7-8: FollowRobotPath, ExecuteControls, observe q*.
    if (!run.execute(*segment, record)) break;
    // Line 10: q* in Q_G, looked at again where the camera missed tags.
    goal = run.goalHolds();
    if (goal) {
      const ConfirmGoal::Verdict verdict = confirm_goal.confirm(run, cycle);
      if (verdict == ConfirmGoal::Verdict::Failed) break;
      goal = verdict == ConfirmGoal::Verdict::Holds;
    }
    if (!goal && !planner.replans()) {
      run.end(RunOutcome::OpenLoopMiss);
      break;
    }
  }
  return run.finish(goal);
}

}  // namespace kdrrf
