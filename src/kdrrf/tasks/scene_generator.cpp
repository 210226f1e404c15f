#include "kdrrf/tasks/scene_generator.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "kdrrf/model/random.h"
#include "kdrrf/tasks/planar_hull.h"
#include "kdrrf/tasks/task_registry.h"
#include "kdrrf/world/kinematics.h"
#include "kdrrf/world/world.h"

namespace kdrrf {
namespace {

// Objects: cube-like, every edge in [46, 54] mm.
constexpr double kMinEdge = 0.046, kMaxEdge = 0.054;
// Obstacles: footprint edges in [40, 70] mm, 0.1 m tall (above the hand's palm at push height).
constexpr double kMinObstacleEdge = 0.04, kMaxObstacleEdge = 0.07, kObstacleHeight = 0.1;
constexpr double kObjectGap = 0.003;   // free space between footprints at the start (m)
constexpr double kObstacleGap = 0.06;  // between two obstacles: room for an object to pass
constexpr double kTableMargin = 0.01;  // footprints stay this far inside the table's edges
// The hand's footprint at the start (palm 0.04 x 0.19 m, fingers within it), padded: objects keep
// kStartClearance from it, obstacles twice that.
constexpr double kHandDepth = 0.04, kHandWidth = 0.19, kStartClearance = 0.02;
constexpr double kRelocateMinDistance = 0.2;  // goal centre to target (m)
constexpr double kGoalRegionSize = 0.15;      // sorting-goals rectangles (m)
constexpr double kGoalRegionGap = 0.1;        // between two goal rectangles (m)
constexpr double kReachMax = 0.74;            // every goal rectangle corner within this of the base
constexpr int kPlacementTries = 4000;         // per object / obstacle / goal
constexpr std::uint64_t kIkStream = 0xFFFF;   // deriveSeed index of the IK's random restarts

// Where object centres may lie, relative to the robot base: x in [x_min, x_max], |y| <= y_half,
// distance from the base in [r_min, r_max]. Clutter regions sized so that the sim set-up's 36
// objects cover ~40 % of it (dense, still placeable by rejection sampling).
struct Region {
  double x_min, x_max, y_half, r_min, r_max;
};
constexpr Region kClutterSim{0.33, 0.72, 0.35, 0.33, 0.72};
constexpr Region kClutterReal{0.33, 0.72, 0.25, 0.33, 0.72};
constexpr Region kSortingRegion{0.36, 0.66, 0.17, 0.33, 0.72};
constexpr Region kRelocateGoalRegion{0.35, 0.70, 0.40, 0.35, 0.72};

struct Footprint {
  Pose2 pose;
  double size_x, size_y;
  double halfDiagonal() const { return std::hypot(size_x, size_y) / 2; }
};

struct Plan {
  int num_objects = 0;
  int num_classes = 1;
  int num_obstacles = 0;
  Region region{};
};

bool isSorting(const std::string& type) { return type == "sorting" || type == "sorting-goals"; }

Plan planFor(const std::string& type, const GeneratorOptions& o) {
  if (o.setup != "sim" && o.setup != "real")
    throw std::invalid_argument(fmt::format("setup: unknown set-up '{}' (known: sim, real)", o.setup));
  const bool sim = o.setup == "sim";
  Plan p;
  if (isSorting(type)) {
    p.num_classes = o.num_classes > 0 ? o.num_classes : 3;
    p.num_objects = o.num_objects > 0 ? o.num_objects : p.num_classes * (sim ? 3 : 2);
    p.num_obstacles = o.num_obstacles >= 0 ? o.num_obstacles : 0;
    p.region = kSortingRegion;
    const int min_l = type == "sorting" ? 2 : 1, max_l = type == "sorting" ? 6 : 4;
    if (p.num_classes < min_l || p.num_classes > max_l)
      throw std::invalid_argument(
          fmt::format("num_classes: {} is out of range [{}, {}] for '{}'", p.num_classes, min_l, max_l, type));
    if (p.num_objects < p.num_classes || p.num_objects > 24)
      throw std::invalid_argument(
          fmt::format("num_objects: {} is out of range [{}, 24] for '{}'", p.num_objects, p.num_classes, type));
  } else {
    if (o.num_classes > 0) throw std::invalid_argument(fmt::format("num_classes: '{}' has no classes", type));
    p.num_objects = o.num_objects > 0 ? o.num_objects : (sim ? 36 : 20);
    p.num_obstacles = o.num_obstacles >= 0 ? o.num_obstacles : -1;  // -1: 3 or 4, drawn per layout
    if (!sim && o.num_obstacles < 0) p.num_obstacles = 0;
    p.region = sim ? kClutterSim : kClutterReal;
    if (p.num_objects > 48)
      throw std::invalid_argument(fmt::format("num_objects: {} is out of range [1, 48] for '{}'", p.num_objects, type));
  }
  if (o.num_objects < 0) throw std::invalid_argument(fmt::format("num_objects: {} is negative", o.num_objects));
  if (p.num_obstacles > 8)
    throw std::invalid_argument(fmt::format("num_obstacles: {} is out of range [0, 8]", p.num_obstacles));
  if (o.max_attempts < 1) throw std::invalid_argument(fmt::format("max_attempts: {} < 1", o.max_attempts));
  return p;
}

// Placement constraints shared by every sampled thing: region, table, and the start hand.
class Layout {
 public:
  Layout(const Scene& scene, const GeneratorOptions& options) : scene_(scene) {
    hand_ = {options.start_tcp, kHandDepth, kHandWidth};
  }

