// One line of a results file (JSON Lines, docs/benchmark.md): a finished trial's settings and
// measurements, without its trajectory. resultLine() writes it; parseRecord() reads it back,
// checking the fields that report, merge and export rely on.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kdrrf/bench/trial.h"
#include "kdrrf/execution/closed_loop.h"
#include "kdrrf/perception/perception_log.h"

namespace kdrrf::bench {

inline constexpr const char* kLineFormat = "kdrrf-bench/1";
// The outcome of a trial that threw (scene generation, MuJoCo); besides closed_loop.h's outcomes.
inline constexpr const char* kErrorOutcome = "error";

// Where the trial ran.
struct Provenance {
  std::string host, cpu;
  int jobs = 1;     // trials run at the same time (planning time is wall time)
  int threads = 1;  // planner threads per trial
};

// What a trial cost, scene generation and execution included.
struct TrialCost {
  double wall_time_s = 0;
  double cpu_time_s = 0;  // of the trial's thread: below wall_time_s when the machine is oversubscribed
};

// `scene` is the trial's generated scene (its object and class counts go into the line).
nlohmann::json resultLine(const Trial& trial, const Scene& scene, const RunResult& run, const TrialCost& cost,
                          const Provenance& where);
// A trial that threw `message` before or while running.
nlohmann::json errorLine(const Trial& trial, const std::string& message, const TrialCost& cost,
                         const Provenance& where);

class RecordError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A results line, read back.
struct TrialRecord {
  std::string key, config, suite, task, planner, outcome, message;
  std::string variant;  // the suite's variant of `planner` (ablation rows), "" for the planner as registered
  int trial = 0;
  std::uint64_t scene_seed = 0;
  bool success = false;
  bool success_true = false;  // the goal on the executor's true state (= success where unknown)
  double budget_s = 0, planning_time_s = 0, execution_time_s = 0, wall_time_s = 0, cpu_time_s = 0;
  int num_actions = 0, num_transit_motions = 0, num_cycles = 0;
  int num_refused_controls = 0;           // 0 in lines written before it was recorded
  std::string executor = "simple";        // "simple" in lines written before it was recorded
  bool smooth = false;                    // the full executor followed smoothed trajectories
  // The generated scenes' physics options (scene.friction_cone, scene.robot_friction; the defaults
  // where absent): physicsSuffix(physics) is part of the label.
  GeneratorOptions physics;
  int reflex_stops = 0;
  // Per executed rearranging segment: the model gap (closed_loop.h ModelGap); empty in lines written before the field.
  std::vector<double> gap_object_mm, gap_yaw_rad, gap_tool_mm;
  double max_transit_displacement_m = 0;  // NaN in lines written before it was recorded
  // Transits: how many moved an object past the executor's tolerance, their executed time, and the
  // straight distances and lifts that bound their tool path (NaN in older lines).
  int num_transits_over_tolerance = 0;
  double transit_time_s = 0, transit_straight_m = 0, transit_lift_total_m = 0;
  PhaseTimes phases;                      // all zero in lines written before they were recorded
  RolloutTally rollouts;                  // likewise
  // --perception camera: the line's "perception" figures; absent for Gaussian noise.
  std::optional<PerceptionStats> perception;
  std::string perception_mode;  // its --perception name ("camera" in lines written before it was recorded)
  int scene_objects = 0, scene_classes = 0;  // of the generated scene; 0 when unknown (an error line)
  double transit_path_m = 0, rearrange_path_m = 0, transit_joint_rad = 0;
  double heuristic_start = 0, heuristic_final = 0;
  // NaN in lines written before they were recorded, and least_object_travel_m where the task has no
  // bound (RunResult).
  double object_travel_m = 0, least_object_travel_m = 0;
  nlohmann::json params, scene, perturbation;
  std::string host, cpu, finished_at, version;
  int jobs = 1, threads = 1;

  // The row a report gives the trial: the variant's name, else the planner's. Elliptic-cone,
  // full-executor and camera trials are rows of their own: "<label>@elliptic", "<label>@full",
  // "<label>@camera", "<label>@camera+predict"..., in the order of Trial::key().
  std::string label() const {
    const std::string& base = variant.empty() ? planner : variant;
    return base + physicsSuffix(physics) + (executor == "full" ? "@full" : "") +
           (perception ? "@" + perception_mode : "") + (smooth ? "@smooth" : "");
  }
};

// Throws RecordError naming the missing or mistyped field.
TrialRecord parseRecord(const nlohmann::json& line);

}  // namespace kdrrf::bench
