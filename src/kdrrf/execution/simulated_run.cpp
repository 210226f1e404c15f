#include "kdrrf/execution/simulated_run.h"

#include <stdexcept>

#include "kdrrf/execution/camera_executor.h"
#include "kdrrf/tasks/task_registry.h"

namespace kdrrf {

const char* toString(Perception p) { return p == Perception::Camera ? "camera" : "gaussian"; }

Perception parsePerception(const std::string& name) {
  if (name == "gaussian") return Perception::Gaussian;
  if (name == "camera") return Perception::Camera;
  throw std::invalid_argument("unknown perception '" + name + "' (gaussian or camera)");
}

const std::vector<std::string>& perceptionNames() {
  static const std::vector<std::string> names = {"gaussian", "camera"};
  return names;
}

RunResult runSimulated(const Scene& scene, const ParamSet& params, const SimulatedRunSpec& spec) {
  const std::unique_ptr<Task> task = makeTask(scene);
  World world(scene);
  ForestPlanner planner(world, *task, params, spec.planner_seed, spec.threads);
  // The executor's Gamma has the planner's bounds: the robot executes what was planned.
  auto executor = std::make_unique<SimulatedExecutor>(scene, world.initialState(), planner.transition().params(),
                                                      spec.perturbation, spec.executor_seed);
  RunResult result;
  if (spec.perception == Perception::Camera) {
    CameraExecutor camera(std::move(executor), scene);
    result = runClosedLoop(planner, *task, camera, spec.run);
    PerceptionRun& p = result.perception.emplace();
    p.camera = camera.perception().world().camera();
    for (const ObjectSpec& o : camera.inner().world().scene().objects) p.object_sizes.push_back({o.size_x, o.size_y, o.size_z});
    p.frames = camera.perceptionFrames();
  } else {
    result = runClosedLoop(planner, *task, *executor, spec.run);
  }
  result.task = scene.task.type;
  return result;
}

}  // namespace kdrrf
