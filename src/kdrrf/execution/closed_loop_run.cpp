#include "kdrrf/execution/closed_loop_run.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "kdrrf/model/scene_io.h"

namespace kdrrf {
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

}  // namespace

ClosedLoopRun::ClosedLoopRun(ForestPlanner& planner, const Task& task, Executor& executor, const RunOptions& options)
    : planner_(planner),
      task_(task),
      executor_(executor),
      options_(options),
      clock_(options.clock),
      // The budget read once a poll, as planningBudget does, noting the longest stretch between reads.
      ptc_([this] {
        const double now = clock_.elapsed();
        result_.longest_poll_gap_s = std::max(result_.longest_poll_gap_s, now - last_poll_s_);
        last_poll_s_ = now;
        return now >= options_.budget_s || cancelled();
      }),
      scratch_(planner.world().makeData()) {
  const World& world = planner.world();
  result_.params = planner.params().toJson();
  result_.scene = world.scene().name;
  result_.scene_yaml = sceneToYaml(world.scene());
  result_.budget_s = options.budget_s;
  result_.transit_tolerance_m = executor.transitTolerance();
  result_.executor = executor.kind();
  q_ = timed([&] { return executor.observe(); });
  result_.heuristic_start = task.heuristic(q_, planner.toolPose(q_));
  result_.least_object_travel_m = task.leastObjectTravel(q_);
  first_ = q_;
}

bool ClosedLoopRun::reached(const State& s) {
  return planner_.world().objectOffTable(s) < 0 && task_.goal(s, planner_.toolPose(s));
}

Validity ClosedLoopRun::validity() { return planner_.world().validity(q_, scratch_.get()); }

void ClosedLoopRun::record(CycleRecord record) {
  result_.cycles.push_back(std::move(record));
  if (options_.on_cycle) options_.on_cycle(result_.cycles.back(), clock_.elapsed());
}

void ClosedLoopRun::recordTransit(CycleRecord& rec, const ExecutionReport& report, const JointPath& path,
                                  double lift_m) {
  RunResult& r = result_;
  ++r.num_transit_motions;
  r.transit_joint_length_rad += jointPathLength(path);
  rec.transit_report = report;
  r.transit_time_s += report.duration_s;
  r.transit_straight_m += report.tool_straight_m;
  r.transit_lift_total_m += lift_m;
  r.max_transit_displacement_m = std::max(r.max_transit_displacement_m, report.max_displacement_m);
  if (report.displaced_object >= 0) ++r.num_transits_over_tolerance;
  if (report.displaced_object >= 0 || !report.ok || report.reflex) rec.transit_stopped = report.reason;
  if (report.reflex) rec.reflex = true, ++r.reflex_stops;
}

void ClosedLoopRun::settleAndObserve(ExecutionReport& report) {
  timed([&] { executor_.settle(); });
  // An object that fell off the table or tipped over meanwhile ends the run, named.
  if (const std::string lost = executor_.lost(); !lost.empty() && report.ok) report.ok = false, report.reason = lost;
  q_ = timed([&] { return executor_.observe(); });
}

std::optional<MotionSegment> ClosedLoopRun::plan(int cycle, CycleRecord& rec) {
  rec.cycle = cycle;
  const double before = clock_.elapsed();
  clock_.start();
  std::optional<MotionSegment> segment;
  std::string unstartable;
  try {
    segment = planner_.plan(q_, ptc_);
  } catch (const UnstartableState& e) {
    // The scene's own start is bad input; a state the run came to ends the run, saying why.
    clock_.stop();
    if (result_.cycles.empty())
      throw std::invalid_argument(std::string(e.what()) +
                                  "; give the scene initial joints at the pushing height, away from a singularity");
    unstartable = e.what();
  }
  clock_.stop();
  rec.planning_time_s = clock_.elapsed() - before;
  rec.stats = planner_.stats();
  result_.phases += rec.stats.phases;
  result_.rollouts += rec.stats.rolloutTally();
  if (!segment) {
    record(std::move(rec));
    if (!unstartable.empty())
      end(RunOutcome::ExecutionFailed, "the observed state is a dead end: " + unstartable);
    else
      end(cancelled() ? RunOutcome::Cancelled : RunOutcome::Budget);
    return std::nullopt;
  }
  rec.planned = true;
  rec.reason = toString(segment->reason);
  rec.tree = segment->tree;
  rec.num_controls = static_cast<int>(segment->controls.size());
  rec.transit = segment->transit.size() >= 2;
  rec.heuristic_predicted = segment->predicted_heuristic;
  rec.controls = segment->controls;
  rec.control_duration = segment->control_duration;
  rec.root_robot = segment->root.robot();
  rec.transit_path = segment->transit;
  rec.transit_lift_m = segment->transit_lift_m;
  return segment;
}

