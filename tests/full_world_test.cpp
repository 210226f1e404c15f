// The full-physics executor: free boxes under gravity, a torque-limited arm with a
// collision reflex, and the exports that open in the scene's start state.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "command_line.h"
#include "fixtures.h"
#include "kdrrf/execution/closed_loop.h"
#include "kdrrf/execution/full_executor.h"
#include "kdrrf/execution/recovery.h"
#include "kdrrf/execution/run_json.h"
#include "kdrrf/execution/simulated_run.h"
#include "kdrrf/model/mjcf_builder.h"
#include "kdrrf/model/scene_io.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/planners/termination.h"
#include "kdrrf/tasks/scene_generator.h"
#include "kdrrf/tasks/task_registry.h"
#include "kdrrf/world/kinematics.h"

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

// A level transit through a box stops once the box has moved past the tolerance, and the report
// says what moved it, as the simple executor's does: the steps in which the hand touched it, the
// last the stopping one, with the hand's geom pressing on it and the table under it.
TEST(FullExecutor, ATransitThatMovesABoxSaysWhatMovedIt) {
  const Scene scene = smallScene("sorting-goals", {cube("a", 0.5, 0.3)});
  World world(scene);
  MjDataPtr d = world.makeData();
  const panda::Joints from = testing::armAt(world, d.get(), {0.5, 0.2, 0.0});
  const panda::Joints to = testing::armAt(world, d.get(), {0.5, 0.4, 0.0});
  State start = world.initialState();
  start.setRobot(from);
  FullExecutor exec(scene, start, {}, {}, 1);
  exec.settle();
  ASSERT_EQ(exec.transitTolerance(), 0.002);
  const ExecutionReport r = exec.follow({from, to});
  EXPECT_TRUE(r.ok) << r.reason;
  ASSERT_EQ(r.displaced_object, 0) << r.reason;
  EXPECT_GT(r.max_displacement_m, 0.002);
  ASSERT_FALSE(r.displacing_steps.empty());
  EXPECT_LE(static_cast<int>(r.displacing_steps.size()), r.robot_object_contacts + 1);
  EXPECT_NEAR(r.displacing_steps.back().t_s, r.duration_s, 1e-12);
  bool pressed = false, on_table = false;
  double previous = 0;
  for (const ExecutionReport::ContactStep& k : r.displacing_steps) {
    EXPECT_GT(k.t_s, previous);
    previous = k.t_s;
    EXPECT_GT(k.tool_speed_mps, 0.0);
    EXPECT_LT(k.tool_speed_mps, 1.0);
    for (const ObjectContact& c : k.contacts) {
      EXPECT_GE(c.normal_force_n, 0.0) << c.with;
      EXPECT_NEAR(std::hypot(c.normal[0], c.normal[1], c.normal[2]), 1.0, 1e-9);
      if (c.with == kTableTopGeom) on_table = on_table || c.normal[2] < -0.99;  // from the box down
      else if (c.normal_force_n > 0.1) pressed = true;
    }
  }
  EXPECT_TRUE(pressed);
  EXPECT_TRUE(on_table);
  EXPECT_GT(r.displacing_steps.back().object_speed_mps, 0.0);
}

