#include "kdrrf/model/scene_io.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "scratch_dir.h"

#include "kdrrf/model/mjcf_builder.h"
#include "kdrrf/model/mujoco_support.h"
#include "kdrrf/world/world.h"

namespace kdrrf {
namespace {

namespace fs = std::filesystem;

const std::string kExample = std::string(KDRRF_SOURCE_DIR) + "/scenes/example-relocating.yaml";

// A valid scene with one entry per line, so that the tests can name the line of each value:
// 7 and 8 are objects a and b, 10 the obstacle, 12 the goal region, 14 the task type.
const std::string kBase = R"(name: t
table: {center: [0.55, 0.0], size: [0.8, 1.0]}
robot:
  base: [0, 0, 0]
  push_height: 0.01
objects:
  - {id: a, pose: [0.4, 0.0, 0.0], target: true}
  - {id: b, pose: [0.5, 0.1, 0.0]}
obstacles:
  - {id: wall, pose: [0.7, -0.2, 0.0], size: [0.1, 0.02, 0.1]}
goal_regions:
  - {class: 0, center: [0.8, 0.3], size: [0.1, 0.1]}
task:
  type: relocating
  goal_x: 0.8
  goal_y: 0.3
  goal_radius: 0.1
)";

// kBase with its one occurrence of `from` replaced by `to`.
std::string with(const std::string& from, const std::string& to, std::string text = kBase) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' is not in the scene text";
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << "'" << from << "' is not unique";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Parses `yaml` as "t.yaml" and checks the error: "t.yaml:<line>: <field>: <reason...>".
void expectError(const std::string& yaml, int line, const std::string& field, const std::string& reason_part) {
  try {
    parseScene(yaml, "t.yaml");
    ADD_FAILURE() << "no error; expected " << field << ": " << reason_part << "\n" << yaml;
  } catch (const SceneError& e) {
    const std::string prefix = field.empty() ? fmt::format("t.yaml:{}: ", line) : fmt::format("t.yaml:{}: {}: ", line, field);
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(prefix, 0), 0u) << "message: " << message << "\nexpected prefix: " << prefix;
    EXPECT_NE(e.reason().find(reason_part), std::string::npos) << "message: " << message;
    EXPECT_EQ(e.line(), line);
    EXPECT_EQ(e.field(), field);
  }
}

TEST(SceneIoParse, ReadsEveryFieldOfTheBaseScene) {
  const Scene s = parseScene(kBase, "t.yaml");
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.table, TableSpec{});
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].id, "a");
  EXPECT_TRUE(s.objects[0].target);
  EXPECT_FALSE(s.objects[1].target);
  EXPECT_EQ(s.objects[1].pose, (Pose2{0.5, 0.1, 0.0}));
  EXPECT_EQ(s.objects[1].mass, ObjectSpec{}.mass);  // defaults for omitted keys
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].size_y, 0.02);
  ASSERT_EQ(s.goal_regions.size(), 1u);
  EXPECT_EQ(s.goal_regions[0].center_x, 0.8);
  EXPECT_EQ(s.physics, PhysicsSpec{});
  EXPECT_FALSE(s.robot.initial_joints.has_value());
  EXPECT_EQ(s.task.type, "relocating");
  EXPECT_EQ(s.task.params, (std::map<std::string, double>{{"goal_x", 0.8}, {"goal_y", 0.3}, {"goal_radius", 0.1}}));
}

