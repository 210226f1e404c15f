// The full-physics executor (issue #13): free boxes under gravity, a torque-limited arm with a
// collision reflex, and the exports that open in the scene's start state.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "command_line.h"
#include "fixtures.h"
#include "kdrrf/execution/full_executor.h"
#include "kdrrf/execution/run_json.h"
#include "kdrrf/execution/simulated_run.h"
#include "kdrrf/model/mjcf_builder.h"
#include "kdrrf/model/scene_io.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/planners/termination.h"
#include "kdrrf/tasks/scene_generator.h"

namespace kdrrf {
namespace {

using testing::cube;
using testing::smallScene;

// The scene with the arm's start joints re-solved so that the tool starts at `tool` on M.
Scene withToolAt(Scene s, const Pose2& tool) {
  World world(s);
  MjDataPtr d = world.makeData();
  s.robot.initial_joints = testing::armAt(world, d.get(), tool);
  return s;
}

// Pushes along +x from the start pose: 0.6 s at 0.2 m/s then 0.2 s at 0.1 m/s.
const std::vector<Twist2> kPush = {{0.2, 0.0, 0.0}, {0.2, 0.0, 0.0}, {0.2, 0.0, 0.0}, {0.1, 0.0, 0.0}};

TEST(FullWorld, BoxesRestAndTheArmHoldsItsPose) {
  const Scene scene = smallScene("sorting-goals", {cube("a", 0.5, 0.1), cube("b", 0.7, -0.2)});
  World world(scene);
  FullExecutor exec(scene, world.initialState(), {}, {}, 1);
  const State start = exec.observe();
  exec.settle();
  exec.execute({}, 0.2);  // nothing to execute: the record only
  // Two seconds of holding: the boxes settle onto the table and stay (no creep along the
  // friction cone), the arm's servo holds its joints against gravity.
  for (int k = 0; k < 10; ++k) exec.execute({{0.0, 0.0, 0.0}}, 0.2);
  const State end = *exec.groundTruth();
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(std::hypot(end.object(i).x - start.object(i).x, end.object(i).y - start.object(i).y), 1e-4) << i;
    EXPECT_NEAR(exec.world().objectPose(exec.data(), i)[2], 0.025, 1e-3) << i;  // resting on the table top
  }
  // The tool stays where it is on M (the null-space pull turns the joints, as in the planner's Gamma).
  const TrajectoryFrame& first = exec.trajectory().front();
  const TrajectoryFrame& last = exec.trajectory().back();
  EXPECT_LT(std::hypot(last.tcp[0] - first.tcp[0], last.tcp[1] - first.tcp[1]), 1e-3);
  EXPECT_NEAR(last.tcp[2], scene.robot.push_height, 1e-3);
  EXPECT_EQ(exec.lost(), "");
  EXPECT_EQ(std::string(exec.kind()), "full");
  ASSERT_FALSE(exec.trajectory().empty());
  EXPECT_EQ(exec.trajectory().back().objects_3d.size(), 2u);
}

// Twenty boxes of the real set-up, perturbed as the real suite perturbs them, at rest under a
// holding arm for 0.6 s: none moves or tilts. With the table top as a box, MuJoCo 2.2.2's box-box
// collider gave this scene's object 0 contacts 0.47-0.82 m deep and threw it up at 3 m/s within
// the first step (the comment in model/mjcf_builder.cpp).
TEST(FullWorld, PerturbedBoxesRestOnTheTableTop) {
  GeneratorOptions real;
  real.setup = "real";
  const Scene scene = generateScene("relocating", 1, real);
  ExecutorPerturbation p;
  p.friction_spread = 0.3, p.mass_spread = 0.3, p.size_spread = 0.05;
  World world(scene);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    FullExecutor exec(scene, world.initialState(), {}, p, seed);
    const State start = *exec.groundTruth();
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(exec.execute({{0.0, 0.0, 0.0}}, 0.2).ok);
    const State end = *exec.groundTruth();
    for (int i = 0; i < world.numObjects(); ++i) {
      EXPECT_LT(std::hypot(end.object(i).x - start.object(i).x, end.object(i).y - start.object(i).y), 2e-4)
          << "seed " << seed << " object " << i;
      EXPECT_LT(exec.world().objectTilt(exec.data(), i), 0.01) << "seed " << seed << " object " << i;
    }
    EXPECT_EQ(exec.lost(), "") << "seed " << seed;
  }
}

