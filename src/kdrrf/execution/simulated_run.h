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
// full-physics world (FullExecutor).
enum class ExecutorKind { Simple, Full };
const char* toString(ExecutorKind k);
// "simple" or "full"; throws std::invalid_argument naming the value otherwise.
ExecutorKind parseExecutorKind(const std::string& name);
// How the executor observes objects: exact poses plus the perturbation's Gaussian noise (the
// default, as before), or a camera and AprilTags (execution/camera_executor.h). The camera takes
// two options of ours, each named by a suffix of "camera", in this order:
//  - "+predict": an object whose tag is missed takes the planner's prediction of where the last
//    segment left it, rather than its last seen pose (the hand hides what it pushes);
//  - "+confirm": a goal seen while some tag is missed is looked at again, with the arm moved back
//    to where the run started (where the first observation saw every object), before the run
//    ends on it.
struct Perception {
  bool camera = false;
  bool predict_missed = false;
  bool confirm_goal = false;
  // "gaussian", "camera", "camera+predict", "camera+confirm" or "camera+predict+confirm".
  std::string name() const;
  bool operator==(const Perception& o) const {
    return camera == o.camera && predict_missed == o.predict_missed && confirm_goal == o.confirm_goal;
  }
};
// One of perceptionNames(); throws std::invalid_argument naming the value and the choices otherwise.
Perception parsePerception(const std::string& name);
const std::vector<std::string>& perceptionNames();

struct SimulatedRunSpec {
  ExecutorKind executor = ExecutorKind::Simple;
  std::uint64_t planner_seed = 0;
  std::uint64_t executor_seed = 1;
  ExecutorPerturbation perturbation;
  Perception perception;  // Gaussian noise
  RunOptions run;
  int threads = 1;  // of the planner (the run is the same for every count)
  // The full executor follows jerk-limited 1 kHz trajectories of the segments
  // (execution/time_parametrization.h) instead of the raw segments.
  bool smooth = false;
};

// Throws for a scene the task cannot work on or parameters the planner refuses. A scene without
// robot.initial_joints gets them from its start tool pose (tasks/start_configuration.h).
RunResult runSimulated(const Scene& scene, const ParamSet& params, const SimulatedRunSpec& spec);

// The same assembly against an executor the caller brings (the Python module's robot bridge, a
// simulated executor built beforehand): its observations must have the scene's objects.
RunResult runOnExecutor(const Scene& scene, const ParamSet& params, std::uint64_t planner_seed, int threads,
                        Executor& executor, const RunOptions& run);

}  // namespace kdrrf
