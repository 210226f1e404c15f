// Builds the MuJoCo model of a scene as one standalone MJCF document: table, static obstacles,
// movable objects, goal-region markers and the Panda (models/panda_body.xml) at its base pose.
#pragma once

#include <string>

#include "kdrrf/model/scene.h"

namespace kdrrf {

// Collision bits (contype / conaffinity). Two geoms collide when either's contype meets the other's
// conaffinity: the robot meets everything, objects meet objects and obstacles (and the robot),
// the table meets only the robot. Objects never touch the table: the table's support is modelled by
// planar joints with friction loss (see buildSceneMjcf).
inline constexpr int kBitRobot = 1, kBitObject = 2, kBitObstacle = 4, kBitTable = 8;

// Standard gravity, used to turn mass and a friction coefficient into a friction force.
inline constexpr double kGravity = 9.81;

// Joint names of object i: obj<i>_x, obj<i>_y, obj<i>_yaw; body obj<i>; geom obj<i>_geom.
std::string objectBodyName(int i);
std::string obstacleGeomName(int i);

struct MjcfOptions {
  // For a model a person opens (kdrrf scene export): each object's body placed at its pose with
  // joint references equal to it, so that the model opens with the objects where the scene has
  // them and qpos still holds each object's world pose; and a keyframe "start" with the arm's
  // initial joints and the objects' poses. The planner's model keeps bodies at the origin (qpos0 =
  // 0), which keeps its arithmetic, and so its rollouts, exactly as they are.
  bool for_export = false;
};

// The full MJCF of the scene. Contact and constraint buffers are sized for the number of objects.
std::string buildSceneMjcf(const Scene& scene, const MjcfOptions& options = {});

}  // namespace kdrrf
