#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include <gtest/gtest.h>

#include "fixtures.h"
#include "forwarding_executor.h"
#include "kdrrf/execution/closed_loop.h"
#include "kdrrf/execution/simulated_executor.h"
#include "kdrrf/model/footprint.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/scene_generator.h"
#include "kdrrf/tasks/task_registry.h"

namespace kdrrf {
namespace {

using testing::cube;
using testing::smallScene;

Scene pushScene() { return smallScene("sorting-goals", {cube("a", 0.45, 0.0), cube("b", 0.7, 0.3)}); }

// The twists that push cube a from the start pose (tool at (0.33, 0), fingers along x).
const std::vector<Twist2> kPush = {{0.2, 0.0, 0.0}, {0.2, 0.0, 0.0}, {0.2, 0.0, 0.0}, {0.1, 0.0, 0.0}};

TEST(SimulatedExecutor, UnperturbedMatchesThePlannersModel) {
  const Scene scene = pushScene();
  World world(scene);
  MjDataPtr d = world.makeData();
  TransitionFunction gamma(world);
  State q = world.initialState();
  for (const Twist2& v : kPush) q = gamma(d.get(), q, v, 0.2).state;
  SimulatedExecutor exec(scene, world.initialState(), {}, {}, 1);
  ASSERT_TRUE(exec.execute(kPush, 0.2).ok);
  EXPECT_EQ(exec.observe(), q);
  EXPECT_GT(q.object(0).x, 0.46);  // the push reached the cube
}

TEST(SimulatedExecutor, ObservationNoiseIsSeededAndSized) {
  const Scene scene = pushScene();
  World world(scene);
  ExecutorPerturbation noise;
  noise.position_noise = 0.003;
  noise.yaw_noise = 0.02;
  SimulatedExecutor a(scene, world.initialState(), {}, noise, 5), b(scene, world.initialState(), {}, noise, 5);
  double sum_sq = 0;
  int n = 0;
  for (int k = 0; k < 200; ++k) {
    const State oa = a.observe(), ob = b.observe();
    EXPECT_EQ(oa, ob);  // same seed, same noise
    const Pose2 truth = a.trueState().object(0), seen = oa.object(0);
    sum_sq += (seen.x - truth.x) * (seen.x - truth.x) + (seen.y - truth.y) * (seen.y - truth.y);
    n += 2;
    EXPECT_EQ(oa.robot(), a.trueState().robot());  // proprioception is exact
  }
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.003, 0.0006);
}

TEST(SimulatedExecutor, PhysicsMismatchChangesTheOutcome) {
  const Scene scene = pushScene();
  World world(scene);
  ExecutorPerturbation mismatch;
  mismatch.friction_spread = 0.5;
  mismatch.mass_spread = 0.5;
  mismatch.size_spread = 0.1;
  SimulatedExecutor exact(scene, world.initialState(), {}, {}, 1);
  SimulatedExecutor perturbed(scene, world.initialState(), {}, mismatch, 1);
  ASSERT_TRUE(exact.execute(kPush, 0.2).ok);
  ASSERT_TRUE(perturbed.execute(kPush, 0.2).ok);
  EXPECT_NE(exact.trueState().object(0), perturbed.trueState().object(0));
  const ObjectSpec& o = perturbed.world().scene().objects[0];
  EXPECT_NE(o.size_x, scene.objects[0].size_x);
  EXPECT_NEAR(o.size_x, scene.objects[0].size_x, 0.1 * scene.objects[0].size_x + 1e-12);
}

// A packed row (edge to edge, the last one against an obstacle) and one free cube: over many seeds
// no perturbed box overlaps a neighbour or the obstacle at its start pose, the free cube keeps its
// drawn size, a packed box never grows more than drawn and never shrinks less than drawn.
TEST(SimulatedExecutor, PerturbedBoxesDoNotOverlapAtTheStart) {
  Scene scene = smallScene("relocating", {cube("a", 0.5, -0.1), cube("b", 0.5, -0.05), cube("c", 0.5, 0.0),
                                          cube("free", 0.7, 0.3)});
  ObstacleSpec wall;
  wall.id = "wall";
  wall.pose = {0.5, 0.05, 0.0};
  scene.obstacles.push_back(wall);
  ExecutorPerturbation p;
  p.size_spread = 0.05;
  int grew_free = 0, held_back = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    Rng rng(seed), draws(seed);
    const Scene s = perturbScene(scene, p, rng);
    for (size_t i = 0; i < s.objects.size(); ++i) {
      const double drawn = uniform(draws, 0.95, 1.05), got = s.objects[i].size_x / scene.objects[i].size_x;
      EXPECT_NEAR(s.objects[i].size_y / scene.objects[i].size_y, got, 1e-12);
      EXPECT_NEAR(s.objects[i].size_z / scene.objects[i].size_z, got, 1e-12);
      if (s.objects[i].id == "free" || drawn <= 1.0) {
        EXPECT_DOUBLE_EQ(got, drawn) << "seed " << seed << " object " << i;
        grew_free += s.objects[i].id == "free" && drawn > 1.0;
      } else {
        EXPECT_LE(got, drawn + 1e-12);
        EXPECT_GE(got, 1.0);
        held_back += got < drawn;
      }
      for (size_t j = i + 1; j < s.objects.size(); ++j)
        EXPECT_FALSE(overlaps(footprint(s.objects[i]), footprint(s.objects[j])))
            << "seed " << seed << ": " << s.objects[i].id << " overlaps " << s.objects[j].id;
      EXPECT_FALSE(overlaps(footprint(s.objects[i]), footprint(wall))) << "seed " << seed << ": " << s.objects[i].id;
    }
  }
  EXPECT_GT(grew_free, 50);   // the free cube grows as drawn about half the time
  EXPECT_GT(held_back, 100);  // packed boxes that drew growth were held back
}

