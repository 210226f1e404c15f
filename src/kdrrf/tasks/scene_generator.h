// Seeded random scenes for the four tasks, in the paper's set-ups (Sec. VI-A simulation, V-B real
// robot): cube-like objects in clutter within the arm's reach, static obstacles, the relocating
// goal or the sorting goal rectangles, and the robot's start configuration. Every scene returned
// is valid (the start state is in Q_valid, the arm touches nothing) and not already solved. The
// same (task type, seed, options) always gives the same Scene. Choices: docs/tasks.md.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "kdrrf/model/scene.h"
#include "kdrrf/tasks/start_configuration.h"

namespace kdrrf {

struct GeneratorOptions {
  // "sim": grasping and relocating with N = 36 objects (one target) and 3-4 obstacles; sorting
  // tasks with L = 3 classes x 3 objects. "real": N = 20, no obstacles; L = 3 x 2 objects.
  std::string setup = "sim";
  int num_objects = 0;     // > 0 overrides N (sorting: objects are dealt to the classes in turn)
  int num_classes = 0;     // > 0 overrides L (sorting tasks only)
  int num_obstacles = -1;  // >= 0 overrides the set-up's number of static obstacles
  // Copied into scene.task.params (makeTask validates them). The relocating goal centre is
  // sampled, so goal_x / goal_y must not be given; goal_radius may be (default 0.1).
  std::map<std::string, double> task_params;
  // Tool centre point of the start configuration, at scene.robot.push_height: near the table
  // edge closest to the robot, fingers side by side along world x.
  Pose2 start_tcp = kDefaultStartTool;
  int max_attempts = 100;  // layouts tried before giving up (std::runtime_error)
  // The scene's physics.friction_cone and physics.robot_friction (scene.h).
  FrictionCone friction_cone = FrictionCone::Pyramidal;
  double robot_friction = PhysicsSpec{}.robot_friction;
};

// Throws std::invalid_argument for an unknown task type or set-up and for counts out of range
// (grasping/relocating: 1 <= N <= 48; sorting: 2 <= L <= 6, L <= N <= 24; sorting-goals:
// 1 <= L <= 4, L <= N <= 24; obstacles <= 8), std::runtime_error when no valid layout is found.
Scene generateScene(const std::string& task_type, std::uint64_t seed, const GeneratorOptions& options = {});

// Whether the scene's start state (objects at rest at their poses, the arm at
// robot.initial_joints) is in Q_valid and the arm touches nothing: what World(scene).validity()
// and robotInCollision() report, but computed on a world that holds only the objects that could
// touch the arm (their bounding prisms against its geoms' bounding spheres). A world's cost grows
// with its objects squared (the MuJoCo 2.2.2 mjData stack follows njmax), ~0.5 s to build at 36
// objects; this takes milliseconds. Throws std::invalid_argument without initial_joints.
bool startStateIsValid(const Scene& scene);

}  // namespace kdrrf