TEST(SceneIoErrors, UnknownKeyAtEveryLevel) {
  expectError(kBase + "colour: red\n", 18, "colour", "unknown key");
  expectError(with("size: [0.8, 1.0]", "size: [0.8, 1.0], centre: [0, 0]"), 2, "table.centre", "unknown key");
  expectError(with("  push_height: 0.01\n", "  push_height: 0.01\n  reach: 1\n"), 6, "robot.reach", "unknown key");
  expectError(with("{id: b,", "{id: b, colour: red,"), 8, "objects[1].colour", "unknown key (allowed here: id, pose");
  expectError(with("{id: wall,", "{id: wall, mass: 1,"), 10, "obstacles[0].mass", "unknown key");
  expectError(with("{class: 0,", "{class: 0, shape: 1,"), 12, "goal_regions[0].shape", "unknown key");
  expectError(with("name: t\n", "name: t\nphysics: {timestep: 0.002, gravity: 0}\n"), 2, "physics.gravity",
              "unknown key");
}

TEST(SceneIoErrors, DuplicateKey) {
  expectError(with("{id: b,", "{id: b, mass: 1, mass: 2,"), 8, "objects[1].mass", "duplicate key");
}

TEST(SceneIoErrors, MissingRequiredField) {
  // A missing field is reported at the line of the map that lacks it.
  expectError(with("name: t\n", ""), 1, "name", "missing required field");
  expectError(with("{id: b, ", "{"), 8, "objects[1].id", "missing required field");
  expectError(with(", pose: [0.5, 0.1, 0.0]", ""), 8, "objects[1].pose", "missing required field");
  expectError(with("  base: [0, 0, 0]\n", ""), 3, "robot.base", "missing required field");
  expectError(with(", size: [0.1, 0.02, 0.1]", ""), 10, "obstacles[0].size", "missing required field");
  expectError(with("  type: relocating\n", ""), 13, "task.type", "missing required field");
  expectError(with("table: {center: [0.55, 0.0], size: [0.8, 1.0]}\n", ""), 1, "table", "missing required field");
}

TEST(SceneIoErrors, WrongType) {
  expectError(with("{id: b,", "{id: b, mass: heavy,"), 8, "objects[1].mass", "expected a number, got 'heavy'");
  expectError(with("{id: b,", "{id: b, mass: \"0.2\","), 8, "objects[1].mass", "expected a number, got the string");
  expectError(with("[0.5, 0.1, 0.0]", "[0.5, 0.1]"), 8, "objects[1].pose",
              "expected a list of 3 numbers [x, y, yaw], got a list of 2");
  expectError(with("[0.5, 0.1, 0.0]", "[0.5, 0.1, zero]"), 8, "objects[1].pose[2]", "expected a number");
  expectError(with("{id: b,", "{id: b, class: 1.5,"), 8, "objects[1].class", "expected a whole number");
  expectError(with("target: true", "target: yes"), 7, "objects[0].target", "expected true or false");
  expectError(with("name: t", "name: [t]"), 1, "name", "expected a string, got a list");
  expectError(with("  goal_x: 0.8", "  goal_x: far"), 15, "task.goal_x", "expected a number");
  expectError(with("  base: [0, 0, 0]", "  base: {x: 0}"), 4, "robot.base", "expected a list of 3 numbers");
  expectError(with("obstacles:\n  - {id: wall, pose: [0.7, -0.2, 0.0], size: [0.1, 0.02, 0.1]}\n", "obstacles:\n"),
              9, "obstacles", "expected a list (write [] for none), got nothing");
  expectError(with("  - {id: a,", "  - 3\n  - {id: a,"), 7, "objects[0]", "expected a map, got '3'");
}

TEST(SceneIoErrors, NonFiniteNumbers) {
  expectError(with("{id: b,", "{id: b, mass: .inf,"), 8, "objects[1].mass", "must be a finite number");
  expectError(with("[0.5, 0.1, 0.0]", "[.nan, 0.1, 0.0]"), 8, "objects[1].pose[0]", "must be a finite number");
  expectError(with("[0.5, 0.1, 0.0]", "[0.5, 1e999, 0.0]"), 8, "objects[1].pose[1]", "out of the range of a double");
  expectError(with("  goal_radius: 0.1", "  goal_radius: -.inf"), 17, "task.goal_radius", "must be a finite number");
}