// Kicks every 0.2 s: against the same execution without them, nothing moves undisturbed, and the
// disturbed objects start moving just after each multiple of the period, at the kick's speed
// (0.4 m/s; frames every physics step of 8 ms).
TEST(SimulatedExecutor, DisturbancesKickObjects) {
  const Scene scene = pushScene();
  World world(scene);
  const double dt = world.model()->opt.timestep;
  ExecutorPerturbation kicks;
  kicks.disturbance_period = 0.2;
  const std::vector<Twist2> away = {{0.0, 0.05, 0.0}, {0.0, 0.05, 0.0}, {0.0, 0.05, 0.0}};
  SimulatedExecutor calm(scene, world.initialState(), {}, {}, 3, dt);
  SimulatedExecutor kicked(scene, world.initialState(), {}, kicks, 3, dt);
  // The tool moves away from the cubes: only disturbances can move them.
  ASSERT_TRUE(calm.execute(away, 0.2).ok);
  ASSERT_TRUE(kicked.execute(away, 0.2).ok);
  for (int i = 0; i < world.numObjects(); ++i) EXPECT_EQ(calm.trueState().object(i), world.initialState().object(i));

  // A kick: an object whose speed between two frames jumps to about 0.4 m/s.
  const auto& f = kicked.trajectory();
  std::vector<double> kick_times;
  for (size_t k = 2; k < f.size(); ++k)
    for (int i = 0; i < world.numObjects(); ++i) {
      const auto speed = [&](size_t j) {
        return std::hypot(f[j].objects[i].x - f[j - 1].objects[i].x, f[j].objects[i].y - f[j - 1].objects[i].y) /
               (f[j].time - f[j - 1].time);
      };
      if (speed(k) > 0.3 && speed(k - 1) < 0.3) {
        kick_times.push_back(f[k - 1].time);
        EXPECT_NEAR(speed(k), kicks.disturbance_speed, 0.05) << "t = " << f[k].time;
      }
    }
  ASSERT_GE(kick_times.size(), 2u);  // at 0.2 and 0.4 s (0.6 s is the end of the execution)
  for (size_t k = 0; k < kick_times.size(); ++k)
    EXPECT_NEAR(kick_times[k], 0.2 * static_cast<double>(k + 1), dt + 1e-9) << "kick " << k;
}

TEST(SimulatedExecutor, RecordsTheTrajectoryByPhase) {
  const Scene scene = pushScene();
  World world(scene);
  SimulatedExecutor exec(scene, world.initialState(), {}, {}, 1);
  ASSERT_TRUE(exec.execute(kPush, 0.2).ok);
  const auto& frames = exec.trajectory();
  ASSERT_GE(frames.size(), 10u);
  EXPECT_EQ(frames.front().phase, TrajectoryFrame::Phase::Start);
  EXPECT_EQ(frames.back().phase, TrajectoryFrame::Phase::Rearrange);
  EXPECT_NEAR(frames.back().time, 0.8, 1e-9);
  for (size_t k = 1; k < frames.size(); ++k) EXPECT_GE(frames[k].time, frames[k - 1].time);
}

}  // namespace
}  // namespace kdrrf

