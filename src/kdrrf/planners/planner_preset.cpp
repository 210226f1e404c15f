#include "kdrrf/planners/planner_preset.h"

#include <fmt/format.h>

#include "kdrrf/planners/forest_planner.h"

namespace kdrrf {
namespace {

// Text that ParamSet::set reads back to the same value ({} prints the shortest round-trip form).
std::string text(const std::string& v) { return v; }
std::string text(bool v) { return v ? "true" : "false"; }
std::string text(long v) { return fmt::format("{}", v); }
std::string text(double v) { return fmt::format("{}", v); }

}  // namespace

void forEachChoice(const PlannerPreset& p,
                   const std::function<void(const std::string&, const std::string&, const std::string&)>& visit) {
  const auto choice = [&visit](const char* name, const auto& c) { visit(name, text(c.value), c.source); };
  choice("trees", p.trees);
  choice("transit", p.transit);
  choice("horizon", p.horizon);
  choice("replan", p.replan);
  choice("progress", p.progress);
  choice("max_forest_size", p.max_forest_size);
  choice("controls", p.controls);
  choice("control_duration", p.control_duration);
  choice("steered_controls", p.steered_controls);
  choice("max_linear_speed", p.max_linear_speed);
  choice("max_angular_speed", p.max_angular_speed);
  choice("root_selection", p.root_selection);
  choice("stretch", p.stretch);
  choice("stretch_power", p.stretch_power);
  choice("root_bearing", p.root_bearing);
  choice("rand_object_selection", p.rand_object_selection);
  choice("descent_bias", p.descent_bias);
}

ParamSet toParams(const PlannerPreset& preset) {
  ParamSet params = forestPlannerParams();
  forEachChoice(preset, [&params](const std::string& name, const std::string& value, const std::string&) {
    params.set(name, value);
  });
  return params;
}

std::string describePreset(const PlannerPreset& preset) {
  std::string out = fmt::format("preset {} on {}: {}\n", preset.planner, preset.task, preset.summary);
  forEachChoice(preset, [&out](const std::string& name, const std::string& value, const std::string& source) {
    out += fmt::format("  {:<24} {:<10} {}\n", name, value, source);
  });
  return out;
}

}  // namespace kdrrf