TEST(FullWorld, ATiltIsATipOnlyOnceItLasts) {
  TipWatch watch(2);
  EXPECT_EQ(watch.update({0}, 0.00), -1);
  EXPECT_EQ(watch.update({0, 1}, 0.20), -1);
  EXPECT_EQ(watch.update({1}, 0.21), -1);  // object 0 rocked back: its clock restarts
  EXPECT_EQ(watch.update({0, 1}, 0.44), -1);
  EXPECT_EQ(watch.update({0, 1}, 0.45), 1);  // object 1 has been tilted since 0.20
  EXPECT_EQ(watch.update({0}, 0.50), -1);
  EXPECT_EQ(watch.update({0}, 0.69), 0);   // since 0.44
}

// A 5 cm cube released on one edge: tilted 40 deg (its centre of mass inside the edge) it falls back
// flat and is not lost, although it spends some time past kTipAngle; tilted 55 deg it falls over.
TEST(FullWorld, ABoxRockingBackIsNotTippedOneFallingOverIs) {
  const Scene scene = smallScene("relocating", {cube("rock", 0.75, 0.35)});
  FullWorld world(scene);
  World planner(scene);
  for (const double tilt : {40.0, 55.0}) {
    MjDataPtr d = world.makeData();
    world.loadState(planner.initialState(), d.get());
    const mjModel* m = world.model();
    const double th = tilt * kPi / 180, a = 0.05;
    mjtNum* q = d->qpos + world.objectQpos(0);
    q[2] = a / 2 * (std::cos(th) + std::sin(th)) + 1e-4;  // its lowest edge just above the table
    q[3] = std::cos(th / 2), q[4] = std::sin(th / 2), q[5] = 0, q[6] = 0;
    TipWatch watch(1);
    int tipped = -1;
    double max_tilt = 0, time = 0;
    for (int k = 0; k < 750 && tipped < 0; ++k) {  // 1.5 s
      mj_step1(m, d.get());
      for (int j = 0; j < panda::kDof; ++j) d->ctrl[j] = d->qfrc_bias[world.armDofs()[j]];  // the arm holds
      mj_step2(m, d.get());
      time += m->opt.timestep;
      const FullStepCheck c = world.checkStep(d.get());
      max_tilt = std::max(max_tilt, world.objectTilt(d.get(), 0));
      tipped = watch.update(c.tilted, time);
    }
    if (tilt < 45) {
      EXPECT_GT(max_tilt, FullWorld::kTipAngle);  // it was past the angle ...
      EXPECT_EQ(tipped, -1);                      // ... but not for long
      EXPECT_LT(world.objectTilt(d.get(), 0), 0.05);
    } else {
      EXPECT_EQ(tipped, 0) << "max tilt " << max_tilt;
    }
  }
}

// With every perturbation off, the planar push moves the box as the planner's model predicts, to
// within the tolerance below (measured: see docs/run-format.md, "Full-physics executor").
TEST(FullExecutor, UnperturbedPushReproducesThePlannersDisplacement) {
  const Scene scene = smallScene("sorting-goals", {cube("a", 0.45, 0.0), cube("b", 0.7, 0.3)});
  World world(scene);
  SimulatedExecutor simple(scene, world.initialState(), {}, {}, 1);
  FullExecutor full(scene, world.initialState(), {}, {}, 1);
  ASSERT_TRUE(simple.execute(kPush, 0.2).ok);
  const ExecutionReport r = full.execute(kPush, 0.2);
  ASSERT_TRUE(r.ok) << r.reason;
  ASSERT_FALSE(r.aborted) << r.reason;
  simple.settle(), full.settle();
  const Pose2 s = simple.trueState().object(0), f = full.groundTruth()->object(0);
  const double moved = s.x - 0.45;
  EXPECT_GT(moved, 0.05);  // the push reached the box and carried it
  RecordProperty("simple_dx_mm", std::to_string(1000 * moved));
  RecordProperty("full_dx_mm", std::to_string(1000 * (f.x - 0.45)));
  std::printf("push displacement: simple %.2f mm, full %.2f mm, y %.2f / %.2f mm, yaw %.4f / %.4f rad\n",
              1000 * moved, 1000 * (f.x - 0.45), 1000 * s.y, 1000 * f.y, s.yaw, f.yaw);
  EXPECT_NEAR(f.x, s.x, 0.1 * moved);  // within 10 % of the displacement
  EXPECT_NEAR(f.y, s.y, 0.005);
  EXPECT_NEAR(wrapAngle(f.yaw - s.yaw), 0.0, 0.1);
  // The untouched box stays put.
  EXPECT_NEAR(full.groundTruth()->object(1).x, 0.7, 1e-4);
}