namespace kdrrf {
namespace {

// A control that would run the arm into a static obstacle is refused: the world returns to where
// the control started, the rest of the segment is dropped, and the run can replan.
TEST(SimulatedExecutor, RefusesAControlThatLeavesQValid) {
  Scene scene = testing::smallScene("sorting-goals", {testing::cube("a", 0.7, 0.3)});
  ObstacleSpec wall;
  wall.id = "wall";
  wall.size_x = 0.04, wall.size_y = 0.3, wall.size_z = 0.15;
  wall.pose = {0.45, 0.0, 0.0};
  scene.obstacles.push_back(wall);
  World world(scene);
  SimulatedExecutor exec(scene, world.initialState(), {}, {}, 1);
  const std::vector<Twist2> into_wall = {{0.0, 0.05, 0.0}, {0.2, 0.0, 0.0}, {0.2, 0.0, 0.0}, {0.0, 0.1, 0.0}};
  const ExecutionReport r = exec.execute(into_wall, 0.4);
  EXPECT_TRUE(r.ok);
  EXPECT_TRUE(r.aborted);
  EXPECT_LT(r.executed_controls, 4);
  EXPECT_NE(r.reason.find("static obstacle"), std::string::npos) << r.reason;
  // The state after the refused control is the state before it: valid, at rest in front of the wall.
  MjDataPtr d = world.makeData();
  EXPECT_EQ(world.validity(exec.trueState(), d.get()), Validity::Valid);
  EXPECT_NEAR(exec.time(), 0.4 * r.executed_controls, 1e-9);
}

// A transit from the tool at (0.5, 0.36) to (0.5, 0.56) through a cube at (0.5, 0.44), 6 cm from
// the table's edge.
struct SweepOffTheTable {
  Scene scene = testing::smallScene("sorting-goals", {testing::cube("a", 0.5, 0.44)});
  World world{scene};
  MjDataPtr d = world.makeData();
  panda::Joints from = testing::armAt(world, d.get(), {0.5, 0.36, 0.0});
  panda::Joints to = testing::armAt(world, d.get(), {0.5, 0.56, 0.0});
  State start() const {
    State q = world.initialState();
    q.setRobot(from);
    return q;
  }
};

// Without a displacement tolerance, a transit that sweeps an object off the table fails the
// execution (the object is gone; a planner would only ever fail from there) at the step where it
// happens, and says which object: it does not go on to the path's end, and it does not hand back
// an observed state outside Q_valid for the next cycle to plan from.
TEST(SimulatedExecutor, TransitThatPushesAnObjectOffTheTableFails) {
  SweepOffTheTable sweep;
  ASSERT_EQ(sweep.world.validity(sweep.start(), sweep.d.get()), Validity::Valid);
  SimulatedExecutor exec(sweep.scene, sweep.start(), {}, {}, 1);
  exec.setTransitTolerance(std::numeric_limits<double>::infinity());
  const ExecutionReport r = exec.follow({sweep.from, sweep.to});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("object 0 'a'"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("off the table"), std::string::npos) << r.reason;
  const State truth = exec.trueState();
  EXPECT_EQ(sweep.world.validity(truth, sweep.d.get()), Validity::ObjectOffTable);
  // It stopped there: the cube's centre just past the edge (y = 0.5), the arm short of its goal,
  // and the last frame is the transit's, where it stopped.
  EXPECT_LT(truth.object(0).y, 0.52);
  EXPECT_GT(jointPathLength({truth.robot(), sweep.to}), 0.05);
  const TrajectoryFrame& last = exec.trajectory().back();
  EXPECT_EQ(last.phase, TrajectoryFrame::Phase::Transit);
  EXPECT_EQ(last.robot, truth.robot());
  EXPECT_NEAR(last.objects[0].y, truth.object(0).y, 1e-12);
}

// With the default tolerance (2 mm) the same transit stops as soon as the cube has moved that far:
// nothing invalid has happened, the report names the object, and the closed loop replans from
// there.
TEST(SimulatedExecutor, TransitStopsWhenItMovesAnObject) {
  SweepOffTheTable sweep;
  SimulatedExecutor exec(sweep.scene, sweep.start(), {}, {}, 1);
  ASSERT_EQ(exec.transitTolerance(), 0.002);
  const ExecutionReport r = exec.follow({sweep.from, sweep.to});
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.displaced_object, 0);
  EXPECT_NE(r.reason.find("object 0 'a'"), std::string::npos) << r.reason;
  EXPECT_GT(r.max_displacement_m, 0.002);
  // Stopped at the first step over the tolerance: over it by at most what that step moved the
  // object (the faster of the tool and the object after it, over one 8 ms step).
  ASSERT_FALSE(r.displacing_steps.empty());
  const ExecutionReport::ContactStep& stop = r.displacing_steps.back();
  EXPECT_LE(r.max_displacement_m, 0.002 + std::max(stop.tool_speed_mps, stop.object_speed_mps) * 0.008 + 1e-4);
  const State truth = exec.trueState();
  EXPECT_EQ(sweep.world.validity(truth, sweep.d.get()), Validity::Valid);
  EXPECT_NEAR(std::hypot(truth.object(0).x - 0.5, truth.object(0).y - 0.44), r.max_displacement_m, 1e-9);
  EXPECT_GT(r.robot_object_contacts, 0);
  EXPECT_GT(jointPathLength({truth.robot(), sweep.to}), 0.1);  // well short of the path's end
  EXPECT_EQ(exec.trajectory().back().phase, TrajectoryFrame::Phase::Transit);
  // What the report measured: the tool's travel, its straight line, the time.
  EXPECT_GT(r.tool_path_m, 0.0);
  EXPECT_LE(r.tool_straight_m, r.tool_path_m + 1e-12);
  EXPECT_NEAR(r.duration_s, exec.time(), 1e-12);
  // What moved the cube: the steps in which the hand touched it, in order, the last the one that
  // stopped the transit, each with the hand's geom pressing on the cube and the cube in motion.
  ASSERT_FALSE(r.displacing_steps.empty());
  EXPECT_GE(static_cast<int>(r.displacing_steps.size()), r.robot_object_contacts);  // one cube, so all of them
  EXPECT_LE(static_cast<int>(r.displacing_steps.size()), r.robot_object_contacts + 1);
  EXPECT_NEAR(r.displacing_steps.back().t_s, r.duration_s, 1e-12);
  double previous = 0;
  bool pressed = false;
  for (const ExecutionReport::ContactStep& k : r.displacing_steps) {
    EXPECT_GT(k.t_s, previous);
    previous = k.t_s;
    EXPECT_GT(k.tool_speed_mps, 0.01);
    EXPECT_NEAR(std::hypot(k.tool_velocity_mps[0], k.tool_velocity_mps[1], k.tool_velocity_mps[2]), k.tool_speed_mps, 1e-12);
    EXPECT_LT(k.tool_speed_mps, 1.0);
    for (const ObjectContact& c : k.contacts) {
      EXPECT_FALSE(c.with.empty());
      EXPECT_GE(c.normal_force_n, 0.0) << c.with;  // contacts push, never pull
      EXPECT_NEAR(std::hypot(c.normal[0], c.normal[1], c.normal[2]), 1.0, 1e-9);
      if (c.with == "table") {
        EXPECT_LT(c.normal[2], -0.99);  // from the cube down into the table
      }
      if (c.with != "table" && c.normal_force_n > 0.1) pressed = true;
    }
  }
  EXPECT_TRUE(pressed);
  EXPECT_GT(r.displacing_steps.back().object_speed_mps, 0.01);
}

// After a push the cube slides on under its friction loss; settle() holds the arm still until every
// object is at rest, which takes a while but not the full second the wait is capped at.
TEST(SimulatedExecutor, SettleWaitsUntilTheObjectsRest) {
  const Scene scene = pushScene();
  World world(scene);
  SimulatedExecutor exec(scene, world.initialState(), {}, {}, 1);
  ASSERT_TRUE(exec.execute(kPush, 0.2).ok);
  const State pushed = exec.trueState();
  const double moving = std::hypot(pushed.objectVelocity(0).vx, pushed.objectVelocity(0).vy);
  ASSERT_GT(moving, 0.01);  // still sliding when the last control ends
  const double pushed_at = exec.time();
  exec.settle();
  const State rested = exec.trueState();
  EXPECT_LE(std::hypot(rested.objectVelocity(0).vx, rested.objectVelocity(0).vy), 1e-3);
  EXPECT_GT(exec.time(), pushed_at);
  EXPECT_LT(exec.time(), pushed_at + 1.0);
  EXPECT_GT(rested.object(0).x, pushed.object(0).x);  // it slid on
  EXPECT_EQ(rested.robot(), pushed.robot());          // the arm held still
  const double rested_at = exec.time();
  exec.settle();  // at rest already: no time passes
  EXPECT_EQ(exec.time(), rested_at);
}

// Relocating the target at (0.5, -0.05), a cube beside it, to a goal of radius 0.1 at (x, y).
Scene targetAndOneCube(double goal_x, double goal_y) {
  ObjectSpec target = cube("target", 0.5, -0.05);
  target.target = true;
  Scene scene = smallScene("relocating", {target, cube("a", 0.6, 0.1)});
  scene.task.params = {{"goal_x", goal_x}, {"goal_y", goal_y}, {"goal_radius", 0.1}};
  return scene;
}

// An executor whose perception is off by a fixed offset on one object, from its `first_biased`-th
// observation on: what a miscalibrated (or knocked) camera would report.
class BiasedPerception : public testing::ForwardingExecutor {
 public:
  BiasedPerception(SimulatedExecutor& real, int object, double dy, int first_biased = 0)
      : ForwardingExecutor(real), object_(object), dy_(dy), first_biased_(first_biased) {}
  State observe() override {
    State q = inner_.observe();
    if (observations_++ < first_biased_) return q;
    Pose2 p = q.object(object_);
    p.y += dy_;
    q.setObject(object_, p);
    return q;
  }