  bool inRegion(const Region& r, double x, double y) const {
    const double bx = x - scene_.robot.base.x, by = y - scene_.robot.base.y;
    const double dist = std::hypot(bx, by);
    return bx >= r.x_min && bx <= r.x_max && std::abs(by) <= r.y_half && dist >= r.r_min && dist <= r.r_max;
  }
  Point2 sampleIn(const Region& r, Rng& rng) const {
    return {scene_.robot.base.x + uniform(rng, r.x_min, r.x_max),
            scene_.robot.base.y + uniform(rng, -r.y_half, r.y_half)};
  }
  bool onTable(const Footprint& f) const {
    const TableSpec& t = scene_.table;
    for (const Point2& c : rectangleCorners(f.pose, f.size_x, f.size_y))
      if (std::abs(c.x() - t.center_x) > t.size_x / 2 - kTableMargin ||
          std::abs(c.y() - t.center_y) > t.size_y / 2 - kTableMargin)
        return false;
    return true;
  }
  double distanceToHand(const Footprint& f) const { return distance(f, hand_); }

  static double distance(const Footprint& a, const Footprint& b) {
    return rectangleDistance(a.pose, a.size_x, a.size_y, b.pose, b.size_x, b.size_y);
  }
  // Whether a keeps `gap` from every footprint in others (centre distance screens first).
  static bool clearOf(const Footprint& a, const std::vector<Footprint>& others, double gap) {
    for (const Footprint& b : others) {
      const double centres = std::hypot(a.pose.x - b.pose.x, a.pose.y - b.pose.y);
      if (centres - a.halfDiagonal() - b.halfDiagonal() >= gap) continue;
      if (distance(a, b) < gap) return false;
    }
    return true;
  }

