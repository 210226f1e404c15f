#include "kdrrf/execution/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include <fmt/format.h>

#include "kdrrf/model/scene_io.h"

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

namespace {

// Tool centre point path lengths per phase, from the recorded frames.
void measurePaths(RunResult& r) {
  for (size_t k = 1; k < r.trajectory.size(); ++k) {
    const TrajectoryFrame& a = r.trajectory[k - 1];
    const TrajectoryFrame& b = r.trajectory[k];
    const double d = std::sqrt((b.tcp[0] - a.tcp[0]) * (b.tcp[0] - a.tcp[0]) +
                               (b.tcp[1] - a.tcp[1]) * (b.tcp[1] - a.tcp[1]) +
                               (b.tcp[2] - a.tcp[2]) * (b.tcp[2] - a.tcp[2]));
    (b.phase == TrajectoryFrame::Phase::Transit ? r.transit_path_length_m : r.rearrange_path_length_m) += d;
  }
}

// The prediction after the last executed control against the truth.
ModelGap modelGap(ForestPlanner& planner, const State& predicted, const State& truth) {
  ModelGap g;
  for (int i = 0; i < truth.numObjects(); ++i) {
    const Pose2 a = predicted.object(i), b = truth.object(i);
    const double mm = 1000 * std::hypot(a.x - b.x, a.y - b.y);
    if (mm > g.object_mm || g.object < 0) g.object_mm = mm, g.object = i;
    g.yaw_rad = std::max(g.yaw_rad, std::abs(wrapAngle(a.yaw - b.yaw)));
  }
  const Pose2 ta = planner.toolPose(predicted), tb = planner.toolPose(truth);
  g.tool_mm = 1000 * std::hypot(ta.x - tb.x, ta.y - tb.y);
  g.tool_yaw_rad = std::abs(wrapAngle(ta.yaw - tb.yaw));
  return g;
}

// A transit as executed, into the cycle's record and the run's totals.
void recordTransit(RunResult& result, CycleRecord& rec, const ExecutionReport& report, const JointPath& path,
                   double lift_m) {
  ++result.num_transit_motions;
  result.transit_joint_length_rad += jointPathLength(path);
  rec.transit_report = report;
  result.transit_time_s += report.duration_s;
  result.transit_straight_m += report.tool_straight_m;
  result.transit_lift_total_m += lift_m;
  result.max_transit_displacement_m = std::max(result.max_transit_displacement_m, report.max_displacement_m);
  if (report.displaced_object >= 0) ++result.num_transits_over_tolerance;
  if (report.displaced_object >= 0 || !report.ok || report.reflex) rec.transit_stopped = report.reason;
  if (report.reflex) rec.reflex = true, ++result.reflex_stops;
}

// What moving the arm on its own (ArmMove in runClosedLoop) came to.
enum class ArmMove { Moved, NoPath, Failed };
constexpr int kArmMoveAttempts = 3;  // a move stopped early (it nudged an object) is planned again

bool sameJoints(const panda::Joints& a, const panda::Joints& b) {
  for (int j = 0; j < panda::kDof; ++j)
    if (std::abs(a[j] - b[j]) > 1e-3) return false;
  return true;
}

}  // namespace