 private:
  int object_;
  double dy_;
  int first_biased_, observations_ = 0;
};

// An executor whose first `scripted` transits report `report` without moving (what a real arm's
// reflex or tracker would say); later ones, and everything else, are the real executor's.
class ScriptedTransits : public BiasedPerception {
 public:
  ScriptedTransits(SimulatedExecutor& real, ExecutionReport report, int scripted)
      : BiasedPerception(real, 0, 0.0), report_(std::move(report)), scripted_(scripted) {}
  ExecutionReport follow(const JointPath& path) override {
    return transits++ < scripted_ ? report_ : BiasedPerception::follow(path);
  }
  int transits = 0;

 private:
  ExecutionReport report_;
  int scripted_;
};

// The loop stops on what it observes, as a real robot must, but a simulated run also says whether
// the goal holds on the true state: here the target truly lies 0.105 m from the goal's centre
// (radius 0.1) and is seen 0.095 m from it, so the run stops at once, successful by its
// observation and not in truth; without the bias the two agree.
TEST(ClosedLoop, SuccessIsAlsoJudgedOnTheTrueState) {
  const Scene scene = targetAndOneCube(0.5, -0.155);
  const auto task = makeTask(scene);
  World world(scene);
  for (const double bias : {-0.01, 0.0}) {
    ForestPlanner planner(world, *task, plannerParams("kdrrf", "relocating"), 1);
    SimulatedExecutor real(scene, world.initialState(), planner.transition().params(), {}, 2);
    BiasedPerception seen(real, 0, bias);
    RunOptions options;
    options.budget_s = 60;
    options.clock = pollClock(0.01);  // a budget in polls: the same outcome on a busy machine
    const RunResult r = runClosedLoop(planner, *task, seen, options);
    ASSERT_TRUE(r.success_true.has_value());
    EXPECT_TRUE(r.success) << "bias " << bias << ": " << toString(r.outcome);
    const State truth = real.trueState();
    const bool truly = task->goal(truth, planner.toolPose(truth));
    EXPECT_EQ(*r.success_true, truly) << "bias " << bias;
    if (bias != 0) {
      EXPECT_EQ(r.num_actions, 0);  // it believed the goal held from the start
      EXPECT_FALSE(*r.success_true);
    } else {
      EXPECT_TRUE(*r.success_true);
    }
  }
}

// Against the emulated robot (friction, mass and size off, observation noise, kicks) the loop still
// reaches the goal, and both verdicts are checked against the executor's true final state.
TEST(ClosedLoop, ReachesTheGoalAgainstAPerturbedExecutor) {
  const Scene scene = testing::relocatingScene();
  const auto task = makeTask(scene);
  World world(scene);
  ExecutorPerturbation robot;
  robot.friction_spread = 0.3, robot.mass_spread = 0.3, robot.size_spread = 0.05;
  robot.position_noise = 0.003, robot.yaw_noise = 0.02, robot.disturbance_period = 3.0;
  int reached = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    ForestPlanner planner(world, *task, plannerParams("kdrrf", "relocating"), seed);
    SimulatedExecutor executor(scene, world.initialState(), planner.transition().params(), robot, seed + 10);
    RunOptions options;
    options.budget_s = 120;
    options.clock = pollClock(0.01);  // a budget in polls: the same outcome on a busy machine
    const RunResult r = runClosedLoop(planner, *task, executor, options);
    // The budget counts polls, so each seed's run is the same on any machine: every one reaches the
    // goal as observed, and the true final state meets it by the task's definition (the target's
    // centre within goal_radius of the goal point), checked here from the scene alone.
    ASSERT_EQ(r.outcome, RunOutcome::Goal) << "seed " << seed << ": " << r.message;
    EXPECT_TRUE(r.success);
    const State truth = executor.trueState();
    const auto inGoal = [&](const State& q) {
      return std::hypot(q.object(0).x - scene.task.params.at("goal_x"), q.object(0).y - scene.task.params.at("goal_y")) <=
             scene.task.params.at("goal_radius");
    };
    ASSERT_TRUE(scene.objects[0].target);
    EXPECT_TRUE(inGoal(r.final_state)) << "seed " << seed;  // the loop stopped on what it observed
    ASSERT_TRUE(r.success_true.has_value());
    EXPECT_EQ(*r.success_true, inGoal(truth)) << "seed " << seed;
    reached += *r.success_true;
  }
  // Observation noise (3 mm) can leave the true target just outside the goal while the observed
  // one is inside; on these seeds it does not.
  EXPECT_EQ(reached, 3);
}

