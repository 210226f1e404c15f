// A planner preset: the configuration of the forest engine that a planner name stands for on one
// task. It holds every parameter, each with its source (planner_parameters.h): the place in a paper
// that prescribes it, "ours" (a value the papers leave open, or an addition the docs measure), or
// "engine" (what executing on a robot needs). `kdrrf params` prints it and the run file records
// it. A preset becomes the engine's ParamSet (toParams), on top of which a user's `--param`
// overrides are applied.
#pragma once

#include <string>
#include <vector>

#include "kdrrf/planners/params.h"
#include "kdrrf/planners/planner_parameters.h"

namespace kdrrf {

struct PresetChoice {
  std::string name;
  std::string value;  // as ParamSet::set reads it
  ParamSource source;
};

struct PlannerPreset {
  std::string planner, task;
  std::string summary;  // one line: what the configuration is
  std::vector<PresetChoice> choices;  // every parameter, in declaration order

  // Every parameter at its default, each with its declaration's source.
  static PlannerPreset defaults();
  // Sets a parameter's value and source; throws std::logic_error for an unknown name.
  void choose(const std::string& name, const std::string& value, ParamSource source);
  void choose(const std::string& name, const char* value, ParamSource source) {
    choose(name, std::string(value), std::move(source));
  }
  void choose(const std::string& name, bool value, ParamSource source);
  void choose(const std::string& name, long value, ParamSource source);
  void choose(const std::string& name, int value, ParamSource source) { choose(name, long{value}, std::move(source)); }
  void choose(const std::string& name, double value, ParamSource source);
  const PresetChoice& choice(const std::string& name) const;
};

// The engine's parameters (forestPlannerParams()) with the preset's values set.
ParamSet toParams(const PlannerPreset& preset);

// Every parameter: name, value with its unit, range, help, and source.
std::string describePreset(const PlannerPreset& preset);

}  // namespace kdrrf
