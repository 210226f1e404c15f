// The seeded scene generator: determinism, the paper's set-ups and overrides, option errors, and
// over 100 seeds per task that every scene is geometrically sound, valid at the start and not yet
// solved. The cheap start-state check is compared against a full World.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "kdrrf/tasks/planar_hull.h"
#include "kdrrf/tasks/scene_generator.h"
#include "kdrrf/tasks/task_registry.h"
#include "kdrrf/world/kinematics.h"
#include "kdrrf/world/world.h"

namespace kdrrf {
namespace {

const std::vector<std::string> kTypes = {"grasping", "relocating", "sorting", "sorting-goals"};

GeneratorOptions setup(const std::string& name, int num_objects = 0) {
  GeneratorOptions o;
  o.setup = name;
  o.num_objects = num_objects;
  return o;
}

// Sim options with counts and task parameters set.
GeneratorOptions with(int num_objects, int num_classes = 0, int num_obstacles = -1,
                      std::map<std::string, double> task_params = {}) {
  GeneratorOptions o;
  o.num_objects = num_objects;
  o.num_classes = num_classes;
  o.num_obstacles = num_obstacles;
  o.task_params = std::move(task_params);
  return o;
}

// The tool pose of a scene's start joints (the robot is the same in every generated scene).
Pose2 startTcp(const Scene& scene) {
  static World robot_only{Scene{}};
  static MjDataPtr d = robot_only.makeData();
  setArm(robot_only, d.get(), *scene.robot.initial_joints);
  const TcpPose p = tcpPose(robot_only, d.get());
  EXPECT_NEAR(p.position.z(), scene.robot.push_height, 2e-4);
  EXPECT_LT(p.tilt(), 2e-3);
  return {p.position.x(), p.position.y(), p.yaw()};
}

State startState(const Scene& s) {
  State q(static_cast<int>(s.objects.size()));
  q.setRobot(*s.robot.initial_joints);
  for (size_t i = 0; i < s.objects.size(); ++i) q.setObject(static_cast<int>(i), s.objects[i].pose);
  return q;
}

// What a full World says of the start state.
bool fullWorldValid(const Scene& s) {
  World world(s);
  MjDataPtr d = world.makeData();
  const State q = world.initialState();
  return world.validity(q, d.get()) == Validity::Valid && !world.robotInCollision(q, d.get());
}

TEST(SceneGenerator, SameSeedSameScene) {
  for (const std::string& type : kTypes)
    for (const char* name : {"sim", "real"})
      for (std::uint64_t seed : {0ull, 1ull, 987654321ull}) {
        const Scene a = generateScene(type, seed, setup(name));
        const Scene b = generateScene(type, seed, setup(name));
        EXPECT_EQ(a, b) << type << " " << name << " " << seed;
        EXPECT_NE(a.objects, generateScene(type, seed + 1, setup(name)).objects) << type;
      }
}

TEST(SceneGenerator, PaperSetups) {
  for (const std::string type : {"grasping", "relocating"}) {
    const Scene sim = generateScene(type, 3);
    EXPECT_EQ(sim.objects.size(), 36u);
    EXPECT_GE(sim.obstacles.size(), 3u);
    EXPECT_LE(sim.obstacles.size(), 4u);
    const Scene real = generateScene(type, 3, setup("real"));
    EXPECT_EQ(real.objects.size(), 20u);
    EXPECT_TRUE(real.obstacles.empty());
    for (const Scene* s : {&sim, &real}) {
      int targets = 0;
      for (const ObjectSpec& o : s->objects) targets += o.target;
      EXPECT_EQ(targets, 1);
      EXPECT_EQ(s->task.type, type);
      EXPECT_TRUE(s->goal_regions.empty());
    }
    if (type == "relocating") {
      EXPECT_EQ(sim.task.params.size(), 3u);
      EXPECT_EQ(sim.task.params.at("goal_radius"), 0.1);
    } else {
      EXPECT_TRUE(sim.task.params.empty());
    }
  }
  for (const std::string type : {"sorting", "sorting-goals"}) {
    for (const auto& [name, per_class] : {std::pair{"sim", 3}, std::pair{"real", 2}}) {
      const Scene s = generateScene(type, 3, setup(name));
      EXPECT_EQ(s.objects.size(), 3u * per_class);
      std::map<int, int> count;
      for (const ObjectSpec& o : s.objects) ++count[o.class_id];
      EXPECT_EQ(count, (std::map<int, int>{{0, per_class}, {1, per_class}, {2, per_class}}));
      EXPECT_TRUE(s.obstacles.empty());
      EXPECT_EQ(s.goal_regions.size(), type == "sorting-goals" ? 3u : 0u);
    }
  }
}

TEST(SceneGenerator, Overrides) {
  GeneratorOptions o;
  o.num_objects = 4;
  o.num_obstacles = 1;
  const Scene g = generateScene("grasping", 5, o);
  EXPECT_EQ(g.objects.size(), 4u);
  EXPECT_EQ(g.obstacles.size(), 1u);
  o.num_classes = 2;
  o.num_obstacles = 0;
  o.task_params = {{"eps_d", 0.08}};
  const Scene s = generateScene("sorting", 5, o);
  EXPECT_EQ(s.objects.size(), 4u);
  EXPECT_EQ(s.objects[0].class_id, 0);
  EXPECT_EQ(s.objects[1].class_id, 1);
  EXPECT_EQ(s.objects[2].class_id, 0);
  EXPECT_EQ(s.task.params, (std::map<std::string, double>{{"eps_d", 0.08}}));
  const Scene r = generateScene("relocating", 5, with(3, 0, -1, {{"goal_radius", 0.05}}));
  EXPECT_EQ(r.task.params.at("goal_radius"), 0.05);
  const Scene sg = generateScene("sorting-goals", 5, with(8, 4));
  EXPECT_EQ(sg.goal_regions.size(), 4u);
}

TEST(SceneGenerator, BadOptionsAreRejected) {
  const auto rejects = [](const std::string& type, GeneratorOptions o, const std::string& what) {
    try {
      generateScene(type, 1, o);
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << "no std::invalid_argument for " << type << " (" << what << ")";
  };
  rejects("juggling", {}, "task.type");
  rejects("grasping", setup("lab"), "setup");
  rejects("grasping", with(0, 2), "num_classes");
  rejects("grasping", with(100), "num_objects");
  rejects("sorting", with(0, 1), "num_classes");
  rejects("sorting", with(2, 3), "num_objects");
  rejects("sorting-goals", with(0, 5), "num_classes");
  rejects("grasping", with(0, 0, 9), "num_obstacles");
  rejects("relocating", with(0, 0, -1, {{"goal_x", 0.5}}), "task.goal_x");
  rejects("grasping", with(0, 0, -1, {{"eps_alpha", 5.0}}), "task.eps_alpha");
  rejects("sorting", with(0, 0, -1, {{"goal_radius", 0.1}}), "task.goal_radius");
}

// Geometric soundness of one generated scene, and its start: valid, unsolved.
void checkScene(const Scene& s) {
  SCOPED_TRACE(s.name);
  const TableSpec& t = s.table;
  const auto onTable = [&](const Point2& p) {
    return std::abs(p.x() - t.center_x) <= t.size_x / 2 && std::abs(p.y() - t.center_y) <= t.size_y / 2;
  };
  for (size_t i = 0; i < s.objects.size(); ++i) {
    const ObjectSpec& o = s.objects[i];
    for (double e : {o.size_x, o.size_y, o.size_z}) {
      EXPECT_GE(e, 0.045);
      EXPECT_LE(e, 0.055);
    }
    EXPECT_GT(o.pose.x, 0.3);
    const double r = std::hypot(o.pose.x, o.pose.y);
    EXPECT_GE(r, 0.3);
    EXPECT_LE(r, 0.75);
    for (const Point2& c : rectangleCorners(o.pose, o.size_x, o.size_y)) EXPECT_TRUE(onTable(c));
    for (size_t j = i + 1; j < s.objects.size(); ++j) {
      const ObjectSpec& p = s.objects[j];
      EXPECT_GT(rectangleDistance(o.pose, o.size_x, o.size_y, p.pose, p.size_x, p.size_y), 0.0) << i << " " << j;
    }
    for (const ObstacleSpec& b : s.obstacles)
      EXPECT_GT(rectangleDistance(o.pose, o.size_x, o.size_y, b.pose, b.size_x, b.size_y), 0.0) << i << " " << b.id;
  }
  std::set<std::string> ids;
  for (const ObjectSpec& o : s.objects) ids.insert(o.id);
  EXPECT_EQ(ids.size(), s.objects.size());

  if (s.task.type == "relocating") {
    const ObjectSpec* target = nullptr;
    for (const ObjectSpec& o : s.objects)
      if (o.target) target = &o;
    ASSERT_NE(target, nullptr);
    const Point2 g(s.task.params.at("goal_x"), s.task.params.at("goal_y"));
    EXPECT_GE((g - Point2(target->pose.x, target->pose.y)).norm(), 0.2);
    EXPECT_TRUE(onTable(g));
  }
  if (s.task.type == "sorting-goals") {
    for (size_t a = 0; a < s.goal_regions.size(); ++a) {
      const GoalRegion& g = s.goal_regions[a];
      for (size_t b = a + 1; b < s.goal_regions.size(); ++b) {
        const GoalRegion& h = s.goal_regions[b];
        EXPECT_GT(rectangleDistance({g.center_x, g.center_y, 0}, g.size_x, g.size_y, {h.center_x, h.center_y, 0},
                                    h.size_x, h.size_y),
                  0.05);
      }
      for (const ObjectSpec& o : s.objects) {
        if (o.class_id != g.class_id) continue;
        EXPECT_FALSE(std::abs(o.pose.x - g.center_x) <= g.size_x / 2 &&
                     std::abs(o.pose.y - g.center_y) <= g.size_y / 2);
      }
    }
  }

  ASSERT_TRUE(s.robot.initial_joints.has_value());
  const Pose2 tcp = startTcp(s);
  EXPECT_NEAR(tcp.x, 0.35, 2e-4);
  EXPECT_NEAR(tcp.y, 0.0, 2e-4);
  EXPECT_NEAR(tcp.yaw, kPi / 2, 2e-3);
  EXPECT_FALSE(makeTask(s)->goal(startState(s), tcp));
  EXPECT_TRUE(startStateIsValid(s));
}

class EverySeed : public ::testing::TestWithParam<std::string> {};

TEST_P(EverySeed, SimScenesAreSoundValidAndUnsolved) {
  for (std::uint64_t seed = 0; seed < 100; ++seed) checkScene(generateScene(GetParam(), seed));
}

TEST_P(EverySeed, RealAndSmallScenesAreSoundValidAndUnsolved) {
  for (std::uint64_t seed = 0; seed < 25; ++seed) {
    checkScene(generateScene(GetParam(), seed, setup("real")));
    checkScene(generateScene(GetParam(), 1000 + seed, setup("sim", 4)));
  }
}

INSTANTIATE_TEST_SUITE_P(Tasks, EverySeed, ::testing::ValuesIn(kTypes), [](const auto& info) {
  std::string name = info.param;
  for (char& c : name)
    if (c == '-') c = '_';
  return name;
});

// The cheap start check agrees with a full World, on generated scenes and on broken ones.
TEST(StartStateIsValid, AgreesWithAFullWorld) {
  // Full worlds of 36 objects take a second each: two such scenes, more small ones.
  for (const std::string& type : kTypes) {
    const Scene s = generateScene(type, 42);
    EXPECT_TRUE(fullWorldValid(s)) << type;
    EXPECT_TRUE(startStateIsValid(s)) << type;
  }
  Scene s = generateScene("sorting", 7);
  ASSERT_TRUE(fullWorldValid(s));
  // An object across the fingers (tool y runs along world x: a finger spans x in [0.39, 0.412]).
  Scene touching = s;
  touching.objects[0].pose = {0.4, 0.0, 0.0};
  EXPECT_FALSE(fullWorldValid(touching));
  EXPECT_FALSE(startStateIsValid(touching));
  // An object between the open fingers, under the palm: no contact.
  Scene between = s;
  between.objects[0].pose = {0.35, 0.0, 0.0};
  EXPECT_TRUE(fullWorldValid(between));
  EXPECT_TRUE(startStateIsValid(between));
  // An obstacle at the hand.
  Scene obstacle = s;
  obstacle.obstacles.push_back({"wall", 0.05, 0.05, 0.1, {0.4, 0.0, 0.0}});
  EXPECT_FALSE(fullWorldValid(obstacle));
  EXPECT_FALSE(startStateIsValid(obstacle));
  // An object off the table.
  Scene off = s;
  off.objects[0].pose = {0.5, 0.7, 0.0};
  EXPECT_FALSE(fullWorldValid(off));
  EXPECT_FALSE(startStateIsValid(off));
  // A start configuration that drives the hand into the table.
  Scene low = s;
  (*low.robot.initial_joints)[1] += 0.3;
  EXPECT_FALSE(fullWorldValid(low));
  EXPECT_FALSE(startStateIsValid(low));
  Scene none = s;
  none.robot.initial_joints.reset();
  EXPECT_THROW(startStateIsValid(none), std::invalid_argument);
}

}  // namespace
}  // namespace kdrrf