 private:
  const Scene& scene_;
  Footprint hand_;
};

std::vector<GoalRegion> sampleGoalRegions(const Layout& layout, const Scene& scene, int num_classes, Rng& rng) {
  // Centres such that the whole rectangle is on the table, beyond x = 0.3 and within reach.
  const double h = kGoalRegionSize / 2;
  const Region centres{0.3 + h, kReachMax, 0.5, 0.0, kReachMax};
  std::vector<GoalRegion> goals;
  for (int c = 0; c < num_classes; ++c) {
    bool placed = false;
    for (int t = 0; t < kPlacementTries && !placed; ++t) {
      const Point2 p = layout.sampleIn(centres, rng);
      const Footprint f{{p.x(), p.y(), 0.0}, kGoalRegionSize, kGoalRegionSize};
      if (!layout.onTable(f)) continue;
      bool ok = true;
      for (const Point2& corner : rectangleCorners(f.pose, f.size_x, f.size_y))
        ok = ok && std::hypot(corner.x() - scene.robot.base.x, corner.y() - scene.robot.base.y) <= kReachMax;
      for (const GoalRegion& g : goals)
        ok = ok &&
             std::max(std::abs(g.center_x - p.x()), std::abs(g.center_y - p.y())) >= kGoalRegionSize + kGoalRegionGap;
      if (!ok) continue;
      goals.push_back({c, p.x(), p.y(), kGoalRegionSize, kGoalRegionSize});
      placed = true;
    }
    if (!placed) return {};
  }
  return goals;
}

// Places the obstacles (plan.num_obstacles, or 3 or 4 drawn here), each clear of the others, the
// start hand and any goal rectangle; their footprints, or nothing when one finds no place.
std::optional<std::vector<Footprint>> placeObstacles(Scene& s, const Layout& layout, const Plan& plan, Rng& rng) {
  const int num_obstacles = plan.num_obstacles >= 0 ? plan.num_obstacles : 3 + uniformIndex(rng, 2);
  std::vector<Footprint> obstacles;
  for (int k = 0; k < num_obstacles; ++k) {
    bool placed = false;
    for (int t = 0; t < kPlacementTries && !placed; ++t) {
      const Point2 p = layout.sampleIn(plan.region, rng);
      const Footprint f{{p.x(), p.y(), uniform(rng, -kPi, kPi)},
                        uniform(rng, kMinObstacleEdge, kMaxObstacleEdge),
                        uniform(rng, kMinObstacleEdge, kMaxObstacleEdge)};
      if (!layout.inRegion(plan.region, p.x(), p.y()) || !layout.onTable(f) ||
          layout.distanceToHand(f) < 2 * kStartClearance || !Layout::clearOf(f, obstacles, kObstacleGap))
        continue;
      // Sorting goal rectangles stay free of obstacles.
      bool free = true;
      for (const GoalRegion& g : s.goal_regions)
        free = free && Layout::distance(f, {{g.center_x, g.center_y, 0.0}, g.size_x, g.size_y}) >= kObstacleGap;
      if (!free) continue;
      obstacles.push_back(f);
      ObstacleSpec o;
      o.id = fmt::format("obstacle{}", k);
      o.size_x = f.size_x;
      o.size_y = f.size_y;
      o.size_z = kObstacleHeight;
      o.pose = f.pose;
      s.obstacles.push_back(o);
      placed = true;
    }
    if (!placed) return std::nullopt;
  }
  return obstacles;
}

// Places plan.num_objects objects, each clear of the obstacles, the start hand and the objects
// before it, and outside its own goal rectangle; false when one finds no place.
bool placeObjects(Scene& s, const std::string& type, const Layout& layout, const Plan& plan,
                  const std::vector<Footprint>& obstacles, Rng& rng) {
  std::vector<Footprint> objects;
  for (int k = 0; k < plan.num_objects; ++k) {
    const int class_id = isSorting(type) ? k % plan.num_classes : 0;
    const GoalRegion* own_goal = type == "sorting-goals" ? &s.goal_regions[class_id] : nullptr;
    bool placed = false;
    for (int t = 0; t < kPlacementTries && !placed; ++t) {
      const Point2 p = layout.sampleIn(plan.region, rng);
      const Footprint f{
          {p.x(), p.y(), uniform(rng, -kPi, kPi)}, uniform(rng, kMinEdge, kMaxEdge), uniform(rng, kMinEdge, kMaxEdge)};
      if (!layout.inRegion(plan.region, p.x(), p.y()) || !layout.onTable(f) ||
          layout.distanceToHand(f) < kStartClearance || !Layout::clearOf(f, obstacles, kObjectGap) ||
          !Layout::clearOf(f, objects, kObjectGap))
        continue;
      // An object starts with its footprint outside its own goal rectangle.
      if (own_goal &&
          Layout::distance(f, {{own_goal->center_x, own_goal->center_y, 0.0}, own_goal->size_x, own_goal->size_y}) <= 0)
        continue;
      objects.push_back(f);
      ObjectSpec o;
      o.id = fmt::format("obj{}", k);
      o.size_x = f.size_x;
      o.size_y = f.size_y;
      o.size_z = uniform(rng, kMinEdge, kMaxEdge);
      o.class_id = class_id;
      o.pose = f.pose;
      s.objects.push_back(o);
      placed = true;
    }
    if (!placed) return false;
  }
  return true;
}

// The target: the object nearest a point in the middle of the clutter, so that it is usually
// surrounded by others. Marks it and returns its index.
int markTarget(Scene& s, const Layout& layout, const Plan& plan, Rng& rng) {
  const Region& r = plan.region;
  const Region inner{r.x_min + 0.3 * (r.x_max - r.x_min), r.x_max - 0.3 * (r.x_max - r.x_min), 0.5 * r.y_half, 0.0,
                     r.r_max};
  const Point2 aim = layout.sampleIn(inner, rng);
  int target = 0;
  double best = 1e9;
  for (size_t i = 0; i < s.objects.size(); ++i) {
    const double d = std::hypot(s.objects[i].pose.x - aim.x(), s.objects[i].pose.y - aim.y());
    if (d < best) best = d, target = static_cast<int>(i);
  }
  s.objects[target].target = true;
  return target;
}

// The relocating goal's centre (task params goal_x, goal_y, goal_radius): far enough from the
// target and where an object's centre can get; false when none is found.
bool placeRelocateGoal(Scene& s, const Layout& layout, const std::vector<Footprint>& obstacles, int target, Rng& rng) {
  const auto it = s.task.params.find("goal_radius");
  const double radius = it != s.task.params.end() ? it->second : 0.1;
  const double min_distance = std::max(kRelocateMinDistance, radius + 0.05);
  const Pose2 tp = s.objects[target].pose;
  bool placed = false;
  for (int t = 0; t < kPlacementTries && !placed; ++t) {
    const Point2 g = layout.sampleIn(kRelocateGoalRegion, rng);
    if (!layout.inRegion(kRelocateGoalRegion, g.x(), g.y())) continue;
    if (std::hypot(g.x() - tp.x, g.y() - tp.y) < min_distance) continue;
    // The centre reachable by an object's centre: clear of obstacles by more than half an object.
    const Footprint probe{{g.x(), g.y(), 0.0}, kMinEdge, kMinEdge};
    if (!Layout::clearOf(probe, obstacles, kObjectGap) || !layout.onTable(probe)) continue;
    s.task.params["goal_x"] = g.x();
    s.task.params["goal_y"] = g.y();
    s.task.params["goal_radius"] = radius;
    placed = true;
  }
  return placed;
}

// One random layout of the scene's obstacles, objects, target and goal; false when the sampling
// jams (the caller draws a new layout).
bool sampleLayout(Scene& s, const std::string& type, const Plan& plan, const GeneratorOptions& options, Rng& rng) {
  const Layout layout(s, options);

  if (type == "sorting-goals") {
    s.goal_regions = sampleGoalRegions(layout, s, plan.num_classes, rng);
    if (s.goal_regions.empty()) return false;
  }

  // Obstacles first, inside the clutter region, clear of the start hand.
  const std::optional<std::vector<Footprint>> obstacles = placeObstacles(s, layout, plan, rng);
  if (!obstacles) return false;

  // Objects, dealt to the classes in turn.
  if (!placeObjects(s, type, layout, plan, *obstacles, rng)) return false;

  if (type == "grasping" || type == "relocating") {
    const int target = markTarget(s, layout, plan, rng);
    if (type == "relocating" && !placeRelocateGoal(s, layout, *obstacles, target, rng)) return false;
  }
  return true;
}

State objectsAtRest(const Scene& s, const panda::Joints& arm) {
  State q(static_cast<int>(s.objects.size()));
  q.setRobot(arm);
  for (size_t i = 0; i < s.objects.size(); ++i) q.setObject(static_cast<int>(i), s.objects[i].pose);
  return q;
}

// The arm at its start configuration as the bounding spheres of its geoms.
struct Sphere {
  Eigen::Vector3d centre;
  double radius;
};

// The arm's spheres from a world whose mjData holds the arm's current kinematics. Geoms of the
// world body (table, floor, obstacles, markers) are not the arm's.
std::vector<Sphere> armSpheres(const World& world, const mjData* d) {
  const mjModel* m = world.model();
  std::vector<Sphere> arm;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == 0) continue;
    bool is_object = false;
    for (int i = 0; i < world.numObjects(); ++i) is_object = is_object || m->geom_bodyid[g] == world.objectBody(i);
    if (is_object) continue;
    const double r = m->geom_rbound[g] > 0 ? m->geom_rbound[g] + m->geom_margin[g] : 1e9;
    arm.push_back({Eigen::Vector3d(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]), r});
  }
  return arm;
}

