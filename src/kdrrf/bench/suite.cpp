#include "kdrrf/bench/suite.h"

#include <stdexcept>

#include <fmt/format.h>

namespace kdrrf::bench {
namespace {

SuiteTask task(const std::string& type, const std::string& setup, double budget, int objects = 0, int classes = 0) {
  SuiteTask t;
  t.task = type;
  t.scene.setup = setup;
  t.scene.num_objects = objects;
  t.scene.num_classes = classes;
  t.budget_s = budget;
  return t;
}

// Table I (Sec. VI-A): N = 36 for grasping and relocating, L = 3 classes x 3 objects for both
// sorting tasks (the generator's "sim" defaults); 180 s and 300 s budgets; 100 trials.
Suite simSuite() {
  return {.name = "sim",
          .title = "simulation, paper Table I",
          .paper_table = "I",
          .tasks = {task("grasping", "sim", 180), task("relocating", "sim", 180), task("sorting", "sim", 300),
                    task("sorting-goals", "sim", 300)},
          .planners = {"kdrrf", "kdrrf-uniform", "dhrrt", "kdrrf-guided", "dhrrt-guided"},
          .variants = {},
          .trials = 100,
          .perturbation = {},
          .params = {}};
}

// Table II (Sec. VI-B) emulated: N = 20 and L = 3 x 2 (the generator's "real" defaults), 60 s
// budgets but 180 s for sorting with goals, 10 trials. The real robot's uncertainty is stood in for
// by an executor whose objects' friction and mass are off by up to 30 % and size by up to 5 %
// ("very roughly estimated", Sec. VI-B), with AprilTag-like observation noise of 3 mm and 0.02 rad;
// the sampled linear speed is bounded by 0.1 m/s as on the robot (Sec. VI).
ExecutorPerturbation realRobotMismatch() {
  ExecutorPerturbation p;
  p.friction_spread = 0.3;
  p.mass_spread = 0.3;
  p.size_spread = 0.05;
  p.position_noise = 0.003;
  p.yaw_noise = 0.02;
  return p;
}

Suite realSuite() {
  return {.name = "real",
          .title = "real-robot emulation, paper Table II",
          .paper_table = "II",
          .tasks = {task("grasping", "real", 60), task("relocating", "real", 60), task("sorting", "real", 60),
                    task("sorting-goals", "real", 180)},
          .planners = {"kdrrf", "kdrrf-uniform", "dhrrt", "kdrrf-guided", "dhrrt-guided"},
          .variants = {},
          .trials = 10,
          .perturbation = realRobotMismatch(),
          .params = {"max_linear_speed=0.1"}};
}

// Every task on 4 objects (sorting: 2 classes x 2), 20 s budgets, kdRRF and dhRRT, 2 trials: 16
// trials of at most 20 s planning each.
Suite quickSuite() {
  return {.name = "quick",
          .title = "quick smoke test (small scenes, short budgets; not comparable with the paper)",
          .paper_table = "I",
          .tasks = {task("grasping", "sim", 20, 4), task("relocating", "sim", 20, 4), task("sorting", "sim", 20, 4, 2),
                    task("sorting-goals", "sim", 20, 4, 2)},
          .planners = {"kdrrf", "dhrrt"},
          .variants = {},
          .trials = 2,
          .perturbation = {},
          .params = {}};
}

// Our best configuration, kdrrf-guided, on the sim scenes and budgets of Table I, with one
// ingredient switched off per row. With one tree rooted at the current state there is nothing to
// transit to, so "trees 5 -> 1" is the same run as "no transit motions"; the forest's own effect
// is measured with 2 trees instead (the smallest forest with a transit).
Suite ablationSuite() {
  const std::string full = "kdrrf-guided";
  Suite s = simSuite();
  s.name = "ablation";
  s.title = "ablation of kdrrf-guided, one ingredient off per row (sim scenes, Table I budgets)";
  s.paper_table = "";
  s.trials = 10;
  s.variants = {
      {"no-transit", full, {"transit=false", "trees=1"}, "", {}, "transit motions (one tree at the current state)"},
      {"two-trees", full, {"trees=2"}, "", {}, "trees 5 -> 2"},
      {"uniform-roots", full, {"root_selection=uniform"}, "", {}, "task-oriented root selection -> uniform"},
      {"paper-stretch", full, {}, "kdrrf", {"stretch"}, "our stretch rule -> the paper's"},
      {"plain-q_rand", full, {"rand_object_selection=uniform", "descent_bias=0"}, "", {}, "gradient-guided q_rand"},
      {"no-steering", full, {"steered_controls=0"}, "", {}, "steered controls"},
      {"uniform-bearing", full, {"root_bearing=uniform"}, "", {}, "roots behind their object -> uniform bearing"},
  };
  s.planners = {full};
  for (const SuiteVariant& v : s.variants) s.planners.push_back(v.name);
  return s;
}

const std::vector<Suite>& suites() {
  static const std::vector<Suite> all = {simSuite(), realSuite(), ablationSuite(), quickSuite()};
  return all;
}

}  // namespace

const std::vector<std::string>& suiteNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Suite& s : suites()) n.push_back(s.name);
    return n;
  }();
  return names;
}

