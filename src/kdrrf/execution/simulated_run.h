// One closed-loop run of a planner on a scene against a simulated executor: the assembly that the
// CLI, the benchmark and the tests share (task from the scene, planner world, planner, executor).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "kdrrf/execution/closed_loop.h"
#include "kdrrf/execution/simulated_executor.h"

namespace kdrrf {

// Which world carries the plan out: the planner's own model perturbed (SimulatedExecutor), or the
// full-physics world (FullExecutor, issue #13).
enum class ExecutorKind { Simple, Full };
const char* toString(ExecutorKind k);
// "simple" or "full"; throws std::invalid_argument naming the value otherwise.
ExecutorKind parseExecutorKind(const std::string& name);
// How the executor observes objects: exact poses plus the perturbation's Gaussian noise (the
// default, as before), or a camera and AprilTags (execution/camera_executor.h).
enum class Perception { Gaussian, Camera };
const char* toString(Perception p);
// "gaussian" | "camera"; throws std::invalid_argument otherwise.
Perception parsePerception(const std::string& name);
const std::vector<std::string>& perceptionNames();

struct SimulatedRunSpec {
  ExecutorKind executor = ExecutorKind::Simple;
  std::uint64_t planner_seed = 0;
  std::uint64_t executor_seed = 1;
  ExecutorPerturbation perturbation;
  Perception perception = Perception::Gaussian;
  RunOptions run;
  int threads = 1;  // of the planner (the run is the same for every count)
};

// Throws for a scene the task cannot work on or parameters the planner refuses. A scene without
// robot.initial_joints gets them from its start tool pose (tasks/start_configuration.h).
RunResult runSimulated(const Scene& scene, const ParamSet& params, const SimulatedRunSpec& spec);

// The same assembly against an executor the caller brings (the Python module's robot bridge, a
// simulated executor built beforehand): its observations must have the scene's objects.
RunResult runOnExecutor(const Scene& scene, const ParamSet& params, std::uint64_t planner_seed, int threads,
                        Executor& executor, const RunOptions& run);

}  // namespace kdrrf