TEST(SceneIoErrors, SizesAndMassMustBePositive) {
  expectError(with("{id: b,", "{id: b, size: [0.05, 0, 0.05],"), 8, "objects[1].size[1]", "must be greater than 0, got 0");
  expectError(with("{id: b,", "{id: b, mass: -1,"), 8, "objects[1].mass", "must be greater than 0, got -1");
  expectError(with("size: [0.8, 1.0]", "size: [-0.8, 1.0]"), 2, "table.size[0]", "must be greater than 0");
  expectError(with("[0.1, 0.02, 0.1]", "[0.1, 0.02, -0.1]"), 10, "obstacles[0].size[2]", "must be greater than 0");
  expectError(with("size: [0.1, 0.1]}", "size: [0.1, 0.0]}"), 12, "goal_regions[0].size[1]", "must be greater than 0");
  expectError(with("push_height: 0.01", "push_height: 0"), 5, "robot.push_height", "must be greater than 0");
  expectError(with("name: t\n", "name: t\nphysics: {timestep: 0}\n"), 2, "physics.timestep", "must be greater than 0");
}

// MuJoCo's soft contacts need timestep <= timeconst / 2 (0.01 s for the 0.02 s time constant).
TEST(SceneIoErrors, TimestepMustStayWithinHalfTheContactTimeConstant) {
  expectError(with("name: t\n", "name: t\nphysics: {timestep: 0.0101}\n"), 2, "physics.timestep",
              "0.0101 s is above 0.01 s, half the contacts' time constant (0.02 s)");
  EXPECT_NO_THROW(parseScene(with("name: t\n", "name: t\nphysics: {timestep: 0.01}\n"), "t.yaml"));
}

// kBase with `count` objects in place of its two (laid out on a grid, apart).
std::string withObjects(int count) {
  std::string list;
  for (int i = 0; i < count; ++i)
    list += fmt::format("  - {{id: o{}, pose: [{:.2f}, {:.2f}, 0.0]{}}}\n", i, 0.2 + 0.06 * (i % 10),
                        -0.45 + 0.06 * (i / 10), i == 0 ? ", target: true" : "");
  return with("  - {id: a, pose: [0.4, 0.0, 0.0], target: true}\n  - {id: b, pose: [0.5, 0.1, 0.0]}\n", list);
}

TEST(SceneIoErrors, ObjectCountIsBoundedWithItsMemoryCost) {
  expectError(withObjects(kMaxObjects + 1), 6, "objects",
              fmt::format("{} objects are more than the {} allowed: one simulation copy (mjData) would need about",
                          kMaxObjects + 1, kMaxObjects));
}

// The memory figure the limit's message gives is what mj_makeData allocates (arena and stack).
TEST(SceneLimits, MjDataEstimateMatchesMujoco) {
  for (int n : {0, 9, 36, kMaxObjects}) {
    Scene scene;
    scene.table.size_x = scene.table.size_y = 4;
    for (int i = 0; i < n; ++i) {
      ObjectSpec o;
      o.id = fmt::format("o{}", i);
      o.pose = {0.1 * (i % 20) - 1, 0.1 * (i / 20) - 1, 0};
      scene.objects.push_back(o);
    }
    const MjModelPtr m = loadModelFromXml(buildSceneMjcf(scene), "limits");
    const MjDataPtr d(mj_makeData(m.get()));
    ASSERT_TRUE(d);
    const double actual = static_cast<double>(d->nbuffer) + sizeof(mjtNum) * static_cast<double>(d->nstack);
    EXPECT_NEAR(estimatedMjDataBytes(n), actual, 0.05 * actual) << n << " objects";
  }
}

TEST(SceneIoErrors, FrictionMustNotBeNegative) {
  expectError(with("{id: b,", "{id: b, friction: -0.1,"), 8, "objects[1].friction", "must not be negative");
  expectError(with("name: t\n", "name: t\nphysics:\n  contact_friction: -1\n"), 3, "physics.contact_friction",
              "must not be negative");
  expectError(with("name: t\n", "name: t\nphysics: {robot_friction: -0.5}\n"), 2, "physics.robot_friction",
              "must not be negative");
}

