#include "kdrrf/planners/planner_registry.h"

#include <algorithm>

#include <fmt/format.h>

#include "kdrrf/tasks/task_registry.h"

namespace kdrrf {
namespace {

// Sources, cited by every preset that makes the choice.
const char* const kKdrrfAlg = "kdRRF paper (ICRA 2023), Alg. 1-4";
const char* const kKdrrfRoots = "kdRRF paper, Sec. IV-A: task-oriented root sampling";
const char* const kKdrrfUniform = "kdRRF paper, Sec. IV-A: P(i) = 1/N by default";
const char* const kKdrrfExp = "kdRRF paper, Sec. IV-A: f = e^x where most gradients vanish (one target)";
const char* const kKdrrfPower = "kdRRF paper, Sec. IV-A: f = x^k where every gradient is non-zero";
const char* const kDhrrt = "dhRRT paper (IROS 2022): one tree in the task manifold, no transit";
const char* const kKdrrt = "kdRRT (King et al. 2015): one tree grown until the goal";
const char* const kSpeeds = "kdRRF paper, Sec. V: |v| <= 0.2 m/s, |omega| <= 1 rad/s in simulation";
const char* const kUniformControls = "kdRRF paper, Alg. 3: the C controls are sampled";
const char* const kPlainSampleState =
    "plain kinodynamic RRT: the papers leave SampleState open; no heuristic in q_rand";
const char* const kDuration = "dhRRT paper (IROS 2022): 0.2 s pushes, 0.4 s for sorting";

// Our additions, each with the measurement that made it part of the guided presets.
const char* const kOursSquare =
    "ours: x^2 puts every root at the target; relocating N = 36: median 12.4 s vs 36.5 s with e^x "
    "(sim seeds 9001-9006)";
const char* const kOursSortExp =
    "ours: e^x keeps some mass on objects already near their goal (the ablation suite measures it)";
const char* const kOursGuided =
    "ours: gradient-guided q_rand; dhRRT relocating median 8.4 s / 43.5 actions vs 25.3 s / 70.5 "
    "without (sim seeds 9001-9006)";
const char* const kOursBehind =
    "ours: kdrrf-guided, sim suite, 20 trials a task: grasping median 6.4 -> 2.1 s, sorting 14.5 -> "
    "11.0 s and 54.2 -> 48.6 actions, sorting with goals 131.1 -> 110.6 actions; relocating worse "
    "(5.2 -> 7.1 s), so uniform there";
const char* const kOursSteered =
    "ours: sorting with goals, sim seeds 1-6: kdRRF 154 -> 119 actions, 29 -> 19 s; dhRRT 299 -> 209 "
    "actions; no gain on the other tasks";

bool singleTarget(const std::string& task) { return task == "grasping" || task == "relocating"; }

// The faithful kdRRF on `task`: the paper wherever it speaks, the plain RRT choice elsewhere.
PlannerPreset kdrrfPreset(const std::string& task) {
  PlannerPreset p;
  p.task = task;
  p.trees = {5, "ours: the paper gives no N_tree"};
  p.transit = {true, kKdrrfAlg};
  p.horizon = {"dynamic", "kdRRF paper, Sec. IV-B, Alg. 4: progress p or S_max"};
  p.replan = {true, kKdrrfAlg};
  // p is in the heuristic's units: metres (grasping, relocating), squared metres summed over the
  // objects (sorting with goals), the hull terms (sorting).
  const double progress = task == "grasping" ? 0.03 : task == "relocating" ? 0.04 : 0.01;
  p.progress = {progress, "ours: the paper gives no p; scaled to the heuristic's units"};
  p.max_forest_size = {200, "ours: the paper gives no S_max"};
  p.controls = {5, "ours: the paper gives no C"};
  p.control_duration = {task.rfind("sorting", 0) == 0 ? 0.4 : 0.2, kDuration};
  p.steered_controls = {0, kUniformControls};
  p.max_linear_speed = {0.2, kSpeeds};
  p.max_angular_speed = {1.0, kSpeeds};
  p.root_selection = {"task", kKdrrfRoots};
  p.stretch = singleTarget(task) ? Sourced<std::string>{"exp", kKdrrfExp} : Sourced<std::string>{"power", kKdrrfPower};
  p.stretch_power = {2.0, "ours: the paper gives no k"};
  p.root_bearing = {"uniform", "kdRRF paper, Sec. IV-A: the pose is sampled near the object, no bearing given"};
  p.rand_object_selection = {"uniform", kPlainSampleState};
  p.descent_bias = {0.0, kPlainSampleState};
  return p;
}

// dhRRT: kdRRF's engine reduced to one tree at the current state (kdRRF paper, Sec. III-B: with
// every transit empty the formulation reduces to dhRRT's).
PlannerPreset dhrrtPreset(const std::string& task) {
  PlannerPreset p = kdrrfPreset(task);
  p.trees = {1, kDhrrt};
  p.transit = {false, kDhrrt};
  p.horizon = {"dynamic", "dhRRT paper: dynamic horizon"};
  p.replan = {true, "dhRRT paper: observe and replan"};
  p.root_selection = {"task", "unused: no roots besides the current state"};
  return p;
}

// Our additions on top of a faithful preset: the reversed stretch rule, gradient-guided q_rand and,
// for sorting with goals, one steered control. They are what the planners did before the presets
// followed the papers (results/sim-2026-12-13.jsonl measured them as "kdrrf" and "dhrrt").
void addGuidance(PlannerPreset& p) {
  p.stretch = singleTarget(p.task) ? Sourced<std::string>{"power", kOursSquare}
                                   : Sourced<std::string>{"exp", kOursSortExp};
  p.rand_object_selection = {"task", kOursGuided};
  p.descent_bias = {0.5, kOursGuided};
  if (p.task == "sorting-goals") p.steered_controls = {1, kOursSteered};
}

}  // namespace

const std::vector<std::string>& plannerNames() {
  static const std::vector<std::string> names = {"kdrrf", "kdrrf-uniform", "dhrrt", "kdrrt",
                                                 "r-kdrrt", "kdrrf-guided", "dhrrt-guided"};
  return names;
}

PlannerPreset plannerPreset(const std::string& planner, const std::string& task_type) {
  const std::vector<std::string>& tasks = taskTypes();
  if (std::find(tasks.begin(), tasks.end(), task_type) == tasks.end())
    throw ParamError(fmt::format("unknown task type '{}' (known: {})", task_type, fmt::join(tasks, ", ")));
  PlannerPreset p;
  if (planner == "kdrrf") {
    p = kdrrfPreset(task_type);
    p.summary = "kdRRF as its paper describes it: 5 trees, transit motions, task-oriented roots";
  } else if (planner == "kdrrf-uniform") {
    p = kdrrfPreset(task_type);
    p.root_selection = {"uniform", kKdrrfUniform};
    p.summary = "kdRRF with uniform root selection (the paper's comparison in Sec. V)";
  } else if (planner == "dhrrt") {
    p = dhrrtPreset(task_type);
    p.summary = "dhRRT: one tree at the current state in the task manifold, dynamic horizon";
  } else if (planner == "kdrrt" || planner == "r-kdrrt") {
    p = dhrrtPreset(task_type);
    p.horizon = {"goal", kKdrrt};
    p.replan = planner == "r-kdrrt" ? Sourced<bool>{true, "r-kdRRT: kdRRT that replans when the goal misses"}
                                    : Sourced<bool>{false, kKdrrt};
    p.summary = planner == "kdrrt" ? "kdRRT: one tree grown until the goal, executed open loop"
                                   : "r-kdRRT: kdRRT that observes and replans when the goal does not hold";
  } else if (planner == "kdrrf-guided") {
    p = kdrrfPreset(task_type);
    addGuidance(p);
    // Pushing-aware roots are kdRRF's alone (dhRRT has no roots to sample).
    const bool behind = task_type != "relocating";
    if (behind) p.root_bearing = {"behind", kOursBehind};
    p.summary = std::string("kdRRF with our additions: x^2 stretch, gradient-guided q_rand, steered controls") +
                (behind ? ", roots behind their object" : "");
  } else if (planner == "dhrrt-guided") {
    p = dhrrtPreset(task_type);
    addGuidance(p);
    p.summary = "dhRRT with our additions to q_rand and the controls (the same as kdrrf-guided's)";
  } else {
    throw ParamError(fmt::format("unknown planner '{}' (known: {})", planner, fmt::join(plannerNames(), ", ")));
  }
  p.planner = planner;
  return p;
}

ParamSet plannerParams(const std::string& planner, const std::string& task_type) {
  return toParams(plannerPreset(planner, task_type));
}

}  // namespace kdrrf