RunResult runClosedLoop(ForestPlanner& planner, const Task& task, Executor& executor, const RunOptions& options) {
  RunResult result;
  result.params = planner.params().toJson();
  result.scene = planner.world().scene().name;
  result.scene_yaml = sceneToYaml(planner.world().scene());
  result.budget_s = options.budget_s;
  PlanningClock clock(options.clock);
  const TerminationCondition ptc = planningBudget(clock, options.budget_s, options.cancel);

  const World& world = planner.world();
  result.transit_tolerance_m = executor.transitTolerance();
  result.executor = executor.kind();
  // The goal counts on a state whose objects are all on the table: one pushed off is lost.
  const auto reached = [&](const State& s) { return world.objectOffTable(s) < 0 && task.goal(s, planner.toolPose(s)); };
  State q = executor.observe();
  const Pose2 start_tcp = planner.toolPose(q);
  const panda::Joints start_joints = q.robot();  // where the first observation saw the scene from
  result.heuristic_start = task.heuristic(q, start_tcp);
  result.least_object_travel_m = task.leastObjectTravel(q);
  const State first = q;
  bool goal = reached(q);
  MjDataPtr scratch = world.makeData();
  // A cycle of its own that moves the arm along the path `plan` finds (on the planning budget; it
  // sets the lift of a lift-move-descend path), then settles and observes: camera+confirm's
  // look-again and its return, and the way out of a static contact.
  const auto moveArm = [&](int cycle, const char* reason,
                           const std::function<std::optional<JointPath>(double* lift, std::string* why)>& plan) {
    CycleRecord move;
    move.cycle = cycle;
    move.reason = reason;
    move.stats.heuristic_start = move.heuristic_predicted = task.heuristic(q, planner.toolPose(q));
    double lift = 0;
    std::string why = "no free path found";
    const double before = clock.elapsed();
    clock.start();
    const std::optional<JointPath> path = plan(&lift, &why);
    clock.stop();
    move.planning_time_s = clock.elapsed() - before;
    ArmMove outcome = ArmMove::NoPath;
    if (path && path->size() >= 2) {
      move.planned = move.transit = true;
      move.transit_path = *path;
      move.transit_lift_m = lift;
      executor.setLabels(cycle, result.num_actions);
      ExecutionReport report = executor.follow(*path);
      recordTransit(result, move, report, *path, lift);
      executor.settle();
      if (const std::string lost = executor.lost(); !lost.empty() && report.ok) report.ok = false, report.reason = lost;
      q = executor.observe();
      outcome = ArmMove::Moved;
      if (!report.ok) {
        outcome = ArmMove::Failed;
        result.outcome = RunOutcome::ExecutionFailed;
        result.message = report.reason;
      }
    } else {
      move.transit_stopped = why + ": the arm stays";
    }
    move.heuristic_observed = task.heuristic(q, planner.toolPose(q));
    result.cycles.push_back(std::move(move));
    if (options.on_cycle) options.on_cycle(result.cycles.back(), clock.elapsed());
    return outcome;
  };
  int leave_attempts = 0;  // moves out of a static contact since the last planned cycle
  for (int cycle = 0; !goal; ++cycle) {
    if (options.cancel && options.cancel->load()) {
      result.outcome = RunOutcome::Cancelled;
      break;
    }
    // From an observed state outside Q_valid (an object off the table, say) every rollout fails at
    // once, and the planner would spin until the budget ends: the run has failed, so say why.
    // All but one: the full executor stops a push whose arm met the table or an obstacle and holds
    // the arm there; the arm leaves the contact first (a cycle of its own), then the loop plans.
    if (const Validity v = world.validity(q, scratch.get()); v != Validity::Valid) {
      const std::string why = fmt::format("observed state is outside Q_valid: {}", toString(v));
      if ((v == Validity::RobotObstacle || v == Validity::RobotTable) && leave_attempts < kArmMoveAttempts &&
          clock.elapsed() < options.budget_s) {
        ++leave_attempts;
        const ArmMove move =
            moveArm(cycle, "leave-contact", [&](double*, std::string* no_path) {
              std::optional<JointPath> out = planner.leaveStaticContact(q);
              if (!out) *no_path = "no straight line frees the arm of the contact";
              return out;
            });
        if (move == ArmMove::Failed) break;
        if (move == ArmMove::Moved) {
          goal = reached(q);
          continue;
        }
        result.outcome = RunOutcome::ExecutionFailed;
        result.message = why + "; no straight line out of the contact was found";
        break;
      }
      result.outcome = RunOutcome::ExecutionFailed;
      result.message = why;
      if (leave_attempts == kArmMoveAttempts)
        result.message += fmt::format(" after {} moves out of the contact", kArmMoveAttempts);
      if (const std::string off = world.describeOffTable(q); !off.empty()) result.message += ": " + off;
      break;
    }
    if (clock.elapsed() >= options.budget_s) {
      result.outcome = RunOutcome::Budget;
      break;
    }
    CycleRecord rec;
    rec.cycle = cycle;
    const double before = clock.elapsed();
    clock.start();
    std::optional<MotionSegment> segment = planner.plan(q, ptc);
    clock.stop();
    rec.planning_time_s = clock.elapsed() - before;
    rec.stats = planner.stats();
    result.phases += rec.stats.phases;
    if (!segment) {
      result.cycles.push_back(std::move(rec));
      if (options.on_cycle) options.on_cycle(result.cycles.back(), clock.elapsed());
      result.outcome = options.cancel && options.cancel->load() ? RunOutcome::Cancelled : RunOutcome::Budget;
      break;
    }
    leave_attempts = 0;
    rec.planned = true;
    rec.reason = toString(segment->reason);
    rec.tree = segment->tree;
    rec.num_controls = static_cast<int>(segment->controls.size());
    rec.transit = segment->transit.size() >= 2;
    rec.heuristic_predicted = segment->predicted_heuristic;
    rec.controls = segment->controls;
    rec.transit_path = segment->transit;
    rec.transit_lift_m = segment->transit_lift_m;

    // Alg. 1, lines 7-8: transit to the tree's root, execute the controls, observe.
    executor.setLabels(cycle, result.num_actions);
    executor.beginSegment(*segment);
    ExecutionReport report;
    if (rec.transit) {
      report = executor.follow(segment->transit);
      recordTransit(result, rec, report, segment->transit, segment->transit_lift_m);
    }
    // A transit stopped for moving an object (or by the reflex) leaves the segment's controls
    // without the state they were planned from: observe and replan.
    if (report.ok && report.displaced_object < 0 && !report.reflex) {
      report = executor.execute(segment->controls, segment->control_duration);
      rec.executed_controls = report.executed_controls;
      if (report.aborted) rec.aborted = report.reason, ++result.num_refused_controls;
      if (report.reflex) rec.reflex = true, ++result.reflex_stops;
      const size_t done = static_cast<size_t>(rec.executed_controls);
      if (const std::optional<State> truth = executor.groundTruth(); truth && done > 0 && done <= segment->predicted.size())
        rec.gap = modelGap(planner, segment->predicted[done - 1], *truth);
    }
    result.num_actions += rec.executed_controls;
    executor.settle();
    // An object that fell off the table or tipped over meanwhile ends the run, named.
    if (const std::string lost = executor.lost(); !lost.empty() && report.ok) report.ok = false, report.reason = lost;
    q = executor.observe();
    const Pose2 tcp = planner.toolPose(q);
    rec.heuristic_observed = task.heuristic(q, tcp);
    goal = reached(q);
    result.cycles.push_back(std::move(rec));
    if (options.on_cycle) options.on_cycle(result.cycles.back(), clock.elapsed());
    if (!report.ok) {
      result.outcome = RunOutcome::ExecutionFailed;
      result.message = report.reason;
      break;
    }
    // A goal seen while some objects were not (camera+confirm): look again, with the arm out of
    // the camera's way where the run started, or above it where a box now lies there
    // (Executor::confirmGoal, ForestPlanner::lookoutFor).
    if (goal && executor.confirmGoal() && !sameJoints(q.robot(), start_joints)) {
      // Moves until the arm is at `to`, replanning a move an object stopped early.
      const auto moveUntilThere = [&](const panda::Joints& to, const char* reason) {
        ArmMove move = ArmMove::Moved;
        for (int attempt = 0; attempt < kArmMoveAttempts && move == ArmMove::Moved && !sameJoints(q.robot(), to);
             ++attempt)
          move = moveArm(++cycle, reason,
                         [&](double* lift, std::string* why) { return planner.transitTo(q, to, ptc, lift, why); });
        return move;
      };
      const panda::Joints held = q.robot();
      ArmMove move = moveUntilThere(planner.lookoutFor(q, start_joints), "look-again");
      if (move != ArmMove::Failed) {
        // The goal on what the look saw, with the arm where it was: a goal that reads the tool
        // (grasping) cannot hold with the arm away, so the arm goes back to where it held.
        State check = q;
        check.setRobot(held);
        goal = reached(check);
        if (goal && !reached(q)) {
          move = moveUntilThere(held, "return");
          goal = reached(q);
        }
      }
      if (move == ArmMove::Failed) break;
    }
    if (!goal && !planner.replans()) {
      result.outcome = RunOutcome::OpenLoopMiss;
      break;
    }
  }
  if (goal && result.outcome != RunOutcome::ExecutionFailed) result.outcome = RunOutcome::Goal;
  result.success = result.outcome == RunOutcome::Goal;
  if (!result.success && result.message.empty()) result.message = world.describeOffTable(q);
  result.planning_time_s = clock.elapsed();
  result.final_state = q;
  if (const std::optional<State> truth = executor.groundTruth()) result.success_true = result.success && reached(*truth);
  result.heuristic_final = task.heuristic(q, planner.toolPose(q));
  for (int i = 0; i < q.numObjects(); ++i)
    result.object_travel_m += std::hypot(q.object(i).x - first.object(i).x, q.object(i).y - first.object(i).y);
  result.trajectory = executor.trajectory();
  if (!result.trajectory.empty()) result.execution_time_s = result.trajectory.back().time;
  result.rearrange_time_s = result.execution_time_s - result.transit_time_s;
  measurePaths(result);
  return result;
}

}  // namespace kdrrf