TEST(SceneIoErrors, FrictionConeIsPyramidalOrElliptic) {
  expectError(with("name: t\n", "name: t\nphysics:\n  friction_cone: circular\n"), 3, "physics.friction_cone",
              "'circular' is not a friction cone (expected pyramidal or elliptic)");
  expectError(with("name: t\n", "name: t\nphysics: {friction_cone: [elliptic]}\n"), 2, "physics.friction_cone",
              "expected a string");
  // The planner's model takes the cone; its default is the pyramid the planners were measured with.
  EXPECT_EQ(parseScene(kBase, "t.yaml").physics.friction_cone, FrictionCone::Pyramidal);
  for (const FrictionCone cone : {FrictionCone::Pyramidal, FrictionCone::Elliptic}) {
    Scene s = parseScene(with("name: t\n", fmt::format("name: t\nphysics: {{friction_cone: {}}}\n", toString(cone))),
                         "t.yaml");
    EXPECT_EQ(s.physics.friction_cone, cone);
    const MjModelPtr model = loadModelFromXml(buildSceneMjcf(s), "t.xml");
    EXPECT_EQ(model->opt.cone, cone == FrictionCone::Elliptic ? mjCONE_ELLIPTIC : mjCONE_PYRAMIDAL);
  }
}

TEST(SceneIoErrors, ObjectsMustNotOverlap) {
  expectError(with("[0.5, 0.1, 0.0]", "[0.42, 0.01, 0.3]"), 8, "objects[1].pose",
              "object 'b' overlaps object 'a' (objects[0])");
  // Side by side is fine.
  EXPECT_NO_THROW(parseScene(with("[0.5, 0.1, 0.0]", "[0.45, 0.0, 0.0]"), "t.yaml"));
}

TEST(SceneIoErrors, ObjectsMustStayOnTheTable) {
  // The centre is on the table, one corner is not.
  expectError(with("[0.5, 0.1, 0.0]", "[0.94, 0.1, 0.0]"), 8, "objects[1].pose", "object 'b' is off the table");
  expectError(with("[0.5, 0.1, 0.0]", "[0.5, 0.49, 0.5]"), 8, "objects[1].pose", "is off the table");
  // Flush with the edge is on the table.
  EXPECT_NO_THROW(parseScene(with("[0.5, 0.1, 0.0]", "[0.925, 0.1, 0.0]"), "t.yaml"));
}

TEST(SceneIoErrors, ObjectsMustNotTouchObstacles) {
  expectError(with("[0.5, 0.1, 0.0]", "[0.7, -0.2, 0.0]"), 8, "objects[1].pose",
              "object 'b' overlaps obstacle 'wall' (obstacles[0])");
  expectError(with("[0.5, 0.1, 0.0]", "[0.7, -0.17, 0.0]"), 8, "objects[1].pose", "overlaps obstacle 'wall'");
  expectError(with("[0.7, -0.2, 0.0]", "[0.98, -0.2, 0.0]"), 10, "obstacles[0].pose", "obstacle 'wall' is off the table");
}

TEST(SceneIoErrors, IdsMustBeUniqueAndWellFormed) {
  expectError(with("{id: b,", "{id: a,"), 8, "objects[1].id", "duplicate id 'a' (already used by objects[0])");
  expectError(with("{id: wall,", "{id: b,"), 10, "obstacles[0].id", "duplicate id 'b'");
  expectError(with("{id: b,", "{id: \"my box\","), 8, "objects[1].id", "use only letters, digits");
}

