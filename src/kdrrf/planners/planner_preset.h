// A planner preset: the typed configuration of the forest engine that a planner name stands for on
// one task. Every choice carries its source: the section of a paper that prescribes it, or "ours"
// with the measurement that justifies it, so that `kdrrf params` and docs/planners.md can say why
// each value is what it is. A preset becomes the engine's ParamSet (toParams), on top of which a
// user's `--param` overrides are applied.
#pragma once

#include <functional>
#include <string>

#include "kdrrf/planners/params.h"

namespace kdrrf {

// A value and where it comes from.
template <typename T>
struct Sourced {
  T value{};
  std::string source;
};

struct PlannerPreset {
  std::string planner, task;
  std::string summary;  // one line: what the configuration is

  // Forest shape and horizon (Alg. 1, 2, 4).
  Sourced<long> trees;
  Sourced<bool> transit;
  Sourced<std::string> horizon;  // "dynamic" | "goal"
  Sourced<bool> replan;
  Sourced<double> progress;
  Sourced<long> max_forest_size;
  // Controls (Alg. 3).
  Sourced<long> controls;
  Sourced<double> control_duration;
  Sourced<long> steered_controls;
  Sourced<double> max_linear_speed, max_angular_speed;
  // Root sampling (Sec. IV-A).
  Sourced<std::string> root_selection;  // "uniform" | "task"
  Sourced<std::string> stretch;         // "exp" | "power"
  Sourced<double> stretch_power;
  Sourced<std::string> root_bearing;  // "uniform" | "behind"
  // SampleState of Alg. 3 (the papers leave it open).
  Sourced<std::string> rand_object_selection;  // "uniform" | "task"
  Sourced<double> descent_bias;
};

// Calls `visit(parameter name, value as text, source)` for every choice, in declaration order.
void forEachChoice(const PlannerPreset& preset,
                   const std::function<void(const std::string&, const std::string&, const std::string&)>& visit);

// The engine's parameters (forestPlannerParams()) with the preset's choices set.
ParamSet toParams(const PlannerPreset& preset);

// One line per choice: parameter, value, source.
std::string describePreset(const PlannerPreset& preset);

}  // namespace kdrrf
