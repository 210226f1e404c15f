#include "kdrrf/cli/run_planner.h"

#include <cstdio>

#include <fmt/format.h>

#include "kdrrf/execution/simulated_run.h"
#include "kdrrf/model/random.h"
#include "kdrrf/planners/planner_registry.h"

namespace kdrrf::cli {

void addPlanOptions(CLI::App& cmd, PlanOptions& opts) {
  cmd.add_option("--planner", opts.planner, "kdrrf | kdrrf-uniform | dhrrt | kdrrt | r-kdrrt | kdrrf-guided | dhrrt-guided")
      ->check(CLI::IsMember(plannerNames()))
      ->capture_default_str();
  cmd.add_option("--seed", opts.seed, "seed of every random choice")->capture_default_str();
  cmd.add_option("--budget", opts.budget, "planning-time budget (s)")->check(CLI::PositiveNumber)->capture_default_str();
  cmd.add_option("--threads", opts.threads, "planner threads (the result is the same for every count)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd.add_option("--param", opts.params, "planner parameter name=value (repeatable); see docs/planners.md");
  cmd.add_option("--executor", opts.executor,
                 "the world that carries the plan out: simple (the planner's model, perturbed) or full "
                 "(free boxes under gravity, a torque-limited arm with a collision reflex; docs/run-format.md)")
      ->check(CLI::IsMember({"simple", "full"}))
      ->capture_default_str();
  cmd.add_flag("--smooth", opts.smooth,
               "with --executor full: the arm follows jerk-limited 1 kHz joint trajectories of each transit and each "
               "cycle's pushes, within the Franka's limits (docs/robot.md), instead of the raw segments");
  cmd.add_option("--friction-spread", opts.perturbation.friction_spread, "executor: relative friction mismatch")
      ->check(CLI::Range(0.0, 0.9));
  cmd.add_option("--mass-spread", opts.perturbation.mass_spread, "executor: relative mass mismatch")
      ->check(CLI::Range(0.0, 0.9));
  cmd.add_option("--size-spread", opts.perturbation.size_spread, "executor: relative size mismatch")
      ->check(CLI::Range(0.0, 0.5));
  cmd.add_option("--position-noise", opts.perturbation.position_noise, "executor: observation noise (m, std)")
      ->check(CLI::Range(0.0, 0.1));
  cmd.add_option("--yaw-noise", opts.perturbation.yaw_noise, "executor: observation noise (rad, std)")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--perception", opts.perception,
                 "executor: how objects are observed: gaussian (exact poses plus the noise above) or camera "
                 "(rendered camera image and AprilTags; the noise options are then unused), with options: "
                 "+predict (a missed tag's object takes the planner's prediction), +confirm (a goal seen with "
                 "tags missed is looked at again from the start configuration); docs/perception.md")
      ->check(CLI::IsMember(perceptionNames()))
      ->capture_default_str();
  cmd.add_option("--disturbance-period", opts.perturbation.disturbance_period,
                 "executor: push a random object every this many seconds (0: off)")
      ->check(CLI::Range(0.0, 1e6));
}

RunResult runPlanner(const Scene& scene, const PlanOptions& opts, bool progress) {
  ParamSet params = plannerParams(opts.planner, scene.task.type);
  for (const std::string& a : opts.params) params.setAssignment(a);
  SimulatedRunSpec spec;
  spec.planner_seed = deriveSeed(opts.seed, 0);
  spec.executor_seed = deriveSeed(opts.seed, 1);
  spec.perturbation = opts.perturbation;
  spec.executor = parseExecutorKind(opts.executor);
  spec.perception = parsePerception(opts.perception);
  spec.smooth = opts.smooth;
  spec.run.budget_s = opts.budget;
  spec.run.cancel = opts.cancel;
  spec.threads = opts.threads;
  if (progress) {
    spec.run.on_cycle = [](const CycleRecord& c, double elapsed) {
      std::fprintf(stderr, "\r\033[Kcycle %d  forest %d  trees %zu  h %.4f -> %.4f  %s  planning %.1f s", c.cycle,
                   c.stats.forest_size, c.stats.tree_sizes.size(), c.stats.heuristic_start, c.heuristic_observed,
                   c.reason.c_str(), elapsed);
      std::fflush(stderr);
    };
  }
  RunResult result = runSimulated(scene, params, spec);
  if (progress) std::fprintf(stderr, "\n");
  result.planner = opts.planner;
  result.seed = opts.seed;
  result.param_sources = parameterSources(opts.planner, scene.task.type, params);
  return result;
}

}  // namespace kdrrf::cli
