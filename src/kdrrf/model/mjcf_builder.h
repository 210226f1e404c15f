// Builds the MuJoCo model of a scene as one standalone MJCF document: table, static obstacles,
// movable objects, goal-region markers and the Panda (models/panda_body.xml) at its base pose.
#pragma once

#include <optional>
#include <string>
#include <vector>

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

// The contacts' time constant: MuJoCo's default solref (0.02 s, damping ratio 1), which the model
// keeps. MuJoCo's soft contacts need timestep <= kContactTimeConstant / 2 (scene validation).
inline constexpr double kContactTimeConstant = 0.02;

// The contact and constraint buffers the model gets for `objects` objects (see buildSceneMjcf).
int contactBufferSize(int objects);     // nconmax
int constraintBufferSize(int objects);  // njmax
// The bytes of one mjData for a scene of `objects` objects (mjData's arena plus its stack),
// estimated from the buffer sizes; within a few percent of mj_makeData (tests/scene_io_test.cpp).
double estimatedMjDataBytes(int objects);
// The most objects a scene may have: one mjData is then about 374 MB (it grows with the square of
// njmax), and a planner holds one per thread plus the executor's and a few scratch ones. The paper's
// scenes have at most 36 (136 MB).
inline constexpr int kMaxObjects = 64;

struct MjcfOptions {
  // For a model a person opens (kdrrf scene export): each object's body placed at its pose with
  // joint references equal to it, so that the model opens with the objects where the scene has
  // them and qpos still holds each object's world pose; and a keyframe "start" with the arm's
  // initial joints and the objects' poses. The planner's model keeps bodies at the origin (qpos0 =
  // 0), which keeps its arithmetic, and so its rollouts, exactly as they are.
  bool for_export = false;
  // The full-physics world (execution/full_executor.h) instead of the planner's model:
  // objects are free bodies resting on the table under gravity with table contacts, the arm is
  // torque-driven through motors with the Franka's joint torque limits and a realistic rotor
  // inertia, and the step is fullPhysicsTimestep(). Joint names stay; object i's free joint is
  // named obj<i> and its qpos is (x, y, z, qw, qx, qy, qz).
  bool full_physics = false;
  // For the executor's camera (perception/): the file name of each object's tag texture (a PNG
  // the model loader finds, tags[i] for object i; empty: no tags) and the square it covers, centred
  // on the object's top face (tag_squares[i], m). Tags are visual only: no mass, no contacts.
  std::vector<std::string> tags = {};
  std::vector<double> tag_squares = {};
  // A fixed camera named kPerceptionCamera.
  std::optional<CameraSpec> camera = std::nullopt;
};

inline constexpr const char* kPerceptionCamera = "perception";
// The height above the table top of the tag's printed face on an object `size_z` tall.
double tagFaceHeight(double size_z);

// The published Franka Emika Panda joint torque limits (Nm): 87 on joints 1-4, 12 on joints 5-7
// ("Robot and interface specifications", Franka Control Interface documentation).
// The full world's table top: an invisible plane at z = 0 that the objects' table pairs use.
inline constexpr const char* kTableTopGeom = "table_top";

inline constexpr double kPandaTorqueLimit[7] = {87, 87, 87, 87, 12, 12, 12};
// The full world's physics step: the planner's step split into equal parts of at most 2 ms (MuJoCo's
// recommendation for stiff resting contacts), so that every control duration, a multiple of the
// planner's step, is a whole number of full-world steps.
double fullPhysicsTimestep(const Scene& scene);
int fullPhysicsSubsteps(const Scene& scene);
// Height of object i's centre when it rests on the table top (z = 0).
inline double restingHeight(const ObjectSpec& o) { return o.size_z / 2; }

// The full MJCF of the scene. Contact and constraint buffers are sized for the number of objects.
std::string buildSceneMjcf(const Scene& scene, const MjcfOptions& options = {});

}  // namespace kdrrf
