// The benchmark suites: which tasks, scenes, budgets, planners, executor and planner settings
// reproduce an experiment of the paper (Ren et al., ICRA 2023, Sec. VI):
//   sim    Table I: "sim" scenes (grasping and relocating N = 36, sorting L = 3 x 3 objects),
//          budgets 180 s / 300 s, an exact executor, 100 trials.
//   real   Table II emulated in simulation: "real" scenes (N = 20, L = 3 x 2), budgets 60 s
//          (180 s for sorting with goals), an executor whose physics and perception differ from
//          the planner's model, linear speeds within 0.1 m/s as on the robot, 10 trials.
//   ablation  kdrrf-guided on the sim scenes with one ingredient switched off at a time.
//   quick  a smoke test of the whole pipeline in a few minutes: tiny scenes, 20 s budgets.
// docs/benchmark.md lists every number.
#pragma once

#include <string>
#include <vector>

#include "kdrrf/execution/simulated_executor.h"
#include "kdrrf/tasks/scene_generator.h"

namespace kdrrf::bench {

struct SuiteTask {
  std::string task;        // task type (tasks/task_registry.h)
  GeneratorOptions scene;  // how trial scenes are generated
  double budget_s = 0;     // planning-time budget of a trial
};

// A named variant of a registered planner: its preset with some parameters changed. The ablation
// suite's rows are variants of its full configuration.
struct SuiteVariant {
  std::string name;                 // the row's name in keys and reports
  std::string planner;              // the registered planner it changes
  std::vector<std::string> params;  // name=value, applied on the planner's preset
  // Parameters whose value is taken from another planner's preset on the same task (the paper's
  // stretch rule is a different value per task).
  std::string reference_planner;
  std::vector<std::string> reference_params;
  std::string ingredient;           // what the change switches off, for the report
};

struct Suite {
  std::string name;
  std::string title;                  // one line for reports
  std::string paper_table;            // "I" or "II": the paper's table that reports this experiment
  std::vector<SuiteTask> tasks;
  std::vector<std::string> planners;  // run by default: registered planners or the suite's variants
  std::vector<SuiteVariant> variants;
  int trials = 0;                     // per task and planner, by default
  ExecutorPerturbation perturbation;
  std::vector<std::string> params;    // planner parameters (name=value) on top of each planner's defaults
};

const std::vector<std::string>& suiteNames();
// Throws std::invalid_argument for an unknown name.
const Suite& findSuite(const std::string& name);
// The suite's task entry; throws std::invalid_argument when the suite has no such task.
const SuiteTask& suiteTask(const Suite& suite, const std::string& task);
// The suite's variant of that name, or nullptr.
const SuiteVariant* findVariant(const Suite& suite, const std::string& name);
// A few lines describing the suite (scenes, budgets, executor, parameters).
std::string describeSuite(const Suite& suite);

}  // namespace kdrrf::bench
