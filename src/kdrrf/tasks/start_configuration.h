// The robot's start configuration for scenes that give no robot.initial_joints (a scene written by
// hand): planar IK at a start tool pose, robot.start_tool or kDefaultStartTool, both in the base's
// frame, so that a moved or turned base keeps its start in front of it. A solution is accepted
// only if the start state is in Q_valid and the arm touches nothing (tasks/scene_generator.h).
#pragma once

#include <stdexcept>
#include <string>

#include "kdrrf/model/panda.h"
#include "kdrrf/model/scene.h"
#include "kdrrf/model/scene_io.h"

namespace kdrrf {

// The generator's start (GeneratorOptions::start_tcp for a base at the origin): 0.35 m in front of
// the base on its x axis, the fingers side by side along it (tool yaw pi/2), at robot.push_height.
inline constexpr Pose2 kDefaultStartTool{0.35, 0.0, kPi / 2};

// The IK's first guess: elbow up, the hand low in front of the robot.
inline constexpr panda::Joints kStartIkSeed = {0.0, 0.3, 0.0, -2.4, 0.0, 2.7, 0.8};

// robot.start_tool, or kDefaultStartTool: in the base's frame.
Pose2 startTool(const RobotSpec& robot);
// The same pose in the world frame (base * start_tool).
Pose2 startToolInWorld(const RobotSpec& robot);

// Why no start configuration was found; `field` is "robot.start_tool" when the scene gives one,
// "robot" for the default pose.
class StartPoseError : public std::runtime_error {
 public:
  StartPoseError(std::string field, std::string reason)
      : std::runtime_error(field + ": " + reason), field_(std::move(field)), reason_(std::move(reason)) {}
  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string field_, reason_;
};

// Joint angles that put the tool at the start pose (deterministic: the IK's restarts have a fixed
// seed), with the start state valid and the arm free. Ignores robot.initial_joints. Throws
// StartPoseError for an unreachable pose or one where the arm collides.
panda::Joints solveStartJoints(const Scene& scene);
// The scene with robot.initial_joints solved if it has none; a scene that has them is unchanged.
Scene withStartJoints(Scene scene);

// loadScene / parseScene, then withStartJoints, with a StartPoseError reported as a SceneError on
// the field's line: "file:line: robot.start_tool: reason".
Scene loadPlanningScene(const std::string& path);
Scene parsePlanningScene(const std::string& yaml_text, const std::string& source_name);
// The start configuration of a parsed file, errors as above.
panda::Joints solveStartJoints(const Scene& scene, const SceneLines& lines);

}  // namespace kdrrf
