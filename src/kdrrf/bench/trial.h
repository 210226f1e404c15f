// One benchmark trial: a planner on a generated scene of a task, with everything that defines the
// run (scene seed and generator options, budget, planner parameters, executor perturbation).
// A trial is identified by its key, "suite/task/planner/seed-S" with S the scene seed, and its
// settings have a fingerprint, so that a results file can tell a trial it already holds from one
// made with other settings under the same key.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kdrrf/bench/suite.h"
#include "kdrrf/execution/simulated_run.h"
#include "kdrrf/planners/params.h"

namespace kdrrf::bench {

struct Trial {
  std::string suite, task, planner;
  std::string variant;           // the suite's variant of `planner` (suite.h), "" for none
  int index = 0;                 // t: scene seed = first seed + t
  std::uint64_t scene_seed = 0;
  GeneratorOptions scene;
  double budget_s = 0;
  ParamSet params;               // the planner's parameters with the suite's and the user's overrides
  ExecutorPerturbation perturbation;
  ExecutorKind executor = ExecutorKind::Simple;  // a full-executor trial's key and row end in "@full"
  std::string perception = "gaussian";  // how the executor observes (execution/simulated_run.h); "camera...": "@camera..."
  bool smooth = false;  // the full executor follows smoothed trajectories; key and row end in "@smooth"

  // "suite/task/L/seed-S" with L the variant's name, else the planner's.
  std::string key() const;
  // Seeds of the planner and of the executor: functions of (task, scene seed) only, so every
  // planner sees the same executor noise on a trial and a trial replays whatever the scheduling.
  std::uint64_t plannerSeed() const;
  std::uint64_t executorSeed() const;
  // What defines the trial, as JSON (the fingerprint's input).
  nlohmann::json settings() const;
  // 16 hex digits of a 64-bit FNV-1a hash of settings().dump().
  std::string fingerprint() const;
};

// "@elliptic" and "@robot-mu<value>" for the scene physics that differ from the defaults, in that
// order; "" for the defaults.
std::string physicsSuffix(const GeneratorOptions& scene);

std::string trialKey(const std::string& suite, const std::string& task, const std::string& planner,
                     std::uint64_t scene_seed);

// Which part of a suite to run, as given on the command line.
struct TrialRequest {
  std::vector<std::string> tasks;     // empty: the suite's
  std::vector<std::string> planners;  // empty: the suite's
  int trials = 0;                     // <= 0: the suite's
  double budget_scale = 1;
  std::uint64_t first_seed = 1;
  std::vector<std::string> params;    // name=value, applied after the suite's
  ExecutorKind executor = ExecutorKind::Simple;
  std::string perception = "gaussian";  // gaussian | camera
  bool smooth = false;                  // with executor Full (SimulatedRunSpec::smooth)
  // The generated scenes' physics.friction_cone and physics.robot_friction (the planner's model and
  // the simple executor's); trials with other than the defaults are keyed and reported as
  // <planner>@elliptic, <planner>@robot-mu0.5 (physicsSuffix).
  FrictionCone friction_cone = FrictionCone::Pyramidal;
  double robot_friction = PhysicsSpec{}.robot_friction;
};

// The trials in a fixed order: task (suite order), then trial index, then planner (request
// order). A name is a registered planner or one of the suite's variants; a variant whose
// parameters equal its planner's on a task is not run there (the report says so). Throws
// std::invalid_argument for a task the suite lacks, an unknown planner, a bad budget scale, and
// ParamError for a bad parameter.
std::vector<Trial> planTrials(const Suite& suite, const TrialRequest& request);

nlohmann::json toJson(const GeneratorOptions& options);
nlohmann::json toJson(const ExecutorPerturbation& p);

}  // namespace kdrrf::bench