// Two transit paths the planner gave on the real suite (build e487232248, full executor), both at
// the table's far edge, where gravity takes most of joint 2's torque: a descent onto the pushing
// height (sorting, kdrrf-guided, seed 1, cycle 11), and a move that reaches joint 2's upper limit
// (sorting with goals, kdrrf, seed 1, cycle 48). Timed by velocity alone, the first ran into the
// reflex (joint 3 lagging 0.05 rad) 6 mm below the pushing height, the second carried joint 2
// past its limit. Within the acceleration limits both arrive.
TEST(FullExecutor, TransitsAtTheFarEdgeArriveWithinTheJointLimitsAndAboveTheTable) {
  const std::vector<std::vector<panda::Joints>> paths = {
      {
        {1.782081, -1.251490, -2.003534, -1.996373, -1.430873, 2.085398, -0.162407},
        {1.780192, -1.253385, -2.004174, -1.987359, -1.427972, 2.084188, -0.173690},
        {1.764558, -1.232205, -1.975949, -2.002001, -1.403533, 2.067556, -0.179395},
        {1.749052, -1.211886, -1.947023, -2.014764, -1.378613, 2.050510, -0.185614},
        {1.733724, -1.192428, -1.917475, -2.025637, -1.353308, 2.033008, -0.192287},
        {1.718635, -1.173826, -1.887395, -2.034605, -1.327717, 2.015015, -0.199360},
        {1.703852, -1.156075, -1.856879, -2.041650, -1.301939, 1.996498, -0.206776},
        {1.754717, -1.179137, -1.862105, -1.977306, -1.300140, 1.976603, -0.318751},
        {1.805671, -1.202210, -1.866591, -1.910632, -1.298620, 1.956779, -0.432644},
        {1.857009, -1.225298, -1.870388, -1.841318, -1.297353, 1.937023, -0.548512},
        {1.909071, -1.248423, -1.873544, -1.768960, -1.296305, 1.917313, -0.666464},
        {1.962248, -1.271629, -1.876108, -1.693038, -1.295439, 1.897617, -0.786655},
        {2.017018, -1.294985, -1.878129, -1.612868, -1.294707, 1.877881, -0.909316},
        {2.073988, -1.318599, -1.879658, -1.527520, -1.294052, 1.858018, -1.034777},
        {2.133976, -1.342638, -1.880753, -1.435678, -1.293396, 1.837899, -1.163526},
        {2.198164, -1.367371, -1.881480, -1.335373, -1.292632, 1.817312, -1.296314},
        {2.268412, -1.393258, -1.881923, -1.223420, -1.291594, 1.795895, -1.434377},
        {2.349046, -1.419182, -1.885532, -1.093580, -1.286456, 1.774661, -1.580621},
        {2.357023, -1.445946, -1.901644, -1.082763, -1.299404, 1.799075, -1.582250},
        {2.367284, -1.473807, -1.917463, -1.066934, -1.311741, 1.822846, -1.585643},
        {2.379957, -1.502905, -1.932766, -1.045789, -1.323275, 1.845974, -1.590990},
        {2.395310, -1.533431, -1.947305, -1.018785, -1.333778, 1.868430, -1.598587}
      },
      {
        {2.454566, -1.341233, -1.930439, -2.110826, -1.549989, 1.994285, 0.586083},
        {2.440239, -1.322738, -1.899938, -2.125232, -1.523107, 1.977580, 0.581306},
        {2.426152, -1.305144, -1.868707, -2.137758, -1.495757, 1.960501, 0.576073},
        {2.412371, -1.288438, -1.836839, -2.148389, -1.468038, 1.943004, 0.570439},
        {2.398968, -1.272607, -1.804435, -2.157104, -1.440048, 1.925053, 0.564458},
        {2.386021, -1.257627, -1.771605, -2.163882, -1.411889, 1.906616, 0.558179},
        {1.211571, 1.668838, -1.613676, -1.249266, 1.677353, 1.561257, -1.627623},
        {1.208657, 1.691949, -1.595158, -1.240948, 1.693292, 1.587067, -1.624353},
        {1.203694, 1.715094, -1.577171, -1.228487, 1.708931, 1.613135, -1.619803},
        {1.196560, 1.738356, -1.559908, -1.211729, 1.724125, 1.639508, -1.613905},
        {1.187113, 1.761800, -1.543526, -1.190540, 1.738823, 1.666313, -1.606632}
      }};
  for (size_t i = 0; i < paths.size(); ++i) {
    const std::vector<panda::Joints>& path = paths[i];
    const Scene scene = smallScene("sorting-goals", {cube("far", 0.25, -0.4)});
    World world(scene);
    State start = world.initialState();
    start.setRobot(path.front());
    FullExecutor exec(scene, start, {}, {}, 1);
    exec.settle();
    const ExecutionReport r = exec.follow(path);
    EXPECT_TRUE(r.ok) << "path " << i << ": " << r.reason;
    EXPECT_FALSE(r.reflex) << "path " << i << ": " << r.reason;
    EXPECT_EQ(r.reason, "") << "path " << i;
    double lowest = 1;
    for (const TrajectoryFrame& f : exec.trajectory()) {
      lowest = std::min(lowest, f.tcp[2]);
      for (int j = 0; j < panda::kDof; ++j) {
        EXPECT_GE(f.robot[j], panda::kJointLower[j]) << "path " << i << " joint " << j + 1 << " at " << f.time;
        EXPECT_LE(f.robot[j], panda::kJointUpper[j]) << "path " << i << " joint " << j + 1 << " at " << f.time;
      }
    }
    EXPECT_GT(lowest, scene.robot.push_height - 0.004) << "path " << i;
    // It ends at the path's end, or kReferenceLimitMargin inside a joint limit that the path reaches.
    const panda::Joints end = exec.trajectory().back().robot;
    for (int j = 0; j < panda::kDof; ++j) {
      const double target = std::clamp(path.back()[j], panda::kJointLower[j] + FullExecutor::kReferenceLimitMargin,
                                       panda::kJointUpper[j] - FullExecutor::kReferenceLimitMargin);
      EXPECT_NEAR(end[j], target, 0.003) << "path " << i << " joint " << j + 1;
    }
  }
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

// A relocating scene whose tool starts 8 cm in front of a wall, and the full executor after a push
// into the wall stopped the arm against it (the arm touches the wall, outside Q_valid).
struct ArmAgainstWall {
  Scene scene;
  std::unique_ptr<FullExecutor> exec;
  ExecutionReport push;
};
ArmAgainstWall armAgainstWall() {
  ObjectSpec target = cube("target", 0.45, -0.25);
  target.target = true;
  ArmAgainstWall a;
  a.scene = withToolAt(smallScene("relocating", {target}), {0.42, 0.05, 0.0});
  a.scene.task.params = {{"goal_x", 0.45}, {"goal_y", -0.1}, {"goal_radius", 0.05}};
  ObstacleSpec wall;
  wall.id = "wall";
  wall.pose = {0.51, 0.1, 0.0};
  wall.size_x = 0.02, wall.size_y = 0.2, wall.size_z = 0.1;
  a.scene.obstacles.push_back(wall);
  World world(a.scene);
  a.exec = std::make_unique<FullExecutor>(a.scene, world.initialState(), TransitionParams{}, ExecutorPerturbation{}, 1);
  a.push = a.exec->execute(std::vector<Twist2>(6, {0.1, 0.0, 0.0}), 0.2);
  a.exec->settle();
  return a;
}

// The sim suite's failure on the full executor (docs/experiments/2026-12-22-full-executor.md): a push stopped against an
// obstacle left the arm touching it, and the run ended "outside Q_valid". The arm leaves along a
// straight line that touches nothing new, the executor follows it, and the loop plans on.
TEST(FullExecutor, AnArmStoppedAgainstAnObstacleLeavesItAndTheLoopPlansOn) {
  ArmAgainstWall a = armAgainstWall();
  EXPECT_TRUE(a.push.ok) << a.push.reason;
  ASSERT_TRUE(a.push.aborted);
  EXPECT_NE(a.push.reason.find("static obstacle"), std::string::npos) << a.push.reason;
  World world(a.scene);
  MjDataPtr d = world.makeData();
  const State stopped = a.exec->observe();
  ASSERT_EQ(world.validity(stopped, d.get()), Validity::RobotObstacle);
  const auto task = makeTask(a.scene);
  for (const char* name : {"kdrrf", "dhrrt"}) {
    SCOPED_TRACE(name);
    ForestPlanner planner(world, *task, plannerParams(name, "relocating"), 3);
    const std::optional<JointPath> path = LeaveContact::pathOut(planner, stopped);
    ASSERT_TRUE(path.has_value());
    ASSERT_GE(path->size(), 2u);
    State end = stopped;
    end.setRobot(path->back());
    EXPECT_EQ(world.validity(end, d.get()), Validity::Valid);
    setArm(world, d.get(), stopped.robot());
    const Eigen::Vector3d from = tcpPose(world, d.get()).position;
    for (const panda::Joints& w : *path) {
      setArm(world, d.get(), w);
      const TcpPose p = tcpPose(world, d.get());
      EXPECT_LE((p.position - from).norm(), TransitParams{}.leave_distance + 1e-3);
      if (std::string(name) == "dhrrt") {
        EXPECT_NEAR(p.position.z(), a.scene.robot.push_height, 1e-3);  // on M
      }
    }
  }
  // The executor follows the way out, though it starts against the wall.
  ForestPlanner planner(world, *task, plannerParams("kdrrf", "relocating"), 3);
  const ExecutionReport out = a.exec->follow(*LeaveContact::pathOut(planner, stopped));
  EXPECT_TRUE(out.ok) << out.reason;
  EXPECT_FALSE(out.reflex) << out.reason;
  a.exec->settle();
  EXPECT_EQ(world.validity(*a.exec->groundTruth(), d.get()), Validity::Valid);

  // The closed loop does the same by itself, as a cycle of its own, then plans.
  ArmAgainstWall b = armAgainstWall();
  RunOptions options;
  options.budget_s = 20;
  options.clock = pollClock(1e-3);
  const RunResult r = runClosedLoop(planner, *task, *b.exec, options);
  ASSERT_GE(r.cycles.size(), 2u) << r.message;
  EXPECT_EQ(r.cycles[0].reason, "leave-contact");
  EXPECT_TRUE(r.cycles[0].transit);
  EXPECT_TRUE(r.cycles[1].planned);
  EXPECT_EQ(r.message.find("outside Q_valid"), std::string::npos) << r.message;
  EXPECT_NE(r.outcome, RunOutcome::ExecutionFailed) << r.message;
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
    // Planning phases and the executor's wall time are measured only (no outcome depends on them).
    j.erase("phases_s");
    j.erase("executor_wall_s");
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