TEST(SceneIoErrors, SortingGoalsNeedsARegionForEveryClass) {
  std::string yaml = with("type: relocating", "type: sorting-goals");
  yaml = with("{id: b,", "{id: b, class: 1,", yaml);
  expectError(yaml, 8, "objects[1].class", "class 1 has no goal region");
  // Without a class key the object's class is 0; the error points at the object.
  yaml = with("goal_regions:\n  - {class: 0, center: [0.8, 0.3], size: [0.1, 0.1]}\n", "goal_regions: []\n", yaml);
  expectError(yaml, 7, "objects[0].class", "class 0 has no goal region");
  expectError(with("{class: 0,", "{class: -1,"), 12, "goal_regions[0].class", "must not be negative");
  expectError(with("goal_regions:\n", "goal_regions:\n  - {class: 0, center: [0.3, 0.3], size: [0.1, 0.1]}\n"), 13,
              "goal_regions[1].class", "class 0 already has a goal region");
  expectError(with("center: [0.8, 0.3]", "center: [0.8, 0.48]"), 12, "goal_regions[0].center", "is off the table");
}

TEST(SceneIoErrors, TargetRules) {
  // The target is an object's flag; naming it in the task is the one other spelling, and refused.
  expectError(with("  goal_x: 0.8\n", "  goal_x: 0.8\n  target: b\n"), 16, "task.target", "'target: true'");
  expectError(with("{id: b,", "{id: b, target: true,"), 8, "objects[1].target", "more than one target: 'a' and 'b'");
  expectError(with(", target: true", ""), 14, "task.type", "a relocating task needs a target");
  expectError(with(", target: true", "", with("type: relocating", "type: grasping")), 14, "task.type",
              "a grasping task needs a target");
  // Sorting tasks need none.
  EXPECT_NO_THROW(parseScene(with(", target: true", "", with("type: relocating", "type: sorting")), "t.yaml"));
}

TEST(SceneIoErrors, UnknownTaskType) {
  expectError(with("type: relocating", "type: pushing"), 14, "task.type",
              "unknown task type 'pushing' (known: grasping, relocating, sorting, sorting-goals)");
}

TEST(SceneIoErrors, InitialJointsMustFitThePanda) {
  const std::string good = "  initial_joints: [0, 0, 0, -2.2, 0, 2.2, 0.8]\n";
  EXPECT_NO_THROW(parseScene(with("  push_height", good + "  push_height"), "t.yaml"));
  expectError(with("  push_height", "  initial_joints: [0, 0, 0, -2.2, 0, 2.2]\n  push_height"), 5,
              "robot.initial_joints", "expected a list of 7 numbers");
  expectError(with("  push_height", "  initial_joints: [0, 0, 0, 0.0, 0, 2.2, 0.8]\n  push_height"), 5,
              "robot.initial_joints[3]", "outside the Panda's joint 4 range [-3.0718, -0.0698]");
}

TEST(SceneIoErrors, YamlSyntaxErrorsNameTheLine) {
  expectError(with("[0.5, 0.1, 0.0]}", "[0.5, 0.1, 0.0}"), 8, "", "illegal flow end");
  expectError(with("  push_height: 0.01", "    push_height: 0.01"), 5, "", "end of map not found");
  expectError("", 1, "", "expected a map of scene keys");
  expectError("- 1\n- 2\n", 1, "", "expected a map of scene keys");
  expectError(kBase + "---\nname: u\n", 19, "", "a scene file holds one YAML document");
}

// Found by fuzz/fuzz_scene.cpp: yaml-cpp 0.7's LoadAll never returned on a ',' outside a flow
// collection (the same empty document again and again, memory without bound). Now an error.
TEST(SceneIoErrors, StrayCommaIsAnErrorNotAHang) {
  expectError(",", 1, "", "unexpected ',' (commas separate items only inside [...] or {...})");
  expectError("name: t\n---\n,\n", 3, "", "a scene file holds one YAML document");
  expectError("  ,", 1, "", "");
}

TEST(SceneIoErrors, MissingFileIsASceneError) {
  try {
    loadScene("/nonexistent/scene.yaml");
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/scene.yaml: cannot open the file: No such file or directory");
  }
}