bool ClosedLoopRun::execute(const MotionSegment& segment, CycleRecord& rec) {
  executor_.setLabels(rec.cycle, result_.num_actions);
  timed([&] { executor_.beginSegment(segment); });
  ExecutionReport report;
  if (rec.transit) {
    report = timed([&] { return executor_.follow(segment.transit); });
    recordTransit(rec, report, segment.transit, segment.transit_lift_m);
  }
  // A transit stopped for moving an object (or by the reflex) leaves the segment's controls
  // without the state they were planned from: observe and replan.
  if (report.ok && report.displaced_object < 0 && !report.reflex) {
    report = timed([&] { return executor_.execute(segment.controls, segment.control_duration); });
    rec.executed_controls = report.executed_controls;
    if (report.aborted) rec.aborted = report.reason, ++result_.num_refused_controls;
    if (report.reflex) rec.reflex = true, ++result_.reflex_stops;
    const size_t done = static_cast<size_t>(rec.executed_controls);
    if (const std::optional<State> truth = executor_.groundTruth(); truth && done > 0 && done <= segment.predicted.size())
      rec.gap = modelGap(planner_, segment.predicted[done - 1], *truth);
  }
  result_.num_actions += rec.executed_controls;
  settleAndObserve(report);
  rec.heuristic_observed = task_.heuristic(q_, planner_.toolPose(q_));
  record(std::move(rec));
  if (!report.ok) end(RunOutcome::ExecutionFailed, report.reason);
  return report.ok;
}

ArmMove ClosedLoopRun::moveArm(int cycle, const char* reason, const ArmPath& plan) {
  CycleRecord move;
  move.cycle = cycle;
  move.reason = reason;
  move.stats.heuristic_start = move.heuristic_predicted = task_.heuristic(q_, planner_.toolPose(q_));
  double lift = 0;
  std::string why = "no free path found";
  const double before = clock_.elapsed();
  clock_.start();
  const std::optional<JointPath> path = plan(&lift, &why);
  clock_.stop();
  move.planning_time_s = clock_.elapsed() - before;
  ArmMove outcome = ArmMove::NoPath;
  if (path && path->size() >= 2) {
    move.planned = move.transit = true;
    move.transit_path = *path;
    move.transit_lift_m = lift;
    executor_.setLabels(cycle, result_.num_actions);
    ExecutionReport report = timed([&] { return executor_.follow(*path); });
    recordTransit(move, report, *path, lift);
    settleAndObserve(report);
    outcome = ArmMove::Moved;
    if (!report.ok) {
      outcome = ArmMove::Failed;
      end(RunOutcome::ExecutionFailed, report.reason);
    }
  } else {
    move.transit_stopped = why + ": the arm stays";
  }
  move.heuristic_observed = task_.heuristic(q_, planner_.toolPose(q_));
  record(std::move(move));
  return outcome;
}

void ClosedLoopRun::end(RunOutcome outcome, std::string message) {
  result_.outcome = outcome;
  result_.message = std::move(message);
}

RunResult ClosedLoopRun::finish(bool goal) {
  RunResult& r = result_;
  if (goal && r.outcome != RunOutcome::ExecutionFailed) r.outcome = RunOutcome::Goal;
  r.success = r.outcome == RunOutcome::Goal;
  if (!r.success && r.message.empty()) r.message = planner_.world().describeOffTable(q_);
  r.planning_time_s = clock_.elapsed();
  r.longest_poll_gap_s = std::max(r.longest_poll_gap_s, r.planning_time_s - last_poll_s_);
  r.final_state = q_;
  if (const std::optional<State> truth = executor_.groundTruth()) r.success_true = r.success && reached(*truth);
  r.heuristic_final = task_.heuristic(q_, planner_.toolPose(q_));
  for (int i = 0; i < q_.numObjects(); ++i)
    r.object_travel_m += std::hypot(q_.object(i).x - first_.object(i).x, q_.object(i).y - first_.object(i).y);
  r.trajectory = executor_.trajectory();
  if (!r.trajectory.empty()) r.execution_time_s = r.trajectory.back().time;
  r.rearrange_time_s = r.execution_time_s - r.transit_time_s;
  measurePaths(r);
  return std::move(r);
}

}  // namespace kdrrf
