#include "kdrrf/tasks/task_registry.h"

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "kdrrf/tasks/grasping_task.h"
#include "kdrrf/tasks/relocating_task.h"
#include "kdrrf/tasks/sorting_goals_task.h"
#include "kdrrf/tasks/sorting_task.h"

namespace kdrrf {
namespace {

// A parameter bound to a field of the task's parameter struct, whose initializer is the default.
template <class P>
struct Field {
  const char* name;
  double P::*member;
  double min, max;
  bool min_open;
  const char* description;
};

template <class P>
std::vector<TaskParamInfo> declare(const std::vector<Field<P>>& fields) {
  const P defaults{};
  std::vector<TaskParamInfo> out;
  for (const Field<P>& f : fields) {
    const double d = defaults.*f.member;
    out.push_back({f.name, d, f.min, f.max, f.min_open, std::isnan(d), f.description});
  }
  return out;
}

template <class P>
P fill(const std::vector<Field<P>>& fields, const std::map<std::string, double>& values) {
  P p{};
  for (const Field<P>& f : fields) p.*f.member = values.at(f.name);
  return p;
}

// The table is built on first use (no static initialisation order to rely on).
const std::vector<Field<GraspingParams>>& graspingFields() {
  static const std::vector<Field<GraspingParams>> fields = {
      {"eps_alpha", &GraspingParams::eps_alpha, 0.0, kPi / 4, true, "yaw tolerance to the nearest grasp angle (rad)"},
      {"w_d", &GraspingParams::w_d, 0.0, 100.0, false, "heuristic weight of the TCP-target distance"},
      {"w_a", &GraspingParams::w_a, 0.0, 100.0, false, "heuristic weight of the yaw error"},
      {"region_half_depth", &GraspingParams::region_half_depth, 0.0, 0.05, true,
       "grasp region half size along the tool x axis (m)"},
      {"region_half_width", &GraspingParams::region_half_width, 0.0, panda::kFingerHalfGap, true,
       "grasp region half size along the closing axis, tool y (m)"},
  };
  return fields;
}
const std::vector<Field<RelocatingParams>>& relocatingFields() {
  static const std::vector<Field<RelocatingParams>> fields = {
      {"goal_x", &RelocatingParams::goal_x, -10.0, 10.0, false, "goal centre x (m), on the table"},
      {"goal_y", &RelocatingParams::goal_y, -10.0, 10.0, false, "goal centre y (m), on the table"},
      {"goal_radius", &RelocatingParams::goal_radius, 0.0, 0.5, true, "goal radius (m)"},
  };
  return fields;
}
const std::vector<Field<SortingParams>>& sortingFields() {
  static const std::vector<Field<SortingParams>> fields = {
      {"eps_d", &SortingParams::eps_d, 0.0, 0.5, true, "minimum distance between two classes' hulls (m)"},
      {"w_compact", &SortingParams::w_compact, 0.0, 100.0, false, "heuristic weight of the compactness term"},
      {"w_separate", &SortingParams::w_separate, 0.0, 100.0, false, "heuristic weight of the separation term"},
  };
  return fields;
}

struct Entry {
  std::string type;
  std::vector<TaskParamInfo> params;
  std::function<std::unique_ptr<Task>(const Scene&, const std::map<std::string, double>&)> make;
};

const std::vector<Entry>& registry() {
  static const std::vector<Entry> entries = [] {
    std::vector<Entry> e;
    e.push_back({"grasping", declare(graspingFields()), [](const Scene& s, const auto& v) -> std::unique_ptr<Task> {
                   const GraspingParams p = fill(graspingFields(), v);
                   if (p.w_d == 0 && p.w_a == 0)
                     throw std::invalid_argument("task.w_d: w_d and w_a are both 0, the heuristic would be constant");
                   return std::make_unique<GraspingTask>(s, p);
                 }});
    e.push_back({"relocating", declare(relocatingFields()), [](const Scene& s, const auto& v) -> std::unique_ptr<Task> {
                   return std::make_unique<RelocatingTask>(s, fill(relocatingFields(), v));
                 }});
    e.push_back({"sorting", declare(sortingFields()), [](const Scene& s, const auto& v) -> std::unique_ptr<Task> {
                   const SortingParams p = fill(sortingFields(), v);
                   if (p.w_compact == 0 && p.w_separate == 0)
                     throw std::invalid_argument(
                         "task.w_compact: w_compact and w_separate are both 0, the heuristic would be constant");
                   return std::make_unique<SortingTask>(s, p);
                 }});
    e.push_back({"sorting-goals", {}, [](const Scene& s, const auto&) -> std::unique_ptr<Task> {
                   return std::make_unique<SortingGoalsTask>(s);
                 }});
    return e;
  }();
  return entries;
}

const Entry& entry(const std::string& type) {
  for (const Entry& e : registry())
    if (e.type == type) return e;
  throw std::invalid_argument(
      fmt::format("task.type: unknown task '{}' (known: {})", type, fmt::join(taskTypes(), ", ")));
}

std::string rangeText(const TaskParamInfo& p) { return fmt::format("{}{}, {}]", p.min_open ? "(" : "[", p.min, p.max); }

}  // namespace

const std::vector<std::string>& taskTypes() {
  static const std::vector<std::string> types = [] {
    std::vector<std::string> t;
    for (const Entry& e : registry()) t.push_back(e.type);
    return t;
  }();
  return types;
}

const std::vector<TaskParamInfo>& taskParams(const std::string& type) { return entry(type).params; }

std::map<std::string, double> resolveTaskParams(const TaskSpec& spec) {
  const std::vector<TaskParamInfo>& declared = taskParams(spec.type);
  for (const auto& [name, value] : spec.params) {
    bool known = false;
    for (const TaskParamInfo& p : declared) known = known || p.name == name;
    if (known) continue;
    std::vector<std::string> names;
    for (const TaskParamInfo& p : declared) names.push_back(p.name);
    throw std::invalid_argument(
        fmt::format("task.{}: unknown parameter of task '{}' (known: {})", name, spec.type,
                    names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", "))));
  }
  std::map<std::string, double> out;
  for (const TaskParamInfo& p : declared) {
    const auto it = spec.params.find(p.name);
    if (it == spec.params.end()) {
      if (p.required)
        throw std::invalid_argument(
            fmt::format("task.{}: required by task '{}' ({})", p.name, spec.type, p.description));
      out[p.name] = p.default_value;
      continue;
    }
    const double v = it->second;
    const bool above_min = p.min_open ? v > p.min : v >= p.min;
    if (!(above_min && v <= p.max))  // false for NaN as well
      throw std::invalid_argument(
          fmt::format("task.{}: {} is out of range {} ({})", p.name, v, rangeText(p), p.description));
    out[p.name] = v;
  }
  return out;
}

std::unique_ptr<Task> makeTask(const Scene& scene) {
  const std::map<std::string, double> values = resolveTaskParams(scene.task);
  return entry(scene.task.type).make(scene, values);
}

}  // namespace kdrrf
