#include "kdrrf/execution/simulated_run.h"

#include <stdexcept>

#include "kdrrf/execution/full_executor.h"
#include "kdrrf/tasks/task_registry.h"

namespace kdrrf {

const char* toString(ExecutorKind k) { return k == ExecutorKind::Full ? "full" : "simple"; }

ExecutorKind parseExecutorKind(const std::string& name) {
  if (name == "simple") return ExecutorKind::Simple;
  if (name == "full") return ExecutorKind::Full;
  throw std::invalid_argument("executor: expected \"simple\" or \"full\", got \"" + name + "\"");
}

RunResult runSimulated(const Scene& scene, const ParamSet& params, const SimulatedRunSpec& spec) {
  const std::unique_ptr<Task> task = makeTask(scene);
  World world(scene);
  ForestPlanner planner(world, *task, params, spec.planner_seed, spec.threads);
  // The executor's Gamma has the planner's bounds: the robot executes what was planned.
  std::unique_ptr<Executor> executor;
  if (spec.executor == ExecutorKind::Full)
    executor = std::make_unique<FullExecutor>(scene, world.initialState(), planner.transition().params(),
                                              spec.perturbation, spec.executor_seed);
  else
    executor = std::make_unique<SimulatedExecutor>(scene, world.initialState(), planner.transition().params(),
                                                   spec.perturbation, spec.executor_seed);
  RunResult result = runClosedLoop(planner, *task, *executor, spec.run);
  result.task = scene.task.type;
  return result;
}

}  // namespace kdrrf