// A scratch directory per test (tests/scratch_dir.h).
class SceneIoFiles : public testing::ScratchDirTest {
 protected:
  void write(const std::string& file, const std::string& text) const { std::ofstream(file) << text; }
};

// Values whose shortest decimal form is long, tiny or unusual.
Scene awkwardScene() {
  Scene s = parseScene(kBase, "t.yaml");
  s.name = "awkward";
  s.table.center_x = 0.1 + 0.2 + 0.25;
  s.robot.base = {-1e-300, 1.0 / 3.0, -kPi};
  s.robot.initial_joints = panda::Joints{0.1, -0.2, 0.3, -2.0, 1e-17, 2.0, std::nextafter(0.8, 1.0)};
  s.robot.push_height = 0.012345678901234567;
  s.physics = {0.0025, 0.7, 0.3, FrictionCone::Elliptic};
  s.objects[1].mass = 1e-6;
  s.objects[1].friction = 0;
  s.objects[1].class_id = 7;
  s.objects[1].pose.yaw = 2.0 / 3.0;
  s.task.params["alpha"] = 123456789.123456789;
  return s;
}

TEST_F(SceneIoFiles, RoundTripIsExact) {
  const Scene base = parseScene(kBase, "t.yaml");
  EXPECT_EQ(parseScene(sceneToYaml(base), "out.yaml"), base);

  const Scene awkward = awkwardScene();
  EXPECT_EQ(parseScene(sceneToYaml(awkward), "out.yaml"), awkward) << sceneToYaml(awkward);

  const std::string file = path("scene.yaml");
  saveScene(awkward, file);
  EXPECT_EQ(loadScene(file), awkward);
  EXPECT_FALSE(fs::exists(file + ".tmp"));
  // Saving again replaces the file.
  saveScene(base, file);
  EXPECT_EQ(loadScene(file), base);
}

TEST_F(SceneIoFiles, EmptyListsRoundTrip) {
  Scene s = parseScene(with(", target: true", "", with("type: relocating", "type: sorting")), "t.yaml");
  s.objects.clear();
  s.obstacles.clear();
  s.goal_regions.clear();
  s.task.params.clear();
  EXPECT_EQ(parseScene(sceneToYaml(s), "out.yaml"), s);
}

TEST_F(SceneIoFiles, SaveRefusesAnInvalidScene) {
  Scene s = parseScene(kBase, "t.yaml");
  s.objects[1].mass = -1;
  const std::string file = path("bad.yaml");
  try {
    saveScene(s, file);
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "objects[1].mass");
  }
  EXPECT_FALSE(fs::exists(file));
  EXPECT_FALSE(fs::exists(file + ".tmp"));
}

TEST_F(SceneIoFiles, ExampleSceneLoadsAndBuildsAWorld) {
  const Scene s = loadScene(kExample);
  EXPECT_EQ(s.name, "example-relocating");
  EXPECT_EQ(s.objects.size(), 6u);
  EXPECT_EQ(s.obstacles.size(), 2u);
  EXPECT_EQ(s.task.type, "relocating");
  EXPECT_EQ(s.task.params.at("goal_radius"), 0.1);
  EXPECT_TRUE(s.task.params.contains("goal_x"));
  EXPECT_TRUE(s.task.params.contains("goal_y"));
  EXPECT_EQ(std::count_if(s.objects.begin(), s.objects.end(), [](const ObjectSpec& o) { return o.target; }), 1);

  const World world(s);
  EXPECT_EQ(world.numObjects(), 6);
  // The arm starts clear of the table, the obstacles and the objects.
  MjDataPtr d = world.makeData();
  EXPECT_EQ(world.validity(world.initialState(), d.get()), Validity::Valid);
  EXPECT_FALSE(world.robotInCollision(world.initialState(), d.get()));

  const std::string file = path("example.yaml");
  saveScene(s, file);
  EXPECT_EQ(loadScene(file), s);
}

