#include "kdrrf/planners/planner_registry.h"

#include <fmt/format.h>

#include "kdrrf/planners/forest_planner.h"

namespace kdrrf {

const std::vector<std::string>& plannerNames() {
  static const std::vector<std::string> names = {"kdrrf", "kdrrf-uniform", "dhrrt", "kdrrt", "r-kdrrt"};
  return names;
}

ParamSet plannerParams(const std::string& planner, const std::string& task_type) {
  ParamSet p = forestPlannerParams();
  // Task defaults. Control durations are the dhRRT paper's (0.2 s grasping/relocating, 0.4 s
  // sorting); p is scaled to each heuristic's units (metres for grasping and relocating, squared
  // metres summed over objects for sorting with goals).
  if (task_type == "sorting" || task_type == "sorting-goals") p.set("control_duration", "0.4");
  if (task_type == "grasping") p.set("progress", "0.03");
  if (task_type == "relocating") p.set("progress", "0.04");
  if (task_type == "sorting") p.set("progress", "0.01");
  if (task_type == "sorting-goals") p.set("progress", "0.01");
  // Sorting with goals pushes each object a long way to its region; one of the C controls steered
  // at q_rand's tool cut kdRRF's actions from 154 to 119 and its time from 29 s to 19 s, every one
  // of six seeds better (sim, seeds 1-6), and dhRRT's actions from 299 to 209. It did not help
  // sorting without goals (40 -> 51 actions) nor, beyond the seed-to-seed spread, grasping and
  // relocating, so they keep the paper's uniform controls.
  if (task_type == "sorting-goals") p.set("steered_controls", "1");
  // Task-oriented stretch: with one target only the target's gradient is non-zero, and x^k puts
  // every root at the target (measured on relocating N = 36, seeds 101-104: mean 40 s vs 84 s with
  // e^x, one e^x failure at 120 s); with every gradient non-zero (sorting), e^x keeps some mass
  // on the objects already near their goal.
  p.set("stretch", task_type == "grasping" || task_type == "relocating" ? "power" : "exp");

  if (planner == "kdrrf") return p;
  if (planner == "kdrrf-uniform") {
    p.set("root_sampling", "uniform");
    return p;
  }
  p.set("trees", "1");
  p.set("transit", "false");
  if (planner == "dhrrt") return p;
  if (planner == "kdrrt" || planner == "r-kdrrt") {
    p.set("horizon", "goal");
    p.set("replan", planner == "r-kdrrt" ? "true" : "false");
    return p;
  }
  throw ParamError(fmt::format("unknown planner '{}' (known: {})", planner, fmt::join(plannerNames(), ", ")));
}

}  // namespace kdrrf
