// A scene: what is on the table and what the robot must achieve. Plain data; validation and the
// YAML format live in model/scene_io.h, the MuJoCo model built from it in model/mjcf_builder.h.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "kdrrf/model/camera_spec.h"
#include "kdrrf/model/geometry.h"
#include "kdrrf/model/panda.h"

namespace kdrrf {

// The support surface: a rectangle whose top face is the plane z = 0.
struct TableSpec {
  double center_x = 0.55;
  double center_y = 0.0;
  double size_x = 0.8;
  double size_y = 1.0;
  bool operator==(const TableSpec&) const = default;
};

struct RobotSpec {
  Pose2 base;                                 // base frame on the plane z = 0
  std::optional<panda::Joints> initial_joints;  // if absent: solved by IK at start_tool (tasks/start_configuration.h)
  // The tool centre point's start pose (x, y, yaw) in the base's frame, for the IK that finds
  // initial_joints when they are not given; absent: kDefaultStartTool, in front of the base.
  std::optional<Pose2> start_tool;
  double push_height = 0.01;                  // tool centre point height above the table (m)
  bool operator==(const RobotSpec&) const = default;
};

// A movable cuboid resting on the table.
struct ObjectSpec {
  std::string id;
  double size_x = 0.05, size_y = 0.05, size_z = 0.05;  // full edge lengths (m)
  double mass = 0.2;                                   // kg
  double friction = 0.3;                               // table-object Coulomb coefficient
  int class_id = 0;                                    // sorting class, 0-based
  bool target = false;                                 // the grasping / relocating target
  Pose2 pose;
  bool operator==(const ObjectSpec&) const = default;
};

// A static cuboid fixed to the table: objects may touch it, the robot may not.
struct ObstacleSpec {
  std::string id;
  double size_x = 0.05, size_y = 0.05, size_z = 0.1;
  Pose2 pose;
  bool operator==(const ObstacleSpec&) const = default;
};

// An axis-aligned goal rectangle for one sorting class.
struct GoalRegion {
  int class_id = 0;
  double center_x = 0, center_y = 0;
  double size_x = 0.1, size_y = 0.1;
  bool operator==(const GoalRegion&) const = default;
};

// The task by name with its numeric parameters; the tasks layer interprets both.
struct TaskSpec {
  std::string type;
  std::map<std::string, double> params;
  bool operator==(const TaskSpec&) const = default;
};

// The friction cone of the planner's model's contacts (robot-object, object-object,
// object-obstacle): MuJoCo's pyramid of edges, or the elliptic cone (Coulomb's circle). Measured,
// the elliptic one did not stop a slipping finger from dragging a box and made transit kicks more
// frequent (docs/experiments/2026-12-18-friction-cone.md). The full-physics
// executor uses elliptic cones whatever this says.
enum class FrictionCone { Pyramidal, Elliptic };

// "pyramidal" | "elliptic"; the parser returns nullopt for any other text.
const char* toString(FrictionCone cone);
std::optional<FrictionCone> parseFrictionCone(const std::string& text);

struct PhysicsSpec {
  double timestep = 0.008;         // MuJoCo step (s)
  double contact_friction = 0.5;   // object-object and object-obstacle sliding friction
  // Robot-object sliding friction: the arm's geoms take precedence in their contacts (MuJoCo geom
  // priority), so it is exactly this. 1 is MuJoCo's default geom friction, the value every figure
  // before this field was measured with (those builds left the arm's geoms at the default, and
  // MuJoCo takes the larger of two geoms' frictions).
  double robot_friction = 1.0;
  FrictionCone friction_cone = FrictionCone::Pyramidal;  // the paper's model and ours so far
  bool operator==(const PhysicsSpec&) const = default;
};

struct Scene {
  std::string name = "scene";
  TableSpec table;
  RobotSpec robot;
  PhysicsSpec physics;
  std::vector<ObjectSpec> objects;
  std::vector<ObstacleSpec> obstacles;
  std::vector<GoalRegion> goal_regions;
  TaskSpec task;
  // The perception camera (--perception camera); absent: defaultCamera(table).
  std::optional<CameraSpec> camera;
  bool operator==(const Scene&) const = default;
};

}  // namespace kdrrf