// kdRRT executes its one plan open loop; when what it then observes misses the goal, the run ends
// open-loop-miss (here the camera reports the target 0.4 m away after the execution).
TEST(ClosedLoop, OpenLoopMissWhenTheOneShotPlanDoesNotLand) {
  const Scene scene = targetAndOneCube(0.55, -0.22);
  const auto task = makeTask(scene);
  World world(scene);
  ForestPlanner planner(world, *task, plannerParams("kdrrt", "relocating"), 4);
  SimulatedExecutor real(scene, world.initialState(), planner.transition().params(), {}, 5);
  // Truthful at the start, then the target is seen far from where it is.
  BiasedPerception seen(real, 0, 0.4, 1);
  RunOptions options;
  options.budget_s = 60;
  options.clock = pollClock(0.01);  // a budget in polls: the same outcome on a busy machine
  const RunResult r = runClosedLoop(planner, *task, seen, options);
  EXPECT_EQ(r.outcome, RunOutcome::OpenLoopMiss);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.cycles.size(), 1u);
  EXPECT_GT(r.num_actions, 0);
}

// An executor that reports its arm moved by `offset` from its `from`-th observation on: an arm
// that the executor's physics left where the model's would not have (here off the pushing height).
class DriftedArm : public testing::ForwardingExecutor {
 public:
  DriftedArm(Executor& real, const panda::Joints& offset, int from)
      : ForwardingExecutor(real), offset_(offset), from_(from) {}
  State observe() override {
    State q = inner_.observe();
    if (observations_++ < from_) return q;
    panda::Joints arm = q.robot();
    for (int j = 0; j < panda::kDof; ++j) arm[j] += offset_[j];
    q.setRobot(arm);
    return q;
  }

 private:
  panda::Joints offset_;
  int from_, observations_ = 0;
};

// dhRRT grows its one tree from the observed state: where no push can start there (the arm seen
// off the pushing height after the first push), nothing can grow, and the run ends at once saying
// why rather than spend its budget on failing expansions. A scene that starts there is bad input.
TEST(ClosedLoop, EndsWhereNoPushCanStartAndThePlannerHasNoOtherRoot) {
  const Scene scene = targetAndOneCube(0.75, -0.05);  // 0.15 m of travel at least: several cycles
  const auto task = makeTask(scene);
  World world(scene);
  const panda::Joints offset = {0, -0.04, 0, 0, 0, 0, 0};  // the shoulder back: the tool up and tilted
  {
    TransitionFunction gamma(world);
    MjDataPtr d = world.makeData();
    State drifted = world.initialState();
    panda::Joints arm = drifted.robot();
    arm[1] += offset[1];
    drifted.setRobot(arm);
    ASSERT_NE(gamma.startError(d.get(), drifted).find("off the manifold"), std::string::npos);
    ASSERT_EQ(world.validity(drifted, d.get()), Validity::Valid) << "a valid state, only not a start";
  }
  for (const int from : {1, 0}) {
    SCOPED_TRACE(from);
    ForestPlanner planner(world, *task, plannerParams("dhrrt", "relocating"), 3);
    SimulatedExecutor real(scene, world.initialState(), planner.transition().params(), {}, 4);
    DriftedArm seen(real, offset, from);
    RunOptions options;
    options.budget_s = 60;
    options.clock = pollClock(0.01);  // a budget in polls: the same outcome on a busy machine
    if (from == 0) {
      try {
        runClosedLoop(planner, *task, seen, options);
        ADD_FAILURE() << "a scene whose arm starts off the pushing height was planned";
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("give the scene initial joints"), std::string::npos) << e.what();
      }
      continue;
    }
    const RunResult r = runClosedLoop(planner, *task, seen, options);
    EXPECT_EQ(r.outcome, RunOutcome::ExecutionFailed);
    EXPECT_NE(r.message.find("no push can start"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("off the manifold"), std::string::npos) << r.message;
    ASSERT_EQ(r.cycles.size(), 2u);
    EXPECT_TRUE(r.cycles[0].planned);
    EXPECT_GT(r.num_actions, 0);
    EXPECT_FALSE(r.cycles[1].planned);
    EXPECT_EQ(r.cycles[1].stats.expansions, 0);
  }
}

// The world has a wall the planner's model lacks, between the tool and the objects: the executor
// refuses the controls that would run into it, and the loop replans from where it stopped, again
// and again, until the budget ends (dhRRT: no transits, so refusals are all that can happen).
TEST(ClosedLoop, RefusedControlsAreReplanned) {
  ObjectSpec target = cube("target", 0.5, -0.05);
  target.target = true;
  Scene planned = smallScene("relocating", {target, cube("a", 0.6, 0.1)});
  planned.task.params = {{"goal_x", 0.7}, {"goal_y", -0.05}, {"goal_radius", 0.05}};
  Scene real = planned;
  ObstacleSpec wall;
  wall.id = "wall";
  wall.size_x = 0.03, wall.size_y = 0.6, wall.size_z = 0.15;
  wall.pose = {0.445, 0.0, 0.0};  // x in [0.43, 0.46]: past the palm's reach (0.425) at the start
  real.obstacles.push_back(wall);
  const auto task = makeTask(planned);
  World world(planned);
  ForestPlanner planner(world, *task, plannerParams("dhrrt", "relocating"), 2);
  SimulatedExecutor executor(real, world.initialState(), planner.transition().params(), {}, 3);
  RunOptions options;
  options.budget_s = 4;
  options.clock = pollClock(0.01);  // 400 polls, whatever the machine's load
  World real_world(real);
  MjDataPtr d = real_world.makeData();
  ASSERT_EQ(real_world.validity(world.initialState(), d.get()), Validity::Valid);
  const RunResult r = runClosedLoop(planner, *task, executor, options);
  EXPECT_GT(r.num_refused_controls, 0);
  int replanned = 0;
  for (size_t k = 0; k + 1 < r.cycles.size(); ++k)
    if (!r.cycles[k].aborted.empty()) {
      EXPECT_NE(r.cycles[k].aborted.find("static obstacle"), std::string::npos) << r.cycles[k].aborted;
      EXPECT_LT(r.cycles[k].executed_controls, r.cycles[k].num_controls);
      ++replanned;  // a later cycle planned from where the refusal left the world
    }
  EXPECT_GT(replanned, 0);
  EXPECT_NE(r.outcome, RunOutcome::ExecutionFailed) << r.message;
  EXPECT_EQ(real_world.validity(executor.trueState(), d.get()), Validity::Valid);  // never left Q_valid
}