TEST_F(SceneIoFiles, CliCheckReportsOkOrTheError) {
  const Run good = kdrrf("scene check '" + kExample + "'");
  EXPECT_EQ(good.exit_code, 0) << good.err;
  EXPECT_NE(good.out.find("example-relocating: 6 objects, 2 obstacles, task relocating: OK"), std::string::npos)
      << good.out;
  EXPECT_EQ(good.err, "");

  const std::string bad = path("bad.yaml");
  write(bad, with("{id: b,", "{id: b, mass: -1,"));
  const Run failed = kdrrf("scene check '" + bad + "'");
  EXPECT_EQ(failed.exit_code, 1);
  EXPECT_NE(failed.err.find("kdrrf: error: " + bad + ":8: objects[1].mass: must be greater than 0"), std::string::npos)
      << failed.err;

  const Run missing = kdrrf("scene check '" + path("missing.yaml") + "'");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("cannot open the file"), std::string::npos) << missing.err;
}

TEST_F(SceneIoFiles, CliExportWritesAModelMujocoCompiles) {
  const std::string xml = path("scene.xml");
  const Run run = kdrrf("scene export '" + kExample + "' -o '" + xml + "'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_FALSE(fs::exists(xml + ".tmp"));

  // What a user sees on opening the file: each object where the scene puts it, with its size and
  // mass, friction loss mu m g (slides) and mu m g r (hinge), r the mean distance of the footprint
  // from its centre (integrated here); the arm's joints (hinges, armature 5) and, in the keyframe
  // "start", its start joints. The expected values come from the scene file, not from the builder.
  const std::string mjcf = read(xml);
  const MjModelPtr model = loadModelFromXml(mjcf, xml);
  const Scene scene = loadScene(kExample);
  const mjModel* m = model.get();
  MjDataPtr d(mj_makeData(m));
  mj_kinematics(m, d.get());  // at qpos0: what the file opens with
  ASSERT_FALSE(scene.objects.empty());
  int squares = 0;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const ObjectSpec& o = scene.objects[i];
    const int body = mj_name2id(m, mjOBJ_BODY, ("obj" + std::to_string(i)).c_str());
    ASSERT_GE(body, 0);
    EXPECT_NEAR(d->xpos[3 * body], o.pose.x, 1e-9) << o.id;
    EXPECT_NEAR(d->xpos[3 * body + 1], o.pose.y, 1e-9) << o.id;
    EXPECT_NEAR(std::atan2(d->xmat[9 * body + 3], d->xmat[9 * body]), wrapAngle(o.pose.yaw), 1e-9) << o.id;
    const int geom = mj_name2id(m, mjOBJ_GEOM, ("obj" + std::to_string(i) + "_geom").c_str());
    EXPECT_NEAR(m->geom_size[3 * geom], o.size_x / 2, 1e-12);
    EXPECT_NEAR(m->geom_size[3 * geom + 1], o.size_y / 2, 1e-12);
    EXPECT_NEAR(m->body_mass[body], o.mass, 1e-12);
    const double slide = o.friction * o.mass * 9.81;
    // Mean distance of the footprint's points from its centre, by a 400 x 400 midpoint rule.
    double r = 0;
    for (int a = 0; a < 400; ++a)
      for (int b = 0; b < 400; ++b) r += std::hypot((a + 0.5) / 400 - 0.5, (b + 0.5) / 400 - 0.5) * o.size_x;
    r /= 400.0 * 400.0;
    for (const char* axis : {"_x", "_y", "_yaw"}) {
      const int joint = mj_name2id(m, mjOBJ_JOINT, ("obj" + std::to_string(i) + axis).c_str());
      ASSERT_GE(joint, 0);
      const bool hinge = std::string(axis) == "_yaw";
      EXPECT_EQ(m->jnt_type[joint], hinge ? mjJNT_HINGE : mjJNT_SLIDE);
      // Square objects: the integral above is exact for them (the example's are).
      squares += o.size_x == o.size_y && hinge;
      if (o.size_x == o.size_y) {
        EXPECT_NEAR(m->dof_frictionloss[m->jnt_dofadr[joint]], hinge ? slide * r : slide, hinge ? 1e-3 * slide * r : 1e-12)
            << o.id << axis;
      }
    }
  }
  EXPECT_GT(squares, 0);
  ASSERT_TRUE(scene.robot.initial_joints.has_value());
  const int key = mj_name2id(m, mjOBJ_KEY, "start");
  ASSERT_GE(key, 0);
  for (int j = 0; j < 7; ++j) {
    const int joint = mj_name2id(m, mjOBJ_JOINT, ("joint" + std::to_string(j + 1)).c_str());
    EXPECT_EQ(m->jnt_type[joint], mjJNT_HINGE);
    EXPECT_DOUBLE_EQ(m->dof_armature[m->jnt_dofadr[joint]], 5.0);
    EXPECT_DOUBLE_EQ(m->key_qpos[key * m->nq + m->jnt_qposadr[joint]], (*scene.robot.initial_joints)[j]);
  }
  // The keyframe's object entries are the world poses, as the planner's qpos holds them.
  const int x0 = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "obj0_x")];
  EXPECT_DOUBLE_EQ(m->key_qpos[key * m->nq + x0], scene.objects[0].pose.x);
  EXPECT_GE(mj_name2id(m, mjOBJ_GEOM, "obstacle1"), 0);

  // A bad scene writes nothing.
  const std::string bad = path("bad.yaml");
  write(bad, with("{id: b,", "{id: a,"));
  const std::string bad_xml = path("bad.xml");
  const Run failed = kdrrf("scene export '" + bad + "' -o '" + bad_xml + "'");
  EXPECT_EQ(failed.exit_code, 1);
  EXPECT_NE(failed.err.find(":8: objects[1].id: duplicate id 'a'"), std::string::npos) << failed.err;
  EXPECT_FALSE(fs::exists(bad_xml));
}

