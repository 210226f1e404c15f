// Small hand-built scenes shared by the tests.
#pragma once

#include <optional>

#include <gtest/gtest.h>

#include "kdrrf/world/kinematics.h"
#include "kdrrf/world/transition.h"

namespace kdrrf::testing {

inline ObjectSpec cube(const std::string& id, double x, double y, double yaw = 0.0) {
  ObjectSpec o;
  o.id = id;
  o.pose = {x, y, yaw};
  return o;
}

// A joint configuration the IK solver starts from: elbow up, hand over the table.
inline constexpr panda::Joints kReadyJoints = {0.0, 0.3, 0.0, -2.2, 0.0, 2.5, 0.8};

// Arm joints drawn uniformly within the Panda's limits.
inline panda::Joints randomJoints(Rng& rng) {
  panda::Joints q;
  for (int j = 0; j < panda::kDof; ++j) q[j] = uniform(rng, panda::kJointLower[j], panda::kJointUpper[j]);
  return q;
}

// Arm joints with the tool at `pose` on the manifold, or a test failure.
inline panda::Joints armAt(const World& world, mjData* d, const Pose2& pose, std::uint64_t seed = 1) {
  Rng rng(seed);
  const auto q = solvePlanarIk(world, d, pose, world.scene().robot.push_height, kReadyJoints, rng);
  EXPECT_TRUE(q.has_value()) << "no IK solution at " << pose.x << ", " << pose.y << ", " << pose.yaw;
  return q.value_or(kReadyJoints);
}

// The scene's objects at rest with the arm's tool at `pose`.
inline State stateWithArmAt(const World& world, mjData* d, const Pose2& pose) {
  State q(world.numObjects());
  for (int i = 0; i < world.numObjects(); ++i) q.setObject(i, world.scene().objects[i].pose);
  q.setRobot(armAt(world, d, pose));
  return q;
}

}  // namespace kdrrf::testing

namespace kdrrf::testing {

// A small scene of `task` type on the default table, the arm at the pushing height over
// (0.33, 0) with yaw pi/2 (joints solved here), objects listed by the caller.
inline Scene smallScene(const std::string& task, std::vector<ObjectSpec> objects) {
  Scene s;
  s.name = "small-" + task;
  s.task.type = task;
  s.objects = std::move(objects);
  World world(s);
  MjDataPtr d = world.makeData();
  s.robot.initial_joints = armAt(world, d.get(), {0.33, 0.0, kPi / 2});
  return s;
}

inline ObjectSpec classed(const std::string& id, double x, double y, int class_id) {
  ObjectSpec o = cube(id, x, y);
  o.class_id = class_id;
  return o;
}

// The planner tests' small scenes, one per task: each solvable in seconds by every planner.
inline Scene relocatingScene() {
  ObjectSpec target = cube("target", 0.5, -0.05);
  target.target = true;
  Scene s = smallScene("relocating", {target, cube("a", 0.6, 0.1), cube("b", 0.45, 0.2)});
  s.task.params = {{"goal_x", 0.55}, {"goal_y", -0.22}, {"goal_radius", 0.1}};
  return s;
}

inline Scene graspingScene() {
  ObjectSpec target = cube("target", 0.55, 0.1, 0.5);
  target.target = true;
  return smallScene("grasping", {target, cube("a", 0.62, 0.1), cube("b", 0.5, -0.15)});
}

inline Scene sortingScene() {
  return smallScene("sorting", {classed("a0", 0.5, 0.0, 0), classed("b0", 0.56, 0.0, 1), classed("a1", 0.62, 0.0, 0),
                                classed("b1", 0.5, 0.12, 1)});
}

inline Scene sortingGoalsScene() {
  Scene s = smallScene("sorting-goals", {classed("a0", 0.5, 0.05, 0), classed("b0", 0.5, -0.05, 1)});
  s.goal_regions = {{0, 0.5, -0.17, 0.12, 0.12}, {1, 0.5, 0.17, 0.12, 0.12}};
  return s;
}

}  // namespace kdrrf::testing
