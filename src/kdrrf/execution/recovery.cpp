#include "kdrrf/execution/recovery.h"

#include <cmath>

#include <fmt/format.h>

namespace kdrrf {
namespace {

bool sameJoints(const panda::Joints& a, const panda::Joints& b) {
  for (int j = 0; j < panda::kDof; ++j)
    if (std::abs(a[j] - b[j]) > 1e-3) return false;
  return true;
}

}  // namespace

std::optional<JointPath> LeaveContact::pathOut(ForestPlanner& planner, const State& observed) {
  TransitPlanner& transit = planner.transitPlanner();
  transit.setObstacles(observed);
  return transit.contactExit().leaveStaticContact(observed.robot(), !planner.settings().transit);
}

bool LeaveContact::recover(ClosedLoopRun& run, int cycle, Validity invalid) {
  const std::string why = fmt::format("observed state is outside Q_valid: {}", toString(invalid));
  const bool static_contact = invalid == Validity::RobotObstacle || invalid == Validity::RobotTable;
  if (static_contact && attempts_ < kArmMoveAttempts && !run.budgetSpent()) {
    ++attempts_;
    const ArmMove move = run.moveArm(cycle, "leave-contact", [&run](double*, std::string* no_path) {
      std::optional<JointPath> out = pathOut(run.planner(), run.observed());
      if (!out) *no_path = "no straight line frees the arm of the contact";
      return out;
    });
    if (move == ArmMove::Moved) return true;
    if (move == ArmMove::NoPath) run.end(RunOutcome::ExecutionFailed, why + "; no straight line out of the contact was found");
    return false;
  }
  std::string message = why;
  if (attempts_ == kArmMoveAttempts) message += fmt::format(" after {} moves out of the contact", kArmMoveAttempts);
  if (const std::string off = run.planner().world().describeOffTable(run.observed()); !off.empty())
    message += ": " + off;
  run.end(RunOutcome::ExecutionFailed, message);
  return false;
}

ConfirmGoal::Verdict ConfirmGoal::confirm(ClosedLoopRun& run, int& cycle) {
  if (!run.executor().confirmGoal() || sameJoints(run.observed().robot(), start_)) return Verdict::Holds;
  ForestPlanner& planner = run.planner();
  TransitPlanner& transit = planner.transitPlanner();
  const bool natural = planner.settings().transit_execution == TransitExecution::Natural;
  // Moves until the arm is at `to`, replanning a move an object stopped early.
  const auto moveUntilThere = [&](const panda::Joints& to, const char* reason) {
    ArmMove move = ArmMove::Moved;
    for (int attempt = 0; attempt < kArmMoveAttempts && move == ArmMove::Moved && !sameJoints(run.observed().robot(), to);
         ++attempt)
      move = run.moveArm(++cycle, reason, [&](double* lift, std::string* why) {
        transit.setObstacles(run.observed());
        return transit.pathTo(run.observed().robot(), to, natural, run.budget(), lift, why);
      });
    return move;
  };
  const panda::Joints held = run.observed().robot();
  transit.setObstacles(run.observed());
  ArmMove move = moveUntilThere(transit.freeOrRaised(start_), "look-again");
  bool goal = true;
  if (move != ArmMove::Failed) {
    // The goal on what the look saw, with the arm where it was: a goal that reads the tool
    // (grasping) cannot hold with the arm away, so the arm goes back to where it held.
    State check = run.observed();
    check.setRobot(held);
    goal = run.reached(check);
    if (goal && !run.goalHolds()) {
      move = moveUntilThere(held, "return");
      goal = run.goalHolds();
    }
  }
  if (move == ArmMove::Failed) return Verdict::Failed;
  return goal ? Verdict::Holds : Verdict::DoesNotHold;
}

}  // namespace kdrrf
