// The closed loop's two recovery behaviours, each a strategy that runClosedLoop calls at one point
// of Alg. 1 and that moves the arm through ClosedLoopRun::moveArm, outside any forest. Neither is
// in the paper: they are what executing on a robot needs (leaving a contact the executor stopped
// a push in; looking again at a goal the camera saw with tags missed).
#pragma once

#include <optional>

#include "kdrrf/execution/closed_loop_run.h"

namespace kdrrf {

// A move that an object stopped early is planned again, at most this many times in a row.
constexpr int kArmMoveAttempts = 3;

// The full executor stops a push whose arm met the table or an obstacle and holds the arm there,
// outside Q_valid, where no rollout can start: the arm first leaves the contact along a straight
// line, in a cycle of its own, then the loop plans. Any other observed state outside Q_valid (an
// object off the table, say) ends the run, with the reason.
class LeaveContact {
 public:
  // The way out for the arm of `observed`: ContactExit::leaveStaticContact with the planner's
  // transit planner, at the pushing height for a planner without transit motions.
  static std::optional<JointPath> pathOut(ForestPlanner& planner, const State& observed);

  // For an observed state outside Q_valid (`invalid`): true when the arm left a static contact
  // and the loop may go on; false when the run ended (it says why).
  bool recover(ClosedLoopRun& run, int cycle, Validity invalid);
  // A cycle planned: the moves out of a contact count again from 0.
  void reset() { attempts_ = 0; }

 private:
  int attempts_ = 0;  // moves out of a static contact since the last planned cycle
};

// A goal seen while some objects were not (camera+confirm, Executor::confirmGoal): look again with
// the arm out of the camera's way, where the run started, or above it where a box now lies there;
// a goal that reads the tool (grasping) is then checked with the arm back where it held.
class ConfirmGoal {
 public:
  // `start` is where the first observation saw the scene from.
  explicit ConfirmGoal(const panda::Joints& start) : start_(start) {}

  enum class Verdict { Holds, DoesNotHold, Failed };
  // After a cycle whose observation reached the goal: whether the goal holds once looked at again
  // (the moves take cycle numbers after `cycle`, which is advanced past them); Failed when a move
  // failed, which ended the run (ClosedLoopRun says why).
  Verdict confirm(ClosedLoopRun& run, int& cycle);

 private:
  panda::Joints start_;
};

}  // namespace kdrrf
