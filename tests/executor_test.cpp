#include <cmath>

#include <gtest/gtest.h>

#include "fixtures.h"
#include "kdrrf/execution/closed_loop.h"
#include "kdrrf/execution/simulated_executor.h"
#include "kdrrf/planners/planner_registry.h"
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

// A transit that sweeps an object off the table fails the execution (the object is gone; a
// planner would only ever fail from there), and says so: it does not hand back an observed state
// outside Q_valid for the next cycle to plan from.
TEST(SimulatedExecutor, TransitThatPushesAnObjectOffTheTableFails) {
  Scene scene = testing::smallScene("sorting-goals", {testing::cube("a", 0.5, 0.44)});
  World world(scene);
  MjDataPtr d = world.makeData();
  const panda::Joints from = testing::armAt(world, d.get(), {0.5, 0.36, 0.0});
  const panda::Joints to = testing::armAt(world, d.get(), {0.5, 0.56, 0.0});
  State start = world.initialState();
  start.setRobot(from);
  ASSERT_EQ(world.validity(start, d.get()), Validity::Valid);
  SimulatedExecutor exec(scene, start, {}, {}, 1);
  const ExecutionReport r = exec.follow({from, to});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("off the table"), std::string::npos) << r.reason;
  EXPECT_EQ(world.validity(exec.trueState(), d.get()), Validity::ObjectOffTable);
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
class BiasedPerception : public Executor {
 public:
  BiasedPerception(SimulatedExecutor& real, int object, double dy, int first_biased = 0)
      : real_(real), object_(object), dy_(dy), first_biased_(first_biased) {}
  State observe() override {
    State q = real_.observe();
    if (observations_++ < first_biased_) return q;
    Pose2 p = q.object(object_);
    p.y += dy_;
    q.setObject(object_, p);
    return q;
  }
  ExecutionReport follow(const JointPath& path) override { return real_.follow(path); }
  ExecutionReport execute(const std::vector<Twist2>& c, double duration) override { return real_.execute(c, duration); }
  const std::vector<TrajectoryFrame>& trajectory() const override { return real_.trajectory(); }
  void setLabels(int cycle, int action) override { real_.setLabels(cycle, action); }
  std::optional<State> groundTruth() const override { return real_.groundTruth(); }

 private:
  SimulatedExecutor& real_;
  int object_;
  double dy_;
  int first_biased_, observations_ = 0;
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
    const RunResult r = runClosedLoop(planner, *task, executor, options);
    ASSERT_TRUE(r.success_true.has_value());
    const State truth = executor.trueState();
    EXPECT_EQ(*r.success_true, r.outcome == RunOutcome::Goal && task->goal(truth, planner.toolPose(truth)))
        << "seed " << seed;
    // The loop stopped on its observation: success means the observed final state meets the goal.
    EXPECT_EQ(r.success, r.outcome == RunOutcome::Goal);
    if (r.success) {
      EXPECT_TRUE(task->goal(r.final_state, planner.toolPose(r.final_state)));
    }
    reached += *r.success_true;
  }
  EXPECT_GE(reached, 2);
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
  const RunResult r = runClosedLoop(planner, *task, seen, options);
  EXPECT_EQ(r.outcome, RunOutcome::OpenLoopMiss);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.cycles.size(), 1u);
  EXPECT_GT(r.num_actions, 0);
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
  struct CollidingTransits : BiasedPerception {
    using BiasedPerception::BiasedPerception;
    ExecutionReport follow(const JointPath&) override {
      ++transits;
      ExecutionReport r;
      r.ok = false;
      r.reason = "transit: robot touches a static obstacle";
      return r;
    }
    int transits = 0;
  };
  ForestPlanner planner(world, *task, plannerParams("kdrrf", "relocating"), 3);
  SimulatedExecutor real(scene, world.initialState(), planner.transition().params(), {}, 4);
  CollidingTransits executor(real, 0, 0.0);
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
