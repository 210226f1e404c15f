#include "kdrrf/planners/planner_registry.h"

#include <algorithm>

#include <fmt/format.h>

#include "kdrrf/tasks/task_registry.h"

namespace kdrrf {
namespace {

// Sources, cited by every preset that makes the choice.
const char* const kDhrrt = "one tree in the task manifold, no transit";
const char* const kKdrrt = "kdRRT, its baseline (King et al. 2015): one tree grown until the goal";
const char* const kNoRoots = "unused: one tree at the current state, no roots to sample";

// Our additions, each with the measurement that made it part of the guided presets.
const char* const kOursSquare =
    "x^2 puts every root at the target; relocating N = 36: median 12.4 s vs 36.5 s with e^x "
    "(sim seeds 9001-9006; docs/planners.md, Our additions)";
const char* const kOursSortExp =
    "e^x keeps some mass on objects already near their goal (the ablation suite measures it)";
const char* const kOursGuided =
    "gradient-guided q_rand; dhRRT relocating median 8.4 s / 43.5 actions vs 25.3 s / 70.5 "
    "without (sim seeds 9001-9006; docs/planners.md, Our additions)";
const char* const kOursBehind =
    "roots behind their object: kdrrf-guided, sim suite, 20 trials a task, faster on grasping and "
    "sorting, slower on relocating, so uniform there (docs/planners.md, Our additions)";
const char* const kOursWrist =
    "roots that spare the wrist: kdrrf-guided sorting with goals planned in 0.55x the time "
    "(docs/planners.md, Our additions)";
const char* const kOursClearance =
    "roots and transit starts 8 mm clear of objects: fewer transits that drag a box the executor "
    "has a little off (docs/planners.md, Our additions)";
const char* const kOursJointMargin =
    "pushes stop 0.05 rad short of a joint limit, where the full executor's servo stops "
    "(docs/planners.md, Our additions)";
const char* const kOursSteered =
    "one steered control: sorting with goals, sim seeds 1-6, kdRRF 154 -> 119 actions, dhRRT 299 -> 209 "
    "(docs/planners.md, Our additions)";

// The parameters that only sampled roots read.
const char* const kRootParameters[] = {"root_selection",    "stretch",       "stretch_power",
                                       "root_min_distance", "root_max_distance", "root_bearing",
                                       "root_yaw",          "root_attempts", "ik_restarts",
                                       "root_joint_margin"};

bool singleTarget(const std::string& task) { return task == "grasping" || task == "relocating"; }

// The faithful kdRRF on `task`: the paper wherever it speaks (the declarations' sources), our
// values where it leaves one open.
PlannerPreset kdrrfPreset(const std::string& task) {
  PlannerPreset p = PlannerPreset::defaults();
  p.task = task;
  // p is in the heuristic's units: metres (grasping, relocating), squared metres summed over the
  // objects (sorting with goals), the hull terms (sorting).
  const double progress = task == "grasping" ? 0.03 : task == "relocating" ? 0.04 : 0.01;
  p.choose("progress", progress, ours("the paper gives no p; scaled to the heuristic's units"));
  if (task.rfind("sorting", 0) == 0) p.choose("control_duration", 0.4, fromDhrrtPaper("0.4 s pushes for sorting"));
  if (singleTarget(task))
    p.choose("stretch", "exp", fromPaper("Sec. IV-A: f = e^x avoids zero probability (one target: most gradients vanish)"));
  else
    p.choose("stretch", "power", fromPaper("Sec. IV-A: f = x^k stretches where every gradient is non-zero"));
  return p;
}

// dhRRT: kdRRF's engine reduced to one tree at the current state (kdRRF paper, Sec. III-B: with
// every transit empty the formulation reduces to dhRRT's).
PlannerPreset dhrrtPreset(const std::string& task) {
  PlannerPreset p = kdrrfPreset(task);
  p.choose("trees", 1, fromDhrrtPaper(kDhrrt));
  p.choose("transit", false, fromDhrrtPaper(kDhrrt));
  p.choose("horizon", "dynamic", fromDhrrtPaper("dynamic horizon"));
  p.choose("replan", true, fromDhrrtPaper("observe and replan"));
  for (const char* name : kRootParameters) p.choose(name, p.choice(name).value, fromDhrrtPaper(kNoRoots));
  return p;
}

// Our additions on top of a faithful preset: the reversed stretch rule, gradient-guided q_rand and,
// for sorting with goals, one steered control.
void addGuidance(PlannerPreset& p) {
  if (singleTarget(p.task)) {
    p.choose("stretch", "power", ours(kOursSquare));
    p.choose("stretch_power", 2.0, ours("the paper gives no k"));
  } else {
    p.choose("stretch", "exp", ours(kOursSortExp));
  }
  p.choose("rand_object_selection", "task", ours(kOursGuided));
  p.choose("joint_limit_margin", 0.05, ours(kOursJointMargin));
  p.choose("transit_clearance", 0.008, ours(kOursClearance));
  if (p.choice("trees").value != "1") p.choose("root_yaw", "wrist", ours(kOursWrist));
  p.choose("descent_bias", 0.5, ours(kOursGuided));
  if (p.task == "sorting-goals") p.choose("steered_controls", 1, ours(kOursSteered));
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
    p.summary = "kdRRF: 5 trees, transit motions, task-oriented roots (each choice's source below)";
  } else if (planner == "kdrrf-uniform") {
    p = kdrrfPreset(task_type);
    p.choose("root_selection", "uniform", fromPaper("Sec. IV-A: P(i) = 1/N by default"));
    p.summary = "kdRRF with uniform root selection, P(i) = 1/N (the paper's default, Sec. IV-A)";
  } else if (planner == "dhrrt") {
    p = dhrrtPreset(task_type);
    p.summary = "dhRRT: one tree at the current state in the task manifold, dynamic horizon";
  } else if (planner == "kdrrt" || planner == "r-kdrrt") {
    p = dhrrtPreset(task_type);
    p.choose("horizon", "goal", fromDhrrtPaper(kKdrrt));
    if (planner == "r-kdrrt")
      p.choose("replan", true, fromDhrrtPaper("r-kdRRT, its baseline: kdRRT that replans when the goal misses"));
    else
      p.choose("replan", false, fromDhrrtPaper(kKdrrt));
    p.summary = planner == "kdrrt" ? "kdRRT: one tree grown until the goal, executed open loop"
                                   : "r-kdRRT: kdRRT that observes and replans when the goal does not hold";
  } else if (planner == "kdrrf-guided") {
    p = kdrrfPreset(task_type);
    addGuidance(p);
    // Pushing-aware roots are kdRRF's alone (dhRRT has no roots to sample).
    const bool behind = task_type != "relocating";
    if (behind) p.choose("root_bearing", "behind", ours(kOursBehind));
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

nlohmann::json parameterSources(const std::string& planner, const std::string& task_type, const ParamSet& used) {
  const PlannerPreset preset = plannerPreset(planner, task_type);
  nlohmann::json j = nlohmann::json::object();
  for (const PresetChoice& c : preset.choices)
    j[c.name] = used.text(c.name) == c.value ? c.source.text() : std::string("set: by the run");
  return j;
}

namespace {
// A table cell: a '|' in the text is escaped, not a column separator.
std::string cell(const std::string& text) {
  std::string out;
  for (const char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}
}  // namespace

std::string parametersMarkdown() {
  std::string out =
      "# Planner parameters\n\n"
      "Generated by `kdrrf params --markdown` from the one table that declares every parameter\n"
      "(`src/kdrrf/planners/planner_parameters.cpp`); a test checks that this page is its output.\n"
      "A source is `paper` (the kdRRF paper, ICRA 2023), `dhRRT paper` (IROS 2022), `ours` (a value the\n"
      "papers leave open, or an addition: docs/planners.md) or `engine` (what executing on a robot\n"
      "needs, not the algorithm). Set any parameter with `--param name=value`.\n\n"
      "## Every parameter\n\n"
      "| parameter | default | range | what it does | source of the default |\n"
      "|---|---|---|---|---|\n";
  const ParamSet defaults = forestPlannerParams();
  for (const PlannerParameter& info : plannerParameters())
    out += fmt::format("| `{}` | {} | {} | {} | {} |\n", info.name, defaults.valueWithUnit(info.name),
                       cell(defaults.range(info.name)), cell(info.help), cell(info.source.text()));
  out += "\n## The presets\n\nEach preset's choices that differ from the defaults above, in value or source.\n";
  const PlannerPreset base = PlannerPreset::defaults();
  for (const std::string& planner : plannerNames()) {
    out += fmt::format("\n### `{}`\n\n", planner);
    std::string rows;
    for (const std::string& task : taskTypes()) {
      const PlannerPreset preset = plannerPreset(planner, task);
      if (task == taskTypes().front()) out += preset.summary + ".\n\n| task | parameter | value | source |\n|---|---|---|---|\n";
      for (const PresetChoice& c : preset.choices) {
        const PresetChoice& d = base.choice(c.name);
        if (c.value != d.value || c.source.text() != d.source.text())
          rows += fmt::format("| {} | `{}` | {} | {} |\n", task, c.name, c.value, cell(c.source.text()));
      }
    }
    out += rows;
  }
  return out;
}

}  // namespace kdrrf
