// The one place where planners are registered and chosen by name. Each name is a preset of the
// single forest engine (planners/forest_planner.h) per task, every choice with its source
// (planner_preset.h, docs/planners.md):
//   kdrrf          N_tree = 5, transit motions, dynamic horizon, task-oriented roots (ICRA 2023)
//   kdrrf-uniform  as kdrrf with uniform root selection
//   dhrrt          one tree at the current state, no transit, dynamic horizon (IROS 2022)
//   kdrrt          one tree grown until the goal, executed open loop (King et al. 2015)
//   r-kdrrt        kdrrt that observes and replans when the goal does not hold
//   kdrrf-guided   kdrrf with our measured additions (stretch, gradient-guided q_rand, steering)
//   dhrrt-guided   dhrrt with the same additions to q_rand and the controls
#pragma once

#include <string>
#include <vector>

#include "kdrrf/planners/params.h"
#include "kdrrf/planners/planner_preset.h"

namespace kdrrf {

const std::vector<std::string>& plannerNames();
// The preset of `planner` on `task_type`; throws ParamError for an unknown planner or task type.
PlannerPreset plannerPreset(const std::string& planner, const std::string& task_type);
// toParams(plannerPreset(planner, task_type)).
ParamSet plannerParams(const std::string& planner, const std::string& task_type);

// {name: source} for every parameter of a run of `planner` on `task_type` with `used`: the preset's
// source ("<kind>: <where>") where `used` keeps the preset's value, else "set: by the run".
nlohmann::json parameterSources(const std::string& planner, const std::string& task_type, const ParamSet& used);

// docs/parameters.md: every parameter (default, range, help, source) and every preset's choices
// that differ from the defaults, per task (`kdrrf params --markdown`).
std::string parametersMarkdown();

}  // namespace kdrrf