// Whether an object could touch a sphere: a lower bound on their distance, from the object's
// footprint disc (radius: half diagonal) and its height, against the radius. Conservative.
bool mayTouch(const ObjectSpec& o, const std::vector<Sphere>& arm) {
  constexpr double kSafety = 0.01;
  const double half_diagonal = std::hypot(o.size_x, o.size_y) / 2;
  const double top = o.size_z + 0.001;  // the builder floats objects 0.1 mm above the table
  for (const Sphere& s : arm) {
    const double h = std::max(0.0, std::hypot(o.pose.x - s.centre.x(), o.pose.y - s.centre.y()) - half_diagonal);
    const double v = std::max({0.0, s.centre.z() - top, -s.centre.z()});
    if (std::hypot(h, v) <= s.radius + kSafety) return true;
  }
  return false;
}

// startStateIsValid with the arm's spheres at robot.initial_joints given. The objects left out
// touch neither the arm nor (placed apart from it) anything that decides validity; their centres
// are checked against the table directly. Obstacles and the table are all kept.
bool startStateIsValid(const Scene& s, const std::vector<Sphere>& arm) {
  const TableSpec& t = s.table;
  Scene check = s;
  check.objects.clear();
  for (const ObjectSpec& o : s.objects) {
    if (std::abs(o.pose.x - t.center_x) > t.size_x / 2 || std::abs(o.pose.y - t.center_y) > t.size_y / 2) return false;
    if (mayTouch(o, arm)) check.objects.push_back(o);
  }
  World world(check);
  MjDataPtr d = world.makeData();
  const State q = world.initialState();
  return world.validity(q, d.get()) == Validity::Valid && !world.robotInCollision(q, d.get());
}


}  // namespace