const Suite& findSuite(const std::string& name) {
  for (const Suite& s : suites())
    if (s.name == name) return s;
  throw std::invalid_argument(fmt::format("unknown suite '{}' (known: {})", name, fmt::join(suiteNames(), ", ")));
}

const SuiteTask& suiteTask(const Suite& suite, const std::string& task) {
  for (const SuiteTask& t : suite.tasks)
    if (t.task == task) return t;
  std::vector<std::string> known;
  for (const SuiteTask& t : suite.tasks) known.push_back(t.task);
  throw std::invalid_argument(
      fmt::format("suite '{}' has no task '{}' (it has: {})", suite.name, task, fmt::join(known, ", ")));
}

const SuiteVariant* findVariant(const Suite& suite, const std::string& name) {
  for (const SuiteVariant& v : suite.variants)
    if (v.name == name) return &v;
  return nullptr;
}

std::string describeSuite(const Suite& suite) {
  std::string out = fmt::format("suite {}: {}\n", suite.name, suite.title);
  for (const SuiteTask& t : suite.tasks) {
    const std::string objects = t.scene.num_objects > 0 ? fmt::format("{}", t.scene.num_objects) : "default";
    const std::string classes = t.scene.num_classes > 0 ? fmt::format(", {} classes", t.scene.num_classes) : "";
    out += fmt::format("  {}: '{}' scenes, objects {}{}, budget {} s\n", t.task, t.scene.setup, objects, classes,
                       t.budget_s);
  }
  out += fmt::format("  planners: {}; {} trials per task and planner\n", fmt::join(suite.planners, ", "), suite.trials);
  const ExecutorPerturbation& p = suite.perturbation;
  out += fmt::format(
      "  executor: friction_spread {}, mass_spread {}, size_spread {}, position_noise {} m, yaw_noise {} rad, "
      "disturbance_period {} s\n",
      p.friction_spread, p.mass_spread, p.size_spread, p.position_noise, p.yaw_noise, p.disturbance_period);
  for (const SuiteVariant& v : suite.variants)
    out += fmt::format("  variant {}: {} without {} ({}{}{})\n", v.name, v.planner, v.ingredient, fmt::join(v.params, " "),
                       v.params.empty() || v.reference_params.empty() ? "" : " ",
                       v.reference_params.empty() ? ""
                                                  : fmt::format("{} as {}", fmt::join(v.reference_params, " "),
                                                                v.reference_planner));
  out += fmt::format("  planner parameters: {}\n", suite.params.empty() ? "defaults" : fmt::format("{}", fmt::join(suite.params, " ")));
  return out;
}

}  // namespace kdrrf::bench
