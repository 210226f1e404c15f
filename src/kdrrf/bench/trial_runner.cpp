#include "kdrrf/bench/trial_runner.h"

#include <time.h>

#include <chrono>
#include <exception>
#include <memory>

#include "kdrrf/execution/run_json.h"
#include "kdrrf/execution/simulated_run.h"
#include "kdrrf/planners/planner_registry.h"

namespace kdrrf::bench {
namespace {

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Wall and CPU time since construction, on the constructing thread.
class CostMeter {
 public:
  TrialCost cost() const {
    return {std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_).count(), threadCpuSeconds() - cpu_};
  }

 private:
  std::chrono::steady_clock::time_point wall_ = std::chrono::steady_clock::now();
  double cpu_ = threadCpuSeconds();
};

}  // namespace

TrialRun runTrial(const Trial& trial, const TrialRunOptions& options) {
  const CostMeter meter;
  TrialRun out;
  try {
    // The same scene for every planner of this trial index: (task, scene seed, options) alone.
    const Scene scene = generateScene(trial.task, trial.scene_seed, trial.scene);
    SimulatedRunSpec spec;
    spec.planner_seed = trial.plannerSeed();
    spec.executor_seed = trial.executorSeed();
    spec.perturbation = trial.perturbation;
    spec.executor = trial.executor;
    spec.perception = parsePerception(trial.perception);
    spec.smooth = trial.smooth;
    spec.run.budget_s = trial.budget_s;
    spec.run.cancel = options.cancel;
    spec.threads = options.where.threads;
    RunResult result = runSimulated(scene, trial.params, spec);
    // A run that ended for any other reason finished: its line is kept even if Ctrl-C came just after.
    if (result.outcome == RunOutcome::Cancelled) {
      out.cancelled = true;
      return out;
    }
    result.planner = trial.planner;
    result.task = trial.task;
    result.seed = trial.scene_seed;
    out.line = resultLine(trial, scene, result, meter.cost(), options.where);
    if (options.keep_run) {
      result.param_sources = parameterSources(trial.planner, trial.task, trial.params);
      nlohmann::json run_json = toJson(result);
      run_json["bench"] = {{"key", trial.key()}, {"settings", trial.settings()}};
      out.run = std::move(run_json);
    }
  } catch (const std::exception& e) {
    if (options.cancel && options.cancel->load()) {
      out.cancelled = true;
      return out;
    }
    out.line = errorLine(trial, e.what(), meter.cost(), options.where);
  }
  return out;
}

}  // namespace kdrrf::bench
