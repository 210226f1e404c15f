// Scenes without robot.initial_joints: the start joints solved by IK at robot.start_tool (or the
// default in front of the base), the errors for a start pose the arm cannot take, and
// `kdrrf scene solve-start`.
#include "kdrrf/tasks/start_configuration.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "command_line.h"
#include "scratch_dir.h"

#include "kdrrf/tasks/scene_generator.h"
#include "kdrrf/world/kinematics.h"
#include "kdrrf/world/world.h"

namespace kdrrf {
namespace {

// A scene as a new user writes it: no joint angles. Line 3 is `robot:`, 4 the base; start_tool
// goes in before the push height, on line 5.
const std::string kHandWritten = testing::readText(KDRRF_SOURCE_DIR "/scenes/hand-written.yaml");

std::string withStartTool(const std::string& pose) {
  std::string text = kHandWritten;
  text.replace(text.find("  push_height"), 0, "  start_tool: " + pose + "\n");
  return text;
}

// The tool pose the joints give, by forward kinematics in MuJoCo.
Pose2 toolAt(const Scene& scene) {
  World world(scene);
  MjDataPtr d = world.makeData();
  setArm(world, d.get(), *scene.robot.initial_joints);
  const TcpPose p = tcpPose(world, d.get());
  EXPECT_NEAR(p.position.z(), scene.robot.push_height, 1e-3);
  EXPECT_LT(p.tilt(), 1e-2);
  return {p.position.x(), p.position.y(), p.yaw()};
}

TEST(StartConfiguration, DefaultPoseIsInFrontOfTheBase) {
  const Scene scene = parsePlanningScene(kHandWritten, "t.yaml");
  ASSERT_TRUE(scene.robot.initial_joints);
  const Pose2 tool = toolAt(scene);
  EXPECT_NEAR(tool.x, 0.35, 1e-3);
  EXPECT_NEAR(tool.y, 0.0, 1e-3);
  EXPECT_NEAR(std::abs(wrapAngle(tool.yaw - kPi / 2)), 0.0, 1e-2);
  EXPECT_TRUE(startStateIsValid(scene));
  // Deterministic: the same file always gets the same joints.
  EXPECT_EQ(parsePlanningScene(kHandWritten, "t.yaml").robot.initial_joints, scene.robot.initial_joints);
}

// A moved and turned base carries its start pose with it.
TEST(StartConfiguration, StartToolIsInTheBaseFrame) {
  std::string text = withStartTool("[0.3, 0.05, 1.2]");
  text.replace(text.find("base: [0, 0, 0]"), 15, "base: [0.05, -0.1, 0.3]");
  const Scene scene = parsePlanningScene(text, "t.yaml");
  const Pose2 tool = toolAt(scene);
  EXPECT_NEAR(tool.x, 0.05 + std::cos(0.3) * 0.3 - std::sin(0.3) * 0.05, 1e-3);
  EXPECT_NEAR(tool.y, -0.1 + std::sin(0.3) * 0.3 + std::cos(0.3) * 0.05, 1e-3);
  EXPECT_NEAR(std::abs(wrapAngle(tool.yaw - 1.5)), 0.0, 1e-2);
}

TEST(StartConfiguration, GivenJointsAreKept) {
  std::string text = kHandWritten;
  text.replace(text.find("  push_height"), 0, "  initial_joints: [0, 0.3, 0, -2.4, 0, 2.7, 0.8]\n");
  const Scene scene = parsePlanningScene(text, "t.yaml");
  EXPECT_EQ(*scene.robot.initial_joints, (panda::Joints{0, 0.3, 0, -2.4, 0, 2.7, 0.8}));
}

TEST(StartConfiguration, UnreachablePoseNamesFileLineAndField) {
  try {
    parsePlanningScene(withStartTool("[1.5, 0.0, 0.0]"), "t.yaml");
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.line(), 5);
    EXPECT_EQ(e.field(), "robot.start_tool");
    EXPECT_EQ(std::string(e.what()).rfind("t.yaml:5: robot.start_tool: ", 0), 0u) << e.what();
    EXPECT_NE(e.reason().find("cannot reach"), std::string::npos) << e.what();
  }
}

// A 12 cm block: wider than the open fingers, which a 5 cm cube would fit between.
std::string withBigTarget(std::string text, const std::string& at) {
  text.replace(text.find("[0.5, 0.0, 0.0]"), 15, at + ", size: [0.12, 0.12, 0.05]");
  return text;
}

TEST(StartConfiguration, PoseOnAnObjectIsRefused) {
  try {
    parsePlanningScene(withBigTarget(withStartTool("[0.5, 0.0, 1.5708]"), "[0.5, 0.0, 0.0]"), "t.yaml");
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("t.yaml:5: robot.start_tool: ", 0), 0u) << e.what();
    EXPECT_NE(e.reason().find("touches"), std::string::npos) << e.what();
  }
}