// A natural transit (lift 8 cm, move across, descend) ends at the pushing height without touching
// the table: the servo follows each segment from rest to rest. Run at a constant joint speed, the
// descent stopped at 0.6 m/s, and the servo's response to that velocity step carried the tool
// about 9 mm on, onto the table top (real set-up, grasping, scene seeds 2, 3 and 5). Rest to rest
// it dips 3.2 mm below M at the end of the descent and returns.
TEST(FullExecutor, ATransitDescendsOntoThePushingHeightWithoutTouchingTheTable) {
  const Scene scene = smallScene("sorting-goals", {cube("a", 0.75, -0.3)});
  World world(scene);
  MjDataPtr d = world.makeData();
  const double h = scene.robot.push_height, lift = 0.08;
  const panda::Joints start = *scene.robot.initial_joints;
  Rng rng(3);
  const auto up = solvePlanarIk(world, d.get(), {0.33, 0.0, kPi / 2}, h + lift, start, rng);
  const auto across = solvePlanarIk(world, d.get(), {0.55, 0.2, 1.0}, h + lift, *up, rng);
  const auto down = solvePlanarIk(world, d.get(), {0.55, 0.2, 1.0}, h, *across, rng);
  ASSERT_TRUE(up && across && down);
  FullExecutor exec(scene, world.initialState(), {}, {}, 1);
  exec.settle();
  const ExecutionReport r = exec.follow({start, *up, *across, *down});
  EXPECT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.reason, "");
  double lowest = 1;
  for (const TrajectoryFrame& f : exec.trajectory()) lowest = std::min(lowest, f.tcp[2]);
  EXPECT_GT(lowest, h - 0.004);  // 3.2 mm below at the end of the descent, then back (0.1 mm above the table before)
  const TrajectoryFrame& last = exec.trajectory().back();
  EXPECT_NEAR(last.tcp[0], 0.55, 0.002);
  EXPECT_NEAR(last.tcp[1], 0.2, 0.002);
  EXPECT_NEAR(last.tcp[2], h, 0.002);
}

TEST(FullExecutor, ABoxPushedOffTheTableEdgeFallsAndIsNamed) {
  // The table's side edge is y = 0.5: the box starts 10 cm from it and the tool pushes 0.2 m on.
  const Scene scene = withToolAt(smallScene("sorting-goals", {cube("edge", 0.5, 0.4), cube("b", 0.5, -0.2)}),
                                 {0.5, 0.32, 0.0});  // yaw 0: the fingers one behind the other along y
  World world(scene);
  FullExecutor exec(scene, world.initialState(), {}, {}, 1);
  const ExecutionReport r = exec.execute(std::vector<Twist2>(5, {0.0, 0.2, 0.0}), 0.2);
  EXPECT_FALSE(r.ok);  // the run ends here, saying which object
  EXPECT_NE(r.reason.find("object 0 'edge' left the table"), std::string::npos) << r.reason;
  EXPECT_EQ(exec.lost(), r.reason);
  exec.settle();
  EXPECT_LT(exec.world().objectPose(exec.data(), 0)[2], 0.025 - FullWorld::kFallDepth);  // it fell
}

TEST(FullExecutor, APushIntoAStaticObstacleTripsTheReflex) {
  // The box sits 1 cm in front of a wall; the push jams it there.
  Scene scene = smallScene("sorting-goals", {cube("a", 0.45, 0.0)});
  ObstacleSpec wall;
  wall.id = "wall";
  wall.pose = {0.51, 0.0, 0.0};
  wall.size_x = 0.02, wall.size_y = 0.3, wall.size_z = 0.1;
  scene.obstacles.push_back(wall);
  World world(scene);
  FullExecutor exec(scene, world.initialState(), {}, {}, 1);
  const ExecutionReport r = exec.execute(std::vector<Twist2>(6, {0.1, 0.0, 0.0}), 0.2);
  EXPECT_TRUE(r.ok) << r.reason;  // the run goes on: the loop replans
  EXPECT_TRUE(r.aborted);
  EXPECT_TRUE(r.reflex) << r.reason;
  EXPECT_NE(r.reason.find("collision reflex"), std::string::npos) << r.reason;
  EXPECT_LT(r.executed_controls, 6);
  // The box was not squeezed through the wall: it stays in front of it.
  EXPECT_LT(exec.groundTruth()->object(0).x, 0.5 - 0.025 + 0.003);
}