// The optional camera block, after kBase's 17 lines: `camera:` on line 18, its fields on 19 to 23.
TEST(SceneIoErrors, CameraBlock) {
  const std::string camera = kBase + "camera:\n  position: [1.3, 0.0, 1.0]\n  look_at: [0.55, 0.0, 0.0]\n  fovy: 43.1\n"
                                     "  width: 640\n  height: 480\n";
  EXPECT_NO_THROW(parseScene(camera, "t.yaml"));
  expectError(with("fovy: 43.1", "fovy: 200", camera), 21, "camera.fovy", "between 1 and 170 degrees");
  expectError(with("width: 640", "width: 8", camera), 22, "camera.width", "between 16 and 4096");
  expectError(with("height: 480", "height: 1.5", camera), 23, "camera.height", "whole number");
  expectError(with("[1.3, 0.0, 1.0]", "[1.3, 0.0, -0.2]", camera), 19, "camera.position[2]", "above the table top");
  expectError(with("[0.55, 0.0, 0.0]", "[1.3, 0.0, 1.0]", camera), 20, "camera.look_at", "1 mm away");
  expectError(with("[0.55, 0.0, 0.0]", "[0.55, 0.0]", camera), 20, "camera.look_at", "3 numbers");
  expectError(with("fovy: 43.1", "fovy: 43.1\n  fy: 600", camera), 22, "camera.fy", "not both");
  expectError(with("fovy: 43.1", "fy: -5", camera), 21, "camera.fy", "greater than 0");
  expectError(with("fovy: 43.1", "zoom: 2", camera), 21, "camera.zoom", "unknown key");
  expectError(with("  position: [1.3, 0.0, 1.0]\n", "", camera), 18, "camera.position", "missing required field");
}

}  // namespace
}  // namespace kdrrf
