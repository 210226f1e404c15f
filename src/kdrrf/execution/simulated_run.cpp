#include "kdrrf/execution/simulated_run.h"

#include <functional>
#include <memory>
#include <stdexcept>

#include "kdrrf/execution/camera_executor.h"
#include "kdrrf/execution/full_executor.h"
#include "kdrrf/tasks/start_configuration.h"
#include "kdrrf/tasks/task_registry.h"

namespace kdrrf {

std::string Perception::name() const {
  if (!camera) return "gaussian";
  return std::string("camera") + (predict_missed ? "+predict" : "") + (confirm_goal ? "+confirm" : "");
}

const std::vector<std::string>& perceptionNames() {
  static const std::vector<std::string> names = {"gaussian", "camera", "camera+predict", "camera+confirm",
                                                 "camera+predict+confirm"};
  return names;
}

Perception parsePerception(const std::string& name) {
  for (const bool predict : {false, true})
    for (const bool confirm : {false, true}) {
      const Perception p{true, predict, confirm};
      if (name == p.name()) return p;
    }
  if (name == "gaussian") return {};
  std::string choices;
  for (const std::string& n : perceptionNames()) choices += (choices.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown perception '" + name + "' (one of " + choices + ")");
}

const char* toString(ExecutorKind k) { return k == ExecutorKind::Full ? "full" : "simple"; }

ExecutorKind parseExecutorKind(const std::string& name) {
  if (name == "simple") return ExecutorKind::Simple;
  if (name == "full") return ExecutorKind::Full;
  throw std::invalid_argument("executor: expected \"simple\" or \"full\", got \"" + name + "\"");
}

namespace {

// Task, planner world and planner for the scene, then the closed loop against the executor that
// `executor_for` builds (it may use the planner: the simulated executor takes its Gamma bounds).
RunResult runAssembled(const Scene& given, const ParamSet& params, std::uint64_t planner_seed, int threads,
                       const std::function<Executor&(const Scene&, const World&, const ForestPlanner&)>& executor_for,
                       const RunOptions& run) {
  const Scene scene = withStartJoints(given);  // a scene without robot.initial_joints gets them by IK
  const std::unique_ptr<Task> task = makeTask(scene);
  World world(scene);
  ForestPlanner planner(world, *task, params, planner_seed, threads);
  RunResult result = runClosedLoop(planner, *task, executor_for(scene, world, planner), run);
  result.task = scene.task.type;
  return result;
}

}  // namespace

RunResult runSimulated(const Scene& scene, const ParamSet& params, const SimulatedRunSpec& spec) {
  if (spec.smooth && spec.executor != ExecutorKind::Full)
    throw std::invalid_argument("smooth: works with the full executor only (the simple one sets the arm along the "
                                "segments as planned); use --executor full");
  if (spec.executor == ExecutorKind::Full && spec.perception.camera)
    throw std::invalid_argument("perception camera: works with the simple executor only (the camera looks at its "
                                "world's true state); use --executor simple or --perception gaussian");
  std::unique_ptr<Executor> executor;
  CameraExecutor* camera = nullptr;
  const auto make = [&](const Scene& s, const World& world, const ForestPlanner& planner) -> Executor& {
    // The executor's Gamma has the planner's bounds: the robot executes what was planned.
    if (spec.executor == ExecutorKind::Full) {
      auto full = std::make_unique<FullExecutor>(s, world.initialState(), planner.transition().params(),
                                                 spec.perturbation, spec.executor_seed);
      if (spec.smooth) full->smoothWith(SmoothingOptions{});
      executor = std::move(full);
    } else {
      auto simple = std::make_unique<SimulatedExecutor>(s, world.initialState(), planner.transition().params(),
                                                        spec.perturbation, spec.executor_seed);
      if (spec.perception.camera) {
        auto wrapped = std::make_unique<CameraExecutor>(std::move(simple), s, spec.perception.predict_missed,
                                                        spec.perception.confirm_goal);
        camera = wrapped.get();
        executor = std::move(wrapped);
      } else {
        executor = std::move(simple);
      }
    }
    return *executor;
  };
  RunResult result = runAssembled(scene, params, spec.planner_seed, spec.threads, make, spec.run);
  result.smooth = spec.smooth;
  if (camera) {
    PerceptionRun& p = result.perception.emplace();
    p.mode = spec.perception.name();
    p.camera = camera->perception().world().camera();
    for (const ObjectSpec& o : camera->inner().world().scene().objects) p.object_sizes.push_back({o.size_x, o.size_y, o.size_z});
    p.frames = camera->perceptionFrames();
  }
  return result;
}

RunResult runOnExecutor(const Scene& scene, const ParamSet& params, std::uint64_t planner_seed, int threads,
                        Executor& executor, const RunOptions& run) {
  const auto given = [&](const Scene&, const World&, const ForestPlanner&) -> Executor& { return executor; };
  return runAssembled(scene, params, planner_seed, threads, given, run);
}

}  // namespace kdrrf