// A transit that hits something in the real world ends the run as execution-failed, with the
// executor's reason, after the cycle that tried it (the executor here reports every transit as a
// collision, as a real arm's reflex would).
TEST(ClosedLoop, ATransitCollisionFailsTheRun) {
  const Scene scene = testing::relocatingScene();
  const auto task = makeTask(scene);
  World world(scene);
  ExecutionReport collision;
  collision.ok = false;
  collision.reason = "transit: robot touches a static obstacle";
  ForestPlanner planner(world, *task, plannerParams("kdrrf", "relocating"), 3);
  SimulatedExecutor real(scene, world.initialState(), planner.transition().params(), {}, 4);
  ScriptedTransits executor(real, collision, 1000);
  RunOptions options;
  options.budget_s = 60;
  options.clock = pollClock(1e-3);
  const RunResult r = runClosedLoop(planner, *task, executor, options);
  ASSERT_EQ(executor.transits, 1) << "seed 3 should plan a transit before it reaches the goal";
  EXPECT_EQ(r.outcome, RunOutcome::ExecutionFailed);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("transit: robot touches a static obstacle"), std::string::npos) << r.message;
  EXPECT_TRUE(r.cycles.back().transit);
  EXPECT_EQ(r.cycles.back().executed_controls, 0);  // nothing after the failed transit
}

}  // namespace
}  // namespace kdrrf

