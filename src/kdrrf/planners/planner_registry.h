// The one place where planners are registered and chosen by name. Each name is a configuration of
// the single forest engine (planners/forest_planner.h), with task-dependent defaults:
//   kdrrf          N_tree = 5, transit motions, dynamic horizon, task-oriented roots
//   kdrrf-uniform  as kdrrf with uniform root selection
//   dhrrt          one tree at the current state, no transit, dynamic horizon (IROS 2022)
//   kdrrt          one tree grown until the goal, executed open loop (King et al. 2015)
//   r-kdrrt        kdrrt that observes and replans when the goal does not hold
#pragma once

#include <string>
#include <vector>

#include "kdrrf/planners/params.h"

namespace kdrrf {

const std::vector<std::string>& plannerNames();
// The parameters of `planner` on `task_type`; throws ParamError for an unknown planner name.
ParamSet plannerParams(const std::string& planner, const std::string& task_type);

}  // namespace kdrrf