TEST(FullExecutor, SameSeedSameRunFile) {
  const Scene scene = testing::relocatingScene();
  SimulatedRunSpec spec;
  spec.executor = ExecutorKind::Full;
  spec.perturbation.friction_spread = 0.2;
  spec.perturbation.mass_spread = 0.2;
  spec.perturbation.position_noise = 0.002;
  spec.planner_seed = 3, spec.executor_seed = 4;
  spec.run.budget_s = 10;
  const auto run = [&] {
    SimulatedRunSpec s = spec;
    s.run.clock = pollClock(2e-3);  // a budget in polls: the same cut on any machine
    nlohmann::json j = toJson(runSimulated(scene, plannerParams("kdrrf", "relocating"), s));
    // Planning phases are wall time, measured only (no outcome depends on them).
    j.erase("phases_s");
    for (nlohmann::json& c : j["cycles"]) c["forest"].erase("phases_s");
    return j;
  };
  const nlohmann::json a = run(), b = run();
  EXPECT_EQ(a.at("executor"), "full");
  EXPECT_GT(a.at("trajectory").size(), 2u);
  EXPECT_TRUE(a.at("trajectory")[0].contains("objects_3d"));
  EXPECT_EQ(a.dump(), b.dump());
}

// What a user sees on opening an export (keyframe 0 if there is one, else qpos0, then mj_forward):
// every object at its scene pose, resting on the table, and the arm at the scene's start joints.
TEST(SceneExport, BothModelsOpenInTheScenesStartState) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "full_world_export";
  std::filesystem::create_directories(dir);
  const std::string example = std::string(KDRRF_SOURCE_DIR) + "/scenes/example-relocating.yaml";
  const Scene scene = loadScene(example);
  ASSERT_TRUE(scene.robot.initial_joints);
  for (const std::string model : {"planner", "full"}) {
    const std::string xml = (dir / (model + ".xml")).string();
    const testing::CommandResult r =
        testing::kdrrf("scene export '" + example + "' --model " + model + " -o '" + xml + "'", dir.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const MjModelPtr m = loadModelFromXml(testing::readText(xml), xml);
    MjDataPtr d(mj_makeData(m.get()));
    if (m->nkey > 0) mj_resetDataKeyframe(m.get(), d.get(), 0);
    mj_forward(m.get(), d.get());
    for (size_t i = 0; i < scene.objects.size(); ++i) {
      const ObjectSpec& o = scene.objects[i];
      const int body = mj_name2id(m.get(), mjOBJ_BODY, objectBodyName(static_cast<int>(i)).c_str());
      ASSERT_GE(body, 0);
      const mjtNum* p = d->xpos + 3 * body;
      const mjtNum* R = d->xmat + 9 * body;
      EXPECT_NEAR(p[0], o.pose.x, 1e-9) << model << " " << o.id;
      EXPECT_NEAR(p[1], o.pose.y, 1e-9) << model << " " << o.id;
      EXPECT_NEAR(p[2], o.size_z / 2, 2e-4) << model << " " << o.id;  // on the table (planner: 0.1 mm above)
      EXPECT_NEAR(wrapAngle(std::atan2(R[3], R[0]) - o.pose.yaw), 0.0, 1e-9) << model << " " << o.id;
      EXPECT_NEAR(R[8], 1.0, 1e-12) << model << " " << o.id;  // upright
    }
    for (int j = 0; j < 7; ++j) {
      const int joint = mj_name2id(m.get(), mjOBJ_JOINT, ("joint" + std::to_string(j + 1)).c_str());
      EXPECT_NEAR(d->qpos[m->jnt_qposadr[joint]], (*scene.robot.initial_joints)[j], 1e-12) << model << " joint " << j;
    }
    // No contact or constraint buffer overflows on the first steps.
    for (int k = 0; k < 10; ++k) mj_step(m.get(), d.get());
    EXPECT_EQ(simulationProblem(d.get()), "") << model;
    if (model == "full") {
      EXPECT_NEAR(m->opt.gravity[2], -9.81, 1e-12);
      EXPECT_LE(m->opt.timestep, 0.002);
      EXPECT_EQ(m->nu, 7);
      EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[1], 87.0);
      EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * 6 + 1], 12.0);
    }
  }
}

}  // namespace
}  // namespace kdrrf
