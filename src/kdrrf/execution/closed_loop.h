// The outer loop of Alg. 1: plan a motion segment from the observed state, follow its transit path,
// execute its controls, observe, and replan until the goal holds or the planning-time budget is
// spent. Planning time is what the planner spends; execution is not counted against the budget.
#pragma once

#include <atomic>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "kdrrf/execution/executor.h"
#include "kdrrf/perception/perception_log.h"
#include "kdrrf/planners/forest_planner.h"

namespace kdrrf {

enum class RunOutcome { Goal, Budget, OpenLoopMiss, ExecutionFailed, Cancelled };
const char* toString(RunOutcome o);

// The model gap of one executed rearranging segment: the planner's predicted state after the last
// executed control against the executor's true state at that instant.
struct ModelGap {
  double object_mm = 0;     // largest object position error
  int object = -1;          // the object it is
  double yaw_rad = 0;       // largest object yaw error
  double tool_mm = 0;       // tool centre point position error (planar, from the arm's joints)
  double tool_yaw_rad = 0;
};

// One planning cycle as it happened.
struct CycleRecord {
  int cycle = 0;
  double planning_time_s = 0;
  CycleStats stats;
  bool planned = false;           // a segment was chosen
  std::string reason;             // why the forest stopped (goal, progress, forest-limit)
  int tree = -1;
  int num_controls = 0;
  bool transit = false;
  double heuristic_predicted = 0;
  double heuristic_observed = 0;  // after execution, on the observed state
  std::vector<Twist2> controls;
  double control_duration = 0;    // s each control is applied for
  JointPath transit_path;
  // The arm at the chosen tree's root, where the controls start (the transit's end, or the arm as
  // observed when there is no transit); absent for a cycle that chose no segment or an arm move.
  std::optional<panda::Joints> root_robot;
  int executed_controls = 0;      // fewer than num_controls when the executor refused one
  std::string aborted;            // why the executor refused a control, or ""
  // The transit as executed (when `transit`): duration, tool travel, largest object displacement,
  // and why it stopped early ("" when it reached the root).
  ExecutionReport transit_report;
  double transit_lift_m = 0;      // of a lift-move-descend path; 0 for any other
  // Why the transit stopped early; for an arm move (look-again, return, leave-contact) that found
  // no path (`transit` false), why none was found.
  std::string transit_stopped;
  bool reflex = false;            // the collision reflex stopped this cycle's motion
  std::optional<ModelGap> gap;    // when controls were executed and the executor knows the truth
  // Heuristic decrease per executed action, observed (0 without actions).
  double progressPerAction() const {
    return executed_controls > 0 ? (stats.heuristic_start - heuristic_observed) / executed_controls : 0;
  }
};

struct RunResult {
  std::string planner, task, scene;
  std::string scene_yaml;              // the planner's scene, so that a run file is self-contained
  std::string executor = "simple";     // the executor's kind (Executor::kind)
  bool smooth = false;                 // the full executor followed smoothed trajectories
  std::uint64_t seed = 0;
  nlohmann::json params;
  // {name: source} of every parameter (planners/planner_registry.h parameterSources); empty when
  // the run was not made from a named planner.
  nlohmann::json param_sources = nlohmann::json::object();
  // The outcome is Goal: the goal holds on the last observed state (the loop stops on what it
  // sees), every object of that state is on the table, and no execution failed.
  bool success = false;
  // The goal on the executor's true last state, where the executor knows it (a simulation); it can
  // differ from `success` under observation noise.
  std::optional<bool> success_true;
  // --perception camera (execution/simulated_run.h): what the camera saw; absent for Gaussian noise.
  std::optional<PerceptionRun> perception;
  RunOutcome outcome = RunOutcome::Budget;
  std::string message;
  double budget_s = 0;
  double planning_time_s = 0;
  // The longest planning time between two reads of the budget, or after the last one: planning
  // time ends within this of the budget. On the wall clock, as planning_time_s.
  double longest_poll_gap_s = 0;
  double executor_wall_s = 0;          // wall time spent in the executor (moving, settling, observing)
  double execution_time_s = 0;         // simulated seconds of executed motion
  int num_actions = 0;                 // executed controls
  int num_refused_controls = 0;        // controls the executor refused (they would leave Q_valid)
  int reflex_stops = 0;                // motions the collision reflex stopped (full executor)
  int num_transit_motions = 0;
  double transit_path_length_m = 0;    // tool centre point path length in transit
  double rearrange_path_length_m = 0;  // tool centre point path length while rearranging
  double transit_joint_length_rad = 0;
  // The largest displacement of any object during one transit, at any physics step: a transit lies
  // in Q^R_free and should move nothing. Transits that moved one farther than the executor's
  // tolerance were stopped there and replanned.
  double max_transit_displacement_m = 0;
  double transit_tolerance_m = 0;
  int num_transits_over_tolerance = 0;
  // Executed time by phase (they sum to execution_time_s) and the transits' tool path against its
  // natural bound: the straight lines between each transit's ends plus twice its lift.
  double transit_time_s = 0, rearrange_time_s = 0;
  double transit_straight_m = 0, transit_lift_total_m = 0;
  double transitPathRatio() const {
    const double bound = transit_straight_m + 2 * transit_lift_total_m;
    return bound > 0 ? transit_path_length_m / bound : 0;
  }
  PhaseTimes phases;  // summed over the cycles
  RolloutTally rollouts;  // summed over the cycles
  double heuristic_start = 0, heuristic_final = 0;
  // The objects' planar travel between the first and the last observation, summed (m), and the
  // task's lower bound on it from the first (Task::leastObjectTravel; NaN where it has none).
  double object_travel_m = 0;
  double least_object_travel_m = std::numeric_limits<double>::quiet_NaN();
  State final_state;
  std::vector<CycleRecord> cycles;
  std::vector<TrajectoryFrame> trajectory;
};

// Called after every cycle (for a progress line).
using CycleCallback = std::function<void(const CycleRecord&, double elapsed_planning_s)>;

struct RunOptions {
  double budget_s = 180;
  const std::atomic<bool>* cancel = nullptr;
  CycleCallback on_cycle;
  TimeSource clock;  // what planning time is measured with; empty: the steady wall clock
};

RunResult runClosedLoop(ForestPlanner& planner, const Task& task, Executor& executor, const RunOptions& options);

}  // namespace kdrrf