namespace kdrrf {
namespace {

using testing::cube;
using testing::smallScene;

// What every run file must say of itself: success is the outcome goal; a success's final state
// meets the goal with every object on the table; a final state with an object off the table is no
// success and the message names the object; the trajectory ends where the final state is.
void expectTruthful(const RunResult& r, const World& world, const Task& task, ForestPlanner& planner) {
  EXPECT_EQ(r.success, r.outcome == RunOutcome::Goal) << toString(r.outcome);
  const int off = world.objectOffTable(r.final_state);
  if (r.success) {
    EXPECT_TRUE(task.goal(r.final_state, planner.toolPose(r.final_state)));
    EXPECT_LT(off, 0);
  }
  if (off >= 0) {
    EXPECT_FALSE(r.success);
    EXPECT_NE(r.message.find(fmt::format("object {} '{}'", off, world.scene().objects[off].id)), std::string::npos)
        << r.message;
  }
  if (r.outcome == RunOutcome::ExecutionFailed) {
    EXPECT_FALSE(r.message.empty());
  }
  ASSERT_FALSE(r.trajectory.empty());
  const TrajectoryFrame& last = r.trajectory.back();
  EXPECT_EQ(last.robot, r.final_state.robot());
  for (int i = 0; i < r.final_state.numObjects(); ++i) {
    EXPECT_EQ(last.objects[i].x, r.final_state.object(i).x) << "object " << i;
    EXPECT_EQ(last.objects[i].y, r.final_state.object(i).y) << "object " << i;
  }
  // The executed time splits into transit and rearranging time.
  EXPECT_NEAR(r.transit_time_s + r.rearrange_time_s, r.execution_time_s, 1e-9);
  EXPECT_GE(r.transit_time_s, 0.0);
  EXPECT_LE(r.num_transits_over_tolerance, r.num_transit_motions);
}

// The target already lies in its goal, but the camera sees cube 'a' off the table: the goal does
// not count on a state that has lost an object, the run fails at once and names the object.
TEST(ClosedLoop, AnObjectOffTheTableIsNoSuccess) {
  ObjectSpec target = cube("target", 0.5, -0.05);
  target.target = true;
  Scene scene = smallScene("relocating", {target, cube("a", 0.6, 0.1)});
  scene.task.params = {{"goal_x", 0.5}, {"goal_y", -0.05}, {"goal_radius", 0.1}};
  const auto task = makeTask(scene);
  World world(scene);
  ForestPlanner planner(world, *task, plannerParams("kdrrf", "relocating"), 1);
  SimulatedExecutor real(scene, world.initialState(), planner.transition().params(), {}, 2);
  BiasedPerception seen(real, 1, 2.0);  // 'a' seen 2 m away, past the table's edge
  const State observed = seen.observe();
  ASSERT_TRUE(task->goal(observed, planner.toolPose(observed)));
  BiasedPerception fresh(real, 1, 2.0);
  RunOptions options;
  options.budget_s = 10;
  options.clock = pollClock(0.01);  // a budget in polls: the same outcome on a busy machine
  const RunResult r = runClosedLoop(planner, *task, fresh, options);
  EXPECT_EQ(r.outcome, RunOutcome::ExecutionFailed);
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.success_true.value_or(true));
  EXPECT_NE(r.message.find("object 1 'a'"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("off the table"), std::string::npos) << r.message;
  EXPECT_EQ(world.objectOffTable(r.final_state), 1);
}

bool sameArm(const panda::Joints& a, const panda::Joints& b) {
  for (int j = 0; j < panda::kDof; ++j)
    if (std::abs(a[j] - b[j]) > 1e-6) return false;
  return true;
}

// An executor unsure of what it saw after its first observation (camera+confirm with a tag
// missed, as CameraExecutor::confirmGoal says), for as long as `unsure` holds.
class UnsureAfterTheFirstLook : public BiasedPerception {
 public:
  explicit UnsureAfterTheFirstLook(SimulatedExecutor& real) : BiasedPerception(real, 0, 0.0) {}
  State observe() override {
    ++observations;
    return BiasedPerception::observe();
  }
  bool confirmGoal() const override { return unsure && observations >= 2; }
  bool unsure = true;
  int observations = 0;
};

// A goal seen while the executor is unsure of an object is looked at again: the arm follows a free
// path back to the configuration the run started in, the loop observes once more, and the run ends
// on that look (there, back where it started, the executor may still be unsure: the loop does not
// move again). An executor that is sure ends the run on the first sighting of the goal.
TEST(ClosedLoop, AGoalSeenUnsurelyIsLookedAtAgainFromTheStart) {
  const Scene scene = targetAndOneCube(0.5, -0.155);
  const auto task = makeTask(scene);
  World world(scene);
  const panda::Joints start = world.initialState().robot();
  std::vector<RunResult> runs;
  for (const bool unsure : {true, false}) {
    ForestPlanner planner(world, *task, plannerParams("kdrrf", "relocating"), 1);
    SimulatedExecutor real(scene, world.initialState(), planner.transition().params(), {}, 2);
    UnsureAfterTheFirstLook seen(real);
    seen.unsure = unsure;
    RunOptions options;
    options.budget_s = 60;
    options.clock = pollClock(0.01);  // a budget in polls: the same outcome on a busy machine
    runs.push_back(runClosedLoop(planner, *task, seen, options));
    const RunResult& r = runs.back();
    ASSERT_EQ(r.outcome, RunOutcome::Goal) << r.message;
    ASSERT_GE(r.cycles.size(), 1u);
    const auto looks = std::count_if(r.cycles.begin(), r.cycles.end(),
                                     [](const CycleRecord& c) { return c.reason == "look-again"; });
    if (!unsure) {
      EXPECT_EQ(looks, 0);
      EXPECT_EQ(seen.observations, static_cast<int>(r.cycles.size()) + 1);
      continue;
    }
    ASSERT_EQ(looks, 1);
    ASSERT_GE(r.cycles.size(), 2u);
    const CycleRecord& look = r.cycles.back();
    EXPECT_EQ(look.reason, "look-again");
    EXPECT_EQ(look.cycle, r.cycles[r.cycles.size() - 2].cycle + 1);
    ASSERT_TRUE(look.transit);
    EXPECT_EQ(look.executed_controls, 0);
    ASSERT_GE(look.transit_path.size(), 2u);
    // It starts where the last push left the arm and ends at the start configuration.
    const auto first = std::find_if(r.trajectory.begin(), r.trajectory.end(),
                                    [&](const TrajectoryFrame& f) { return f.cycle == look.cycle; });
    ASSERT_NE(first, r.trajectory.end());
    ASSERT_NE(first, r.trajectory.begin());
    for (int j = 0; j < panda::kDof; ++j) EXPECT_NEAR(look.transit_path.front()[j], (first - 1)->robot[j], 1e-6);
    EXPECT_EQ(look.transit_path.back(), start);
    // The arm is back where it started, and the run ended on the observation taken there.
    for (int j = 0; j < panda::kDof; ++j) EXPECT_NEAR(r.final_state.robot()[j], start[j], 1e-6) << "joint " << j;
    EXPECT_EQ(seen.observations, static_cast<int>(r.cycles.size()) + 1);
    EXPECT_EQ(r.trajectory.back().cycle, look.cycle);
    expectTruthful(r, world, *task, planner);
  }
  // The look changed nothing before it: the same cycles, one more motion.
  ASSERT_EQ(runs[0].cycles.size(), runs[1].cycles.size() + 1);
  EXPECT_EQ(runs[0].num_actions, runs[1].num_actions);
  EXPECT_EQ(runs[0].num_transit_motions, runs[1].num_transit_motions + 1);
}

// A goal that reads the tool (grasping: the target between the fingers) cannot hold with the arm
// back at the start. The look-again judges the goal on what it saw with the arm where it held,
// and then the arm goes back there ("return") and the run ends on the observation taken there,
// with the target in the grasp; or, where no free path leads back, the loop plans on.
TEST(ClosedLoop, AGraspSeenUnsurelyIsConfirmedAndTheArmReturns) {
  const Scene scene = testing::graspingScene();
  const auto task = makeTask(scene);
  World world(scene);
  const panda::Joints start = world.initialState().robot();
  ForestPlanner planner(world, *task, plannerParams("kdrrf", "grasping"), 1);
  SimulatedExecutor real(scene, world.initialState(), planner.transition().params(), {}, 2);
  UnsureAfterTheFirstLook seen(real);
  RunOptions options;
  options.budget_s = 60;
  options.clock = pollClock(0.01);  // a budget in polls: the same outcome on a busy machine
  const RunResult r = runClosedLoop(planner, *task, seen, options);
  ASSERT_EQ(r.outcome, RunOutcome::Goal) << r.message;
  const auto look = std::find_if(r.cycles.begin(), r.cycles.end(),
                                 [](const CycleRecord& c) { return c.reason == "look-again"; });
  ASSERT_NE(look, r.cycles.end()) << "the goal was seen with the arm at its start: the scene tests nothing";
  ASSERT_TRUE(look->transit);
  EXPECT_EQ(look->transit_path.back(), start);
  const CycleRecord& last = r.cycles.back();
  EXPECT_EQ(last.reason, "return");
  ASSERT_TRUE(last.transit);
  // It went back to where the arm held before its last look, and the goal holds there.
  const auto last_look = std::find_if(r.cycles.rbegin(), r.cycles.rend(),
                                      [](const CycleRecord& c) { return c.reason == "look-again"; });
  ASSERT_NE(last_look, r.cycles.rend());
  EXPECT_EQ(last.transit_path.back(), last_look->transit_path.front());
  EXPECT_EQ(last.transit_path.front(), start);
  EXPECT_FALSE(sameArm(r.final_state.robot(), start));
  EXPECT_TRUE(task->goal(r.final_state, planner.toolPose(r.final_state)));
  expectTruthful(r, world, *task, planner);
}

// A transit that moved an object past the tolerance leaves its segment's controls unexecuted; the
// loop observes, replans and still reaches the goal, and the run file counts and explains it.
TEST(ClosedLoop, ATransitStoppedForMovingAnObjectIsReplanned) {
  const Scene scene = testing::relocatingScene();
  const auto task = makeTask(scene);
  World world(scene);
  ExecutionReport nudge;
  nudge.displaced_object = 0;
  nudge.max_displacement_m = 0.0025;
  nudge.reason = "transit moved object 0 'target' by 2.5 mm (tolerance 2.0 mm)";
  ForestPlanner planner(world, *task, plannerParams("kdrrf", "relocating"), 3);
  SimulatedExecutor real(scene, world.initialState(), planner.transition().params(), {}, 4);
  ScriptedTransits executor(real, nudge, 1);
  RunOptions options;
  options.budget_s = 120;
  options.clock = pollClock(0.01);  // a budget in polls: the same outcome on a busy machine
  const RunResult r = runClosedLoop(planner, *task, executor, options);
  ASSERT_GE(executor.transits, 1) << "seed 3 should plan a transit";
  EXPECT_EQ(r.outcome, RunOutcome::Goal) << r.message;
  EXPECT_EQ(r.num_transits_over_tolerance, 1);
  EXPECT_DOUBLE_EQ(r.max_transit_displacement_m, std::max(0.0025, r.max_transit_displacement_m));
  const auto stopped = std::find_if(r.cycles.begin(), r.cycles.end(), [](const CycleRecord& c) { return c.transit; });
  ASSERT_NE(stopped, r.cycles.end());
  EXPECT_EQ(stopped->executed_controls, 0);
  EXPECT_NE(stopped->transit_stopped.find("2.5 mm"), std::string::npos) << stopped->transit_stopped;
  EXPECT_NE(stopped + 1, r.cycles.end());  // replanned
  expectTruthful(r, world, *task, planner);
}

// A dense scene: 48 objects and 4 obstacles, some of them near the table's edge,
// where transits used to sweep objects off. Whatever the run's outcome, its file tells the truth.
TEST(ClosedLoop, DenseSceneRunFileIsTruthful) {
  GeneratorOptions dense;
  dense.num_objects = 48;
  dense.num_obstacles = 4;
  Scene scene = generateScene("relocating", 5, dense);
  // The generator keeps objects off the edges; move some of them to 4 cm from a side edge (y),
  // where nothing else stands.
  const TableSpec& t = scene.table;
  int near_edge = 0;
  for (ObjectSpec& o : scene.objects) {
    if (o.target || std::abs(o.pose.y - t.center_y) < 0.25) continue;
    const double side = o.pose.y > t.center_y ? 1.0 : -1.0;
    const Pose2 moved{o.pose.x, t.center_y + side * (t.size_y / 2 - 0.04), o.pose.yaw};
    const bool clear = std::all_of(scene.objects.begin(), scene.objects.end(), [&](const ObjectSpec& other) {
      return &other == &o || std::hypot(other.pose.x - moved.x, other.pose.y - moved.y) > 0.08;
    });
    const bool clear_of_obstacles = std::all_of(scene.obstacles.begin(), scene.obstacles.end(), [&](const ObstacleSpec& w) {
      return std::hypot(w.pose.x - moved.x, w.pose.y - moved.y) > 0.12;
    });
    if (clear && clear_of_obstacles) o.pose = moved, ++near_edge;
  }
  ASSERT_GE(near_edge, 3);
  ASSERT_TRUE(startStateIsValid(scene));
  const auto task = makeTask(scene);
  World world(scene);
  ForestPlanner planner(world, *task, plannerParams("kdrrf", "relocating"), 1);
  SimulatedExecutor executor(scene, world.initialState(), planner.transition().params(), {}, 2);
  RunOptions options;
  options.budget_s = 6;
  options.clock = pollClock(2e-4);  // 30,000 polls: the same run on any machine
  const RunResult r = runClosedLoop(planner, *task, executor, options);
  EXPECT_GT(r.cycles.size(), 1u);
  EXPECT_GT(r.num_transit_motions, 0);
  expectTruthful(r, world, *task, planner);
  // Every transit stays within the tolerance, or is stopped at the first step over it (over by at
  // most what that step moved the object) and its controls are dropped.
  int stopped = 0;
  for (const CycleRecord& c : r.cycles) {
    if (!c.transit) continue;
    const ExecutionReport& t = c.transit_report;
    if (t.displaced_object < 0) {
      EXPECT_LE(t.max_displacement_m, 0.002) << "cycle " << c.cycle;
      continue;
    }
    ++stopped;
    ASSERT_FALSE(t.displacing_steps.empty()) << "cycle " << c.cycle;
    const ExecutionReport::ContactStep& stop = t.displacing_steps.back();
    EXPECT_LE(t.max_displacement_m, 0.002 + std::max(stop.tool_speed_mps, stop.object_speed_mps) * 0.008 + 1e-4)
        << "cycle " << c.cycle;
    EXPECT_EQ(c.executed_controls, 0);
  }
  RecordProperty("transits_stopped", stopped);
}

}  // namespace
}  // namespace kdrrf