Scene generateScene(const std::string& task_type, std::uint64_t seed, const GeneratorOptions& options) {
  taskParams(task_type);  // throws for an unknown type
  const Plan plan = planFor(task_type, options);
  if (task_type == "relocating" && (options.task_params.count("goal_x") || options.task_params.count("goal_y")))
    throw std::invalid_argument("task.goal_x: the generator samples the relocating goal centre; do not pass it");

  Scene base;
  base.name = fmt::format("{}-{}-{}", task_type, options.setup, seed);
  base.task.type = task_type;
  base.task.params = options.task_params;
  // Physics only: the same seed gives the same layout whatever the cone and the robot's friction.
  base.physics.friction_cone = options.friction_cone;
  base.physics.robot_friction = options.robot_friction;

  // The start configuration depends on the robot alone: solve it once, in a world without objects,
  // and keep the arm's geoms there as bounding spheres.
  Pose2 tcp;
  std::vector<Sphere> arm;
  {
    World world(base);
    MjDataPtr d = world.makeData();
    Rng ik_rng(deriveSeed(seed, kIkStream));
    const auto joints = solvePlanarIk(world, d.get(), options.start_tcp, base.robot.push_height, kStartIkSeed, ik_rng);
    if (!joints)
      throw std::runtime_error(fmt::format("generateScene: no IK solution for the start tool pose ({}, {}, {})",
                                           options.start_tcp.x, options.start_tcp.y, options.start_tcp.yaw));
    base.robot.initial_joints = *joints;
    setArm(world, d.get(), *joints);
    const TcpPose p = tcpPose(world, d.get());
    tcp = {p.position.x(), p.position.y(), p.yaw()};
    arm = armSpheres(world, d.get());
  }

  for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
    Rng rng(deriveSeed(seed, static_cast<std::uint64_t>(attempt)));
    Scene s = base;
    if (!sampleLayout(s, task_type, plan, options, rng)) continue;
    // Not already solved (cheap, before building a world), then valid with the arm touching nothing.
    if (makeTask(s)->goal(objectsAtRest(s, *s.robot.initial_joints), tcp)) continue;
    if (!startStateIsValid(s, arm)) continue;
    return s;
  }
  throw std::runtime_error(fmt::format("generateScene: no valid, unsolved '{}' scene for seed {} in {} attempts",
                                       task_type, seed, options.max_attempts));
}

bool startStateIsValid(const Scene& scene) {
  if (!scene.robot.initial_joints)
    throw std::invalid_argument("scene '" + scene.name + "': robot.initial_joints is not set");
  Scene robot_only = scene;
  robot_only.objects.clear();
  robot_only.obstacles.clear();
  robot_only.goal_regions.clear();
  World world(robot_only);
  MjDataPtr d = world.makeData();
  setArm(world, d.get(), *scene.robot.initial_joints);
  return startStateIsValid(scene, armSpheres(world, d.get()));
}

}  // namespace kdrrf
