#include "kdrrf/planners/planner_preset.h"

#include <stdexcept>

#include <fmt/format.h>

namespace kdrrf {

PlannerPreset PlannerPreset::defaults() {
  const ParamSet params = forestPlannerParams();
  PlannerPreset p;
  for (const PlannerParameter& info : plannerParameters())
    p.choices.push_back({info.name, params.text(info.name), info.source});
  return p;
}

void PlannerPreset::choose(const std::string& name, const std::string& value, ParamSource source) {
  for (PresetChoice& c : choices)
    if (c.name == name) {
      c.value = value;
      c.source = std::move(source);
      return;
    }
  throw std::logic_error("preset chooses an unknown parameter: " + name);
}

void PlannerPreset::choose(const std::string& name, bool value, ParamSource source) {
  choose(name, std::string(value ? "true" : "false"), std::move(source));
}
void PlannerPreset::choose(const std::string& name, long value, ParamSource source) {
  choose(name, fmt::format("{}", value), std::move(source));
}
// {} prints the shortest text that reads back to the same double.
void PlannerPreset::choose(const std::string& name, double value, ParamSource source) {
  choose(name, fmt::format("{}", value), std::move(source));
}

const PresetChoice& PlannerPreset::choice(const std::string& name) const {
  for (const PresetChoice& c : choices)
    if (c.name == name) return c;
  throw std::logic_error("no such parameter in the preset: " + name);
}

ParamSet toParams(const PlannerPreset& preset) {
  ParamSet params = forestPlannerParams();
  for (const PresetChoice& c : preset.choices) params.set(c.name, c.value);
  return params;
}

std::string describePreset(const PlannerPreset& preset) {
  const ParamSet params = toParams(preset);
  std::string out = fmt::format("{} on {}: {}\n", preset.planner, preset.task, preset.summary);
  for (const PlannerParameter& info : plannerParameters()) {
    out += fmt::format("  {:<25} {:<14} {:<20} {}\n", info.name, params.valueWithUnit(info.name),
                       params.range(info.name), info.help);
    out += fmt::format("  {:<25} {}\n", "", preset.choice(info.name).source.text());
  }
  return out;
}


}  // namespace kdrrf
