#include "kdrrf/execution/simulated_run.h"

#include "kdrrf/tasks/task_registry.h"

namespace kdrrf {

RunResult runSimulated(const Scene& scene, const ParamSet& params, const SimulatedRunSpec& spec) {
  const std::unique_ptr<Task> task = makeTask(scene);
  World world(scene);
  ForestPlanner planner(world, *task, params, spec.planner_seed, spec.threads);
  // The executor's Gamma has the planner's bounds: the robot executes what was planned.
  SimulatedExecutor executor(scene, world.initialState(), planner.transition().params(), spec.perturbation,
                             spec.executor_seed);
  RunResult result = runClosedLoop(planner, *task, executor, spec.run);
  result.task = scene.task.type;
  return result;
}

}  // namespace kdrrf