// Without start_tool, the default pose's failure points at the robot block.
TEST(StartConfiguration, DefaultPoseBlockedNamesTheRobot) {
  try {
    parsePlanningScene(withBigTarget(kHandWritten, "[0.35, 0.0, 0.0]"), "t.yaml");
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("t.yaml:3: robot: no robot.initial_joints", 0), 0u) << e.what();
  }
}

TEST(StartConfiguration, MalformedStartToolNamesItsLine) {
  const auto message = [](const std::string& pose) {
    try {
      parseScene(withStartTool(pose), "t.yaml");
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("[0.3, 0.1]").rfind("t.yaml:5: robot.start_tool: expected a list of 3 numbers [x, y, yaw]", 0), 0u);
  EXPECT_EQ(message("[0.3, .nan, 0]").rfind("t.yaml:5: robot.start_tool", 0), 0u) << message("[0.3, .nan, 0]");
  EXPECT_NE(message("[0.3, .nan, 0]").find("finite"), std::string::npos) << message("[0.3, .nan, 0]");
}

class StartCommands : public testing::ScratchDirTest {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(path(name)) << text;
    return path(name);
  }
};

// The README's promise: a hand-written scene without joint angles plans (and reaches the goal).
TEST_F(StartCommands, HandWrittenSceneWithoutJointsPlans) {
  write("scene.yaml", kHandWritten);
  const auto r = testing::kdrrf("plan scene.yaml --budget 30 --seed 1 -o run.json --no-pictures", dir_.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto run = nlohmann::json::parse(testing::readText(path("run.json")));
  EXPECT_EQ(run["outcome"], "goal") << r.output;
  EXPECT_TRUE(run["success"].get<bool>());
}

TEST_F(StartCommands, PlanReportsAnUnreachableStartWithItsLine) {
  write("far.yaml", withStartTool("[0.0, 1.2, 0.0]"));
  const auto r = testing::kdrrf("plan far.yaml --budget 5 -o run.json --no-pictures", dir_.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("far.yaml:5: robot.start_tool: "), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(path("run.json")));
}

// solve-start writes the joints the library would solve, keeps everything else, and the written
// file loads without solving again.
TEST_F(StartCommands, SolveStartRoundTrip) {
  write("in.yaml", withStartTool("[0.32, -0.04, 1.4]"));
  const auto r = testing::kdrrf("scene solve-start in.yaml -o out.yaml", dir_.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Scene before = loadScene(path("in.yaml"));
  const Scene after = loadScene(path("out.yaml"));
  ASSERT_FALSE(before.robot.initial_joints);
  ASSERT_TRUE(after.robot.initial_joints);
  // The written joints put the tool centre point where start_tool asks, pointing down, by the
  // Panda's published DH kinematics (not the library's solver): in the base's frame, at the
  // pushing height above the table.
  const panda::Joints q = *after.robot.initial_joints;
  EXPECT_TRUE(panda::withinLimits(q));
  const Eigen::Isometry3d flange = panda::dhFlangePose(q);
  const Eigen::Vector3d tcp = flange * Eigen::Vector3d(0, 0, panda::kFlangeToTcp);
  EXPECT_NEAR(tcp.x(), 0.32, 1e-3);
  EXPECT_NEAR(tcp.y(), -0.04, 1e-3);
  EXPECT_NEAR(tcp.z(), before.robot.push_height, 1e-3);
  EXPECT_LT((flange.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(0, 0, -1)).norm(), 1e-2);
  Scene expected = before;
  expected.robot.initial_joints = after.robot.initial_joints;
  EXPECT_EQ(after, expected);
  EXPECT_EQ(loadPlanningScene(path("out.yaml")), after);
  // Without -o the file itself is rewritten.
  ASSERT_EQ(testing::kdrrf("scene solve-start in.yaml", dir_.string()).exit_code, 0);
  EXPECT_EQ(loadScene(path("in.yaml")), after);
}

TEST_F(StartCommands, SolveStartLeavesNoFileOnError) {
  write("far.yaml", withStartTool("[2.0, 0.0, 0.0]"));
  const auto r = testing::kdrrf("scene solve-start far.yaml -o out.yaml", dir_.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("far.yaml:5: robot.start_tool: "), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(path("out.yaml")));
}

}  // namespace
}  // namespace kdrrf
