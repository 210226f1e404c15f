#include "kdrrf/tasks/start_configuration.h"

#include <cmath>

#include <fmt/format.h>

#include "kdrrf/model/random.h"
#include "kdrrf/tasks/scene_generator.h"
#include "kdrrf/world/kinematics.h"
#include "kdrrf/world/world.h"

namespace kdrrf {
namespace {

// The seed of the IK's random restarts: fixed, so that a scene always gets the same joints.
constexpr std::uint64_t kStartIkRngSeed = 0x57A27;

std::string poseText(const Pose2& p) { return fmt::format("[{:.4g}, {:.4g}, {:.4g}]", p.x, p.y, p.yaw); }

// Why the start state with these joints is not acceptable, from a world with every object (built
// only once the cheap check has failed, to name the reason).
std::string whyInvalid(const Scene& scene) {
  World world(scene);
  MjDataPtr d = world.makeData();
  const State q = world.initialState();
  if (const Validity v = world.validity(q, d.get()); v != Validity::Valid)
    return fmt::format("the start state is not valid ({})", toString(v));
  return "the arm there touches the table, an obstacle, an object or itself";
}

}  // namespace

Pose2 startTool(const RobotSpec& robot) { return robot.start_tool.value_or(kDefaultStartTool); }

Pose2 startToolInWorld(const RobotSpec& robot) {
  const Pose2 t = startTool(robot);
  const Pose2& b = robot.base;
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  return {b.x + c * t.x - s * t.y, b.y + s * t.x + c * t.y, wrapAngle(b.yaw + t.yaw)};
}

panda::Joints solveStartJoints(const Scene& scene) {
  const std::string field = scene.robot.start_tool ? "robot.start_tool" : "robot";
  const Pose2 local = startTool(scene.robot);
  const Pose2 target = startToolInWorld(scene.robot);
  const std::string which = scene.robot.start_tool
                                ? fmt::format("the start tool pose {} (base frame)", poseText(local))
                                : fmt::format("no robot.initial_joints, and the default start tool pose {} (base "
                                              "frame; set robot.start_tool to choose another)",
                                              poseText(local));

  // IK on the robot alone: objects and obstacles do not change the arm's kinematics.
  Scene robot_only = scene;
  robot_only.objects.clear();
  robot_only.obstacles.clear();
  robot_only.goal_regions.clear();
  robot_only.robot.initial_joints.reset();
  World world(robot_only);
  MjDataPtr d = world.makeData();
  Rng rng(kStartIkRngSeed);
  const auto joints = solvePlanarIk(world, d.get(), target, scene.robot.push_height, kStartIkSeed, rng);
  if (!joints)
    throw StartPoseError(field, fmt::format("{}: the arm cannot reach it (world ({:.4g}, {:.4g}) at height {:.4g} m, "
                                            "{:.3g} m from the base) with the tool pointing down",
                                            which, target.x, target.y, scene.robot.push_height,
                                            std::hypot(local.x, local.y)));

  Scene solved = scene;
  solved.robot.initial_joints = *joints;
  if (!startStateIsValid(solved)) throw StartPoseError(field, fmt::format("{}: {}", which, whyInvalid(solved)));
  return *joints;
}

Scene withStartJoints(Scene scene) {
  if (!scene.robot.initial_joints) scene.robot.initial_joints = solveStartJoints(scene);
  return scene;
}

panda::Joints solveStartJoints(const Scene& scene, const SceneLines& lines) {
  try {
    return solveStartJoints(scene);
  } catch (const StartPoseError& e) {
    throw SceneError(lines.source(), lines.lineOf(e.field()), e.field(), e.reason());
  }
}

Scene parsePlanningScene(const std::string& yaml_text, const std::string& source_name) {
  SceneLines lines;
  Scene scene = parseScene(yaml_text, source_name, &lines);
  if (!scene.robot.initial_joints) scene.robot.initial_joints = solveStartJoints(scene, lines);
  return scene;
}

Scene loadPlanningScene(const std::string& path) { return parsePlanningScene(readSceneFile(path), path); }

}  // namespace kdrrf
