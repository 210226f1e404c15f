#include "kdrrf/model/scene_validation.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "kdrrf/model/footprint.h"
#include "kdrrf/model/mjcf_builder.h"

namespace kdrrf {
namespace {

// Thrown by the checks below and caught in findSceneProblem: the first problem ends the search,
// and an exception keeps each check a plain sequence of tests.
struct Found {
  SceneProblem problem;
};

[[noreturn]] void fail(std::string field, std::string reason) { throw Found{{std::move(field), std::move(reason)}}; }

std::string indexed(const std::string& list, size_t i) { return fmt::format("{}[{}]", list, i); }

void requireFinite(const std::string& field, double v) {
  if (!std::isfinite(v)) fail(field, fmt::format("must be a finite number, got {}", v));
}

void requirePositive(const std::string& field, double v) {
  requireFinite(field, v);
  if (v <= 0) fail(field, fmt::format("must be greater than 0, got {}", v));
}

void requireNonNegative(const std::string& field, double v) {
  requireFinite(field, v);
  if (v < 0) fail(field, fmt::format("must not be negative, got {}", v));
}

void requireFiniteAll(const std::string& field, std::initializer_list<double> values) {
  size_t k = 0;
  for (double v : values) requireFinite(indexed(field, k++), v);
}

void requirePositiveAll(const std::string& field, std::initializer_list<double> values) {
  size_t k = 0;
  for (double v : values) requirePositive(indexed(field, k++), v);
}

bool isNameChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'; }

// Names and ids reach MJCF attributes and file names, so they keep to a safe alphabet.
void requireName(const std::string& field, const std::string& name) {
  if (name.empty() || !std::all_of(name.begin(), name.end(), isNameChar))
    fail(field, fmt::format("'{}' must be non-empty and use only letters, digits, '_', '-' and '.'", name));
}

bool isKnownTask(const std::string& type) {
  return std::any_of(kTaskTypes.begin(), kTaskTypes.end(), [&](const char* t) { return type == t; });
}

bool isParamName(const std::string& name) {
  const auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  return !name.empty() && !std::isdigit(static_cast<unsigned char>(name[0])) &&
         std::all_of(name.begin(), name.end(), word);
}

// Pass 1: every value on its own.
void checkValues(const Scene& s) {
  requireName("name", s.name);

  requireFiniteAll("table.center", {s.table.center_x, s.table.center_y});
  requirePositiveAll("table.size", {s.table.size_x, s.table.size_y});

  requireFiniteAll("robot.base", {s.robot.base.x, s.robot.base.y, s.robot.base.yaw});
  if (s.robot.initial_joints) {
    for (int j = 0; j < panda::kDof; ++j) {
      const std::string field = indexed("robot.initial_joints", j);
      const double q = (*s.robot.initial_joints)[j];
      requireFinite(field, q);
      if (q < panda::kJointLower[j] || q > panda::kJointUpper[j])
        fail(field, fmt::format("{} rad is outside the Panda's joint {} range [{}, {}]", q, j + 1, panda::kJointLower[j],
                                panda::kJointUpper[j]));
    }
  }
  if (const auto& t = s.robot.start_tool) requireFiniteAll("robot.start_tool", {t->x, t->y, t->yaw});
  requirePositive("robot.push_height", s.robot.push_height);

  requirePositive("physics.timestep", s.physics.timestep);
  // MuJoCo's soft contacts need timestep <= timeconst / 2; above that MuJoCo 2.2.2 quietly raises
  // timeconst to 2 * timestep (its refsafe rule, on unless mjDSBL_REFSAFE), softening every contact.
  if (s.physics.timestep > kContactTimeConstant / 2)
    fail("physics.timestep",
         fmt::format("{} s is above {} s, half the contacts' time constant ({} s): MuJoCo would silently make "
                     "every contact softer than modelled (docs/scene-format.md, \"physics\")",
                     s.physics.timestep, kContactTimeConstant / 2, kContactTimeConstant));
  if (s.objects.size() > static_cast<size_t>(kMaxObjects))
    fail("objects", fmt::format("{} objects are more than the {} allowed: one simulation copy (mjData) would need "
                                "about {:.0f} MB, and memory grows with the square of the count ({} objects: about "
                                "{:.0f} MB); a planner holds one copy per thread",
                                s.objects.size(), kMaxObjects,
                                estimatedMjDataBytes(static_cast<int>(s.objects.size())) / 1e6, kMaxObjects,
                                estimatedMjDataBytes(kMaxObjects) / 1e6));
  requireNonNegative("physics.contact_friction", s.physics.contact_friction);
  requireNonNegative("physics.robot_friction", s.physics.robot_friction);

  for (size_t i = 0; i < s.objects.size(); ++i) {
    const ObjectSpec& o = s.objects[i];
    const std::string at = indexed("objects", i);
    requireName(at + ".id", o.id);
    requirePositiveAll(at + ".size", {o.size_x, o.size_y, o.size_z});
    requirePositive(at + ".mass", o.mass);
    requireNonNegative(at + ".friction", o.friction);
    if (o.class_id < 0) fail(at + ".class", fmt::format("must not be negative, got {}", o.class_id));
    requireFiniteAll(at + ".pose", {o.pose.x, o.pose.y, o.pose.yaw});
  }
  for (size_t k = 0; k < s.obstacles.size(); ++k) {
    const ObstacleSpec& o = s.obstacles[k];
    const std::string at = indexed("obstacles", k);
    requireName(at + ".id", o.id);
    requirePositiveAll(at + ".size", {o.size_x, o.size_y, o.size_z});
    requireFiniteAll(at + ".pose", {o.pose.x, o.pose.y, o.pose.yaw});
  }
  for (size_t g = 0; g < s.goal_regions.size(); ++g) {
    const GoalRegion& r = s.goal_regions[g];
    const std::string at = indexed("goal_regions", g);
    if (r.class_id < 0) fail(at + ".class", fmt::format("must not be negative, got {}", r.class_id));
    requireFiniteAll(at + ".center", {r.center_x, r.center_y});
    requirePositiveAll(at + ".size", {r.size_x, r.size_y});
  }

  if (!isKnownTask(s.task.type))
    fail("task.type", fmt::format("unknown task type '{}' (known: {})", s.task.type, fmt::join(kTaskTypes, ", ")));
  for (const auto& [name, value] : s.task.params) {
    if (!isParamName(name)) fail("task." + name, "a task parameter name must be a word of letters, digits and '_'");
    requireFinite("task." + name, value);
  }
}

// Reports the first corner of `part` that lies off the table.
void requireOnTable(const Scene& s, const std::string& field, const std::string& what, const Footprint& part) {
  const Footprint table = footprint(s.table);
  for (const Eigen::Vector2d& c : corners(part))
    if (!contains(table, c))
      fail(field, fmt::format("{} is off the table: its corner ({:.4f}, {:.4f}) lies outside the table", what, c.x(),
                              c.y()));
}

// Pass 2: the relations between values.
void checkLayout(const Scene& s) {
  // One id names one thing in the scene, object or obstacle.
  std::map<std::string, std::string> owner;
  const auto claim = [&](const std::string& id, const std::string& at) {
    const auto [it, fresh] = owner.emplace(id, at);
    if (!fresh) fail(at + ".id", fmt::format("duplicate id '{}' (already used by {})", id, it->second));
  };
  for (size_t i = 0; i < s.objects.size(); ++i) claim(s.objects[i].id, indexed("objects", i));
  for (size_t k = 0; k < s.obstacles.size(); ++k) claim(s.obstacles[k].id, indexed("obstacles", k));

  for (size_t k = 0; k < s.obstacles.size(); ++k)
    requireOnTable(s, indexed("obstacles", k) + ".pose", fmt::format("obstacle '{}'", s.obstacles[k].id),
                   footprint(s.obstacles[k]));

  for (size_t i = 0; i < s.objects.size(); ++i) {
    const ObjectSpec& o = s.objects[i];
    const std::string field = indexed("objects", i) + ".pose";
    const Footprint fi = footprint(o);
    requireOnTable(s, field, fmt::format("object '{}'", o.id), fi);
    for (size_t j = 0; j < i; ++j)
      if (overlaps(fi, footprint(s.objects[j])))
        fail(field, fmt::format("object '{}' overlaps object '{}' ({})", o.id, s.objects[j].id, indexed("objects", j)));
    for (size_t k = 0; k < s.obstacles.size(); ++k)
      if (overlaps(fi, footprint(s.obstacles[k])))
        fail(field, fmt::format("object '{}' overlaps obstacle '{}' ({})", o.id, s.obstacles[k].id,
                                indexed("obstacles", k)));
  }

  std::set<int> region_classes;
  for (size_t g = 0; g < s.goal_regions.size(); ++g) {
    const GoalRegion& r = s.goal_regions[g];
    const std::string at = indexed("goal_regions", g);
    if (!region_classes.insert(r.class_id).second)
      fail(at + ".class", fmt::format("class {} already has a goal region", r.class_id));
    requireOnTable(s, at + ".center", fmt::format("the goal region of class {}", r.class_id), footprint(r));
  }
}

void checkCamera(const Scene& s) {
  if (!s.camera) return;
  const CameraSpec& c = *s.camera;
  requireFiniteAll("camera.position", {c.position[0], c.position[1], c.position[2]});
  requireFiniteAll("camera.look_at", {c.look_at[0], c.look_at[1], c.look_at[2]});
  if (c.position[2] <= 0)
    fail("camera.position[2]", fmt::format("the camera must be above the table top (z > 0), got {}", c.position[2]));
  const double dx = c.look_at[0] - c.position[0], dy = c.look_at[1] - c.position[1], dz = c.look_at[2] - c.position[2];
  if (std::sqrt(dx * dx + dy * dy + dz * dz) < 1e-3)
    fail("camera.look_at", "must be at least 1 mm away from camera.position (it sets the viewing direction)");
  for (const auto& [field, v] : {std::pair{"camera.width", c.width}, std::pair{"camera.height", c.height}})
    if (v < kMinCameraPixels || v > kMaxCameraPixels)
      fail(field, fmt::format("must be between {} and {} pixels, got {}", kMinCameraPixels, kMaxCameraPixels, v));
  requireFinite("camera.fovy", c.fovy_deg);
  if (c.fovy_deg <= 1 || c.fovy_deg >= 170)
    fail("camera.fovy", fmt::format("must be between 1 and 170 degrees, got {}", c.fovy_deg));
}

void checkTask(const Scene& s) {
  std::optional<size_t> target;
  for (size_t i = 0; i < s.objects.size(); ++i) {
    if (!s.objects[i].target) continue;
    if (target)
      fail(indexed("objects", i) + ".target",
           fmt::format("more than one target: '{}' and '{}'", s.objects[*target].id, s.objects[i].id));
    target = i;
  }
  const std::string& type = s.task.type;
  if ((type == "grasping" || type == "relocating") && !target)
    fail("task.type", fmt::format("a {} task needs a target: mark one object with 'target: true'", type));

  if (type == "sorting-goals") {
    std::set<int> region_classes;
    for (const GoalRegion& r : s.goal_regions) region_classes.insert(r.class_id);
    for (size_t i = 0; i < s.objects.size(); ++i)
      if (!region_classes.contains(s.objects[i].class_id))
        fail(indexed("objects", i) + ".class",
             fmt::format("class {} has no goal region, which a sorting-goals task needs", s.objects[i].class_id));
  }
}

}  // namespace

std::optional<SceneProblem> findSceneProblem(const Scene& scene) {
  try {
    checkValues(scene);
    checkLayout(scene);
    checkTask(scene);
    checkCamera(scene);
  } catch (const Found& found) {
    return found.problem;
  }
  return std::nullopt;
}

}  // namespace kdrrf
