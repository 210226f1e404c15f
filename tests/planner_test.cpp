#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "fixtures.h"
#include "heap_in_use.h"
#include "kdrrf/execution/closed_loop.h"
#include "kdrrf/execution/simulated_executor.h"
#include "kdrrf/execution/simulated_run.h"
#include "kdrrf/model/box_projection.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/planners/root_sampler.h"
#include "kdrrf/tasks/scene_generator.h"
#include "kdrrf/tasks/task_registry.h"
#include "kdrrf/world/kinematics.h"

namespace kdrrf {
namespace {

using testing::cube;
using testing::graspingScene;
using testing::smallScene;
using testing::relocatingScene;
using testing::sortingGoalsScene;
using testing::sortingScene;

// The transit planner with every addition of ours off: free as the paper's Q^R_free, nothing more.
// The transit tests switch on the one they test, against this.
TransitParams plainTransit() {
  TransitParams t;
  t.transit_clearance = 0;
  t.transit_separation = 0;
  t.transit_separation_axis = SeparationAxis::Sum;
  t.transit_contact_margin = 0;
  t.transit_line_refinement = 0;
  t.transit_upright_recovery = false;
  return t;
}

struct PlannedRun {
  RunResult result;
  std::unique_ptr<World> world;  // the planner's model, for re-checking what the run did
};

// A run whose budget is measured on `clock`: by default the poll clock, at 0.01 s a poll, so that
// the budget counts the planner's polls and a run's outcome is the same on a busy machine.
PlannedRun runOn(const Scene& scene, const std::string& planner_name, std::uint64_t seed, double budget,
                 const std::vector<std::string>& overrides = {}, TimeSource clock = {}) {
  ParamSet params = plannerParams(planner_name, scene.task.type);
  for (const auto& a : overrides) params.setAssignment(a);
  SimulatedRunSpec spec;
  spec.planner_seed = seed;
  spec.executor_seed = seed + 1;
  spec.run.budget_s = budget;
  spec.run.clock = clock ? std::move(clock) : pollClock(0.01);
  return {runSimulated(scene, params, spec), std::make_unique<World>(scene)};
}

// Every task, both planners and their guided twins, three seeds each: a bug that shows on one seed
// only does not hide behind a lucky one.
class SolvesEveryTask : public ::testing::TestWithParam<std::tuple<std::string, std::string, int>> {};

TEST_P(SolvesEveryTask, WithinAGenerousBudget) {
  const auto& [task, planner, seed] = GetParam();
  const Scene scene = task == "relocating" ? relocatingScene()
                      : task == "grasping" ? graspingScene()
                      : task == "sorting"  ? sortingScene()
                                           : sortingGoalsScene();
  const PlannedRun run = runOn(scene, planner, static_cast<std::uint64_t>(seed), 120);
  EXPECT_TRUE(run.result.success) << task << " / " << planner << ": " << toString(run.result.outcome);
  // The goal holds on the true final state (the executor's last frame), not only by the flag.
  ASSERT_FALSE(run.result.trajectory.empty());
  const TrajectoryFrame& last = run.result.trajectory.back();
  State truth(run.world->numObjects());
  truth.setRobot(last.robot);
  for (int i = 0; i < run.world->numObjects(); ++i) truth.setObject(i, last.objects[i]);
  EXPECT_TRUE(makeTask(scene)->goal(truth, {last.tcp[0], last.tcp[1], last.tcp[3]})) << task << " / " << planner;
  EXPECT_GT(run.result.num_actions, 0);
  EXPECT_LE(run.result.planning_time_s, 120 + 5);
  if (planner == "dhrrt" || planner == "dhrrt-guided") {
    EXPECT_EQ(run.result.num_transit_motions, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Planners, SolvesEveryTask,
                         ::testing::Combine(::testing::Values("grasping", "relocating", "sorting", "sorting-goals"),
                                            ::testing::Values("kdrrf", "dhrrt", "kdrrf-guided", "dhrrt-guided"),
                                            ::testing::Values(7, 19, 31)),
                         [](const auto& info) {
                           std::string name = std::get<0>(info.param) + "_" + std::get<1>(info.param) + "_seed" +
                                              std::to_string(std::get<2>(info.param));
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name;
                         });

// Every executed rearranging state is valid and on the manifold; every transit path is free when
// re-checked ten times finer than it was planned.
class ExecutionStaysValid : public ::testing::TestWithParam<int> {};

TEST_P(ExecutionStaysValid, AndOnTheManifold) {
  const Scene scene = relocatingScene();
  const PlannedRun run = runOn(scene, "kdrrf", static_cast<std::uint64_t>(GetParam()), 120);
  ASSERT_TRUE(run.result.success);
  const World& world = *run.world;
  MjDataPtr d = world.makeData();
  int rearranging = 0;
  for (const TrajectoryFrame& f : run.result.trajectory) {
    if (f.phase != TrajectoryFrame::Phase::Rearrange) continue;
    ++rearranging;
    State q(world.numObjects());
    q.setRobot(f.robot);
    for (int i = 0; i < world.numObjects(); ++i) q.setObject(i, f.objects[i]);
    EXPECT_EQ(world.validity(q, d.get()), Validity::Valid) << "t = " << f.time;
    EXPECT_NEAR(f.tcp[2], scene.robot.push_height, 0.002) << "t = " << f.time;
  }
  EXPECT_GT(rearranging, 0);

  TransitPlanner checker(world, plainTransit(), 1);
  State q = world.initialState();
  int checked = 0, segments = 0, retreats = 0;
  for (const CycleRecord& c : run.result.cycles) {
    if (!c.transit) continue;
    // Objects as they were when the cycle planned: the frame where its transit starts.
    for (const TrajectoryFrame& f : run.result.trajectory)
      if (f.cycle == c.cycle) {
        for (int i = 0; i < world.numObjects(); ++i) q.setObject(i, f.objects[i]);
        break;
      }
    checker.setObstacles(q);
    segments += static_cast<int>(c.transit_path.size()) - 1;
    for (size_t k = 1; k < c.transit_path.size(); ++k) {
      const panda::Joints& a = c.transit_path[k - 1];
      const panda::Joints& b = c.transit_path[k];
      if (!checker.isFree(a)) {
        // Leaving contact (the back-off, or the straight-up retreat's waypoints until the first free
        // one): it may touch objects, nothing else (full check).
        retreats += k == 1;
        for (int s = 0; s <= 200; ++s) {
          State p = q;
          panda::Joints joints;
          for (int j = 0; j < panda::kDof; ++j) joints[j] = a[j] + (b[j] - a[j]) * s / 200.0;
          p.setRobot(joints);
          EXPECT_EQ(world.validity(p, d.get()), Validity::Valid) << "cycle " << c.cycle << ", retreat at " << s;
        }
      } else {
        EXPECT_TRUE(checker.segmentFree(a, b, 0.0005)) << "cycle " << c.cycle << ", segment " << k;
      }
      ++checked;
    }
  }
  // Every executed segment, the retreats included, was re-checked, and there were some.
  EXPECT_GT(segments, 0);
  EXPECT_EQ(checked, segments);
  EXPECT_LE(retreats, run.result.num_transit_motions);
}

INSTANTIATE_TEST_SUITE_P(Seeds, ExecutionStaysValid, ::testing::Values(3, 11, 23));

// The tool centre point of the arm at q.
Eigen::Vector3d toolAt(const World& world, mjData* d, const panda::Joints& q) {
  setArm(world, d, q);
  return tcpPose(world, d).position;
}

// The tool centre point's path along a joint path, sampled densely (FK of the planner's model).
double toolPathLength(const World& world, mjData* d, const JointPath& path, double* top = nullptr) {
  double length = 0;
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  bool first = true;
  for (size_t k = 1; k < path.size(); ++k)
    for (int s = first ? 0 : 1; s <= 50; ++s, first = false) {
      panda::Joints q;
      for (int j = 0; j < panda::kDof; ++j) q[j] = path[k - 1][j] + (path[k][j] - path[k - 1][j]) * s / 50.0;
      setArm(world, d, q);
      const Eigen::Vector3d p = tcpPose(world, d).position;
      if (!first) length += (p - last).norm();
      if (top) *top = first ? p.z() : std::max(*top, p.z());
      last = p;
    }
  return length;
}

// The executed transit between two roots of an open scene is the natural one: up by the lift,
// across, down; its tool path is close to the straight line plus twice the lift, and it is free
// when re-checked ten times finer than it was built.
TEST(Transit, NaturalPathLiftsMovesAcrossAndDescends) {
  const Scene scene = smallScene("sorting-goals", {cube("a", 0.5, 0.0), cube("b", 0.65, 0.2), cube("c", 0.45, -0.25)});
  World world(scene);
  MjDataPtr d = world.makeData();
  const panda::Joints from = testing::armAt(world, d.get(), {0.42, -0.12, 0.3});
  const panda::Joints to = testing::armAt(world, d.get(), {0.62, 0.1, 2.0});
  TransitPlanner transit(world, {}, 1);  // the planner's defaults
  transit.setObstacles(world.initialState());
  ASSERT_TRUE(transit.isFree(from) && transit.isFree(to));
  double lift = -1;
  const auto path = transit.executedPath(from, to, {}, &lift);
  ASSERT_TRUE(path.has_value());
  EXPECT_EQ(lift, transit.params().transit_lift);
  EXPECT_EQ(path->front(), from);
  EXPECT_EQ(path->back(), to);
  for (size_t k = 1; k < path->size(); ++k) EXPECT_TRUE(transit.segmentFree((*path)[k - 1], (*path)[k], 0.0005)) << k;
  setArm(world, d.get(), from);
  const Eigen::Vector3d a = tcpPose(world, d.get()).position;
  setArm(world, d.get(), to);
  const Eigen::Vector3d b = tcpPose(world, d.get()).position;
  double top = 0;
  const double length = toolPathLength(world, d.get(), *path, &top);
  const double bound = (b - a).norm() + 2 * lift;
  EXPECT_LE(length, 1.15 * bound) << "tool path " << length << " m against " << bound << " m";
  EXPECT_NEAR(top, std::max(a.z(), b.z()) + lift, 0.005);
  // The ExistsPath answer for the same pair is not asked to be natural: RRT-Connect's shortcut path.
  EXPECT_TRUE(transit.plan(from, to).has_value());
}

// By the base the arm is folded, and a 2 cm step of the tool straight up turns its joints by more
// than the jump that counts as another IK branch: without transit_line_refinement the lift fails and the
// transit falls back to RRT-Connect; halving such steps (up to 4 times) lifts, moves across and
// descends, every segment free, within 15 % of the natural bound.
TEST(Transit, LineRefinementLiftsByTheFoldedBase) {
  const Scene scene = smallScene("sorting-goals", {cube("far", 0.65, 0.3)});
  World world(scene);
  MjDataPtr d = world.makeData();
  const panda::Joints from = testing::armAt(world, d.get(), {0.32, 0.0, 2.4});
  const panda::Joints to = testing::armAt(world, d.get(), {0.6, -0.2, 0.5});
  std::vector<double> lifts;
  for (const int refinement : {0, 4}) {
    SCOPED_TRACE(refinement);
    TransitParams params = plainTransit();
    params.transit_line_refinement = refinement;
    TransitPlanner transit(world, params, 1);
    transit.setObstacles(world.initialState());
    double lift = -1;
    const auto path = transit.executedPath(from, to, {}, &lift);
    ASSERT_TRUE(path.has_value());
    lifts.push_back(lift);
    if (refinement == 0) continue;
    for (size_t k = 1; k < path->size(); ++k) EXPECT_TRUE(transit.segmentFree((*path)[k - 1], (*path)[k], 0.0005)) << k;
    const double bound = (toolAt(world, d.get(), to) - toolAt(world, d.get(), from)).norm() + 2 * lift;
    const double length = toolPathLength(world, d.get(), *path);
    EXPECT_LE(length, 1.15 * bound) << "tool path " << length << " m against " << bound << " m";
  }
  EXPECT_EQ(lifts[0], 0.0) << "without refinement: not lift-move-descend";
  EXPECT_EQ(lifts[1], TransitParams{}.transit_lift);
}

// camera+confirm's look-again goes back to the configuration the run started in; where a push has
// since left a box there, it goes to that configuration with the tool straight above, free. And
// where no path leads to where the arm should go, pathTo says why.
TEST(Transit, TheLookoutIsTheStartOrAboveItWhereABoxNowLies) {
  const Scene scene = relocatingScene();  // the target at (0.5, -0.05), cubes at (0.6, 0.1), (0.45, 0.2)
  const auto task = makeTask(scene);
  World world(scene);
  MjDataPtr d = world.makeData();
  const ParamSet params = plannerParams("kdrrf", "relocating");
  ForestPlanner planner(world, *task, params, 1);
  const panda::Joints start = testing::armAt(world, d.get(), {0.4, -0.25, 0.3});
  State state = world.initialState();
  state.setRobot(testing::armAt(world, d.get(), {0.65, 0.25, 1.0}));
  // Where the look-again goes (recovery.h ConfirmGoal): the planner's transit planner's free start.
  TransitPlanner& transit = planner.transitPlanner();
  const auto lookoutFor = [&transit](const State& q, const panda::Joints& at) {
    transit.setObstacles(q);
    return transit.freeOrRaised(at);
  };
  const auto pathTo = [&transit](const State& q, const panda::Joints& to, std::string* why) {
    transit.setObstacles(q);
    return transit.pathTo(q.robot(), to, true, [] { return false; }, nullptr, why);
  };
  EXPECT_EQ(lookoutFor(state, start), start);
  // The cube at (0.45, 0.2) pushed against the hand's start: the first of a few spots around the
  // tool (a box between the open fingers would not touch them) where the hand there touches it.
  State pushed = state;
  TransitPlanner check(world, plainTransit(), 1);
  bool blocked = false;
  for (const double dx : {0.0, 0.03, -0.03})
    for (const double dy : {0.0, 0.03, -0.03}) {
      if (blocked) break;
      pushed.setObject(2, {0.4 + dx, -0.25 + dy, 0.3});
      check.setObstacles(pushed);
      blocked = !check.isFree(start);
    }
  ASSERT_TRUE(blocked) << "no spot puts the box where the hand starts: the test tests nothing";
  const panda::Joints lookout = lookoutFor(pushed, start);
  ASSERT_NE(lookout, start);
  EXPECT_TRUE(check.isFree(lookout));
  const Eigen::Vector3d below = toolAt(world, d.get(), start), above = toolAt(world, d.get(), lookout);
  EXPECT_NEAR(above.x(), below.x(), 1e-3);
  EXPECT_NEAR(above.y(), below.y(), 1e-3);
  const double lift = params.real("transit_lift");  // the planner's lift, not TransitParams' default
  EXPECT_TRUE(std::abs(above.z() - below.z() - lift) < 1e-3 || std::abs(above.z() - below.z() - 2 * lift) < 1e-3)
      << "raised by " << above.z() - below.z() << " m";
  // To the start itself there is no path, and the planner says why; to the lookout there is one.
  std::string why;
  EXPECT_FALSE(pathTo(pushed, start, &why).has_value());
  EXPECT_NE(why.find("configuration to move to touches"), std::string::npos) << why;
  why.clear();
  EXPECT_TRUE(pathTo(pushed, lookout, &why).has_value()) << why;
  EXPECT_TRUE(why.empty()) << why;
}

// A cube at (0.5, 0) for the hand to approach along x, and one out of the way.
struct CubeBeforeTheHand {
  Scene scene = smallScene("sorting-goals", {cube("a", 0.5, 0.0), cube("b", 0.65, 0.25)});
  World world{scene};
  MjDataPtr d = world.makeData();
};

// The tool's x at which the hand, approaching the cube at (0.5, 0) along x with its fingers side
// by side along x, first touches it (searched from 0.40 in `step`s); 0 when it never does.
double firstTouchX(const World& world, mjData* d, TransitPlanner& transit, double step) {
  for (double x = 0.40; x < 0.50; x += step)
    if (!transit.isFree(testing::armAt(world, d, {x, 0.0, kPi / 2}))) return x;
  return 0;
}

// The transit parameters of the widest separation's tests: the presets' clearance, a 2 mm separation.
TransitParams widestSeparation() {
  TransitParams params = plainTransit();
  params.transit_clearance = 0.008;
  params.transit_separation = 0.002;
  params.transit_separation_axis = SeparationAxis::Widest;
  return params;
}

// After a push the fingers touch the cube. The transit first backs off horizontally, away from it,
// to where the arm touches nothing, then lifts: executed in the simulated world, it leaves the cube
// where it was (a straight lift while touching it would drag it along).
TEST(Transit, BacksOffATouchedObjectWithoutMovingIt) {
  const Scene scene = smallScene("sorting-goals", {cube("a", 0.5, 0.0), cube("b", 0.65, 0.25)});
  World world(scene);
  MjDataPtr d = world.makeData();
  TransitPlanner transit(world, plainTransit(), 1);
  transit.setObstacles(world.initialState());
  // Approach the cube's face along x, fingers side by side along x, until the front one touches it.
  const double touch_x = firstTouchX(world, d.get(), transit, 0.001);
  ASSERT_GT(touch_x, 0.0);
  const panda::Joints touching = testing::armAt(world, d.get(), {touch_x, 0.0, kPi / 2});
  State start = world.initialState();
  start.setRobot(touching);
  ASSERT_EQ(world.validity(start, d.get()), Validity::Valid);
  const panda::Joints to = testing::armAt(world, d.get(), {0.55, 0.3, 1.0});
  const auto path = transit.executedPath(touching, to, {});
  ASSERT_TRUE(path.has_value());
  ASSERT_GE(path->size(), 3u);
  // The first move is the back-off: at the same height, ending free.
  setArm(world, d.get(), (*path)[0]);
  const Eigen::Vector3d p0 = tcpPose(world, d.get()).position;
  setArm(world, d.get(), (*path)[1]);
  const Eigen::Vector3d p1 = tcpPose(world, d.get()).position;
  EXPECT_NEAR(p1.z(), p0.z(), 1e-3);
  EXPECT_LT(p1.x(), p0.x());  // away from the cube's face
  EXPECT_TRUE(transit.isFree((*path)[1]));
  SimulatedExecutor executor(scene, start, {}, {}, 1);
  const ExecutionReport r = executor.follow(*path);
  EXPECT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.displaced_object, -1) << r.reason;
  EXPECT_LT(r.max_displacement_m, 1e-4);
}

// With backoff_clearance, a start that the model sees free but 3 mm from a cube's face backs off
// too, away from the face, until nothing beside the hand or under the palm is within the
// clearance; the palm is 5 mm over the cube's top, so the back-off rises at 45 degrees. Without
// the clearance, such a start is the path's first waypoint and nothing more.
TEST(Transit, BacksOffANearObjectWithAClearance) {
  CubeBeforeTheHand cube_scene;
  auto& [scene, world, d] = cube_scene;
  TransitParams params = plainTransit();
  params.transit_clearance = 0.008;
  TransitPlanner cleared(world, params, 1), plain(world, plainTransit(), 1);
  // Near points within the clearance beside the hand.
  const auto near_beside = [&](const panda::Joints& q) {
    world.loadState(world.initialState(), d.get());
    setArm(world, d.get(), q);
    int n = 0;
    for (const World::NearPoint& p : world.robotObjectsWithin(d.get(), params.transit_clearance))
      n += std::abs(p.away[2]) < 0.7 ? 1 : 0;
    return n;
  };
  const auto tool = [&](const panda::Joints& q) { return toolAt(world, d.get(), q); };
  cleared.setObstacles(world.initialState());
  plain.setObstacles(world.initialState());
  const double touch_x = firstTouchX(world, d.get(), plain, 0.0005);
  ASSERT_GT(touch_x, 0.0);
  const panda::Joints near = testing::armAt(world, d.get(), {touch_x - 0.003, 0.0, kPi / 2});
  ASSERT_TRUE(plain.isFree(near));
  ASSERT_GT(near_beside(near), 0);
  EXPECT_TRUE(plain.isClear(near));
  EXPECT_FALSE(cleared.isClear(near));
  EXPECT_EQ(plain.startOf(near).size(), 1u);
  const JointPath start = cleared.startOf(near);
  ASSERT_GE(start.size(), 2u);
  for (const panda::Joints& q : start) EXPECT_TRUE(cleared.isFree(q));
  const Eigen::Vector3d p0 = tool(start.front()), p1 = tool(start.back());
  // Away from the face and up, as much of one as of the other: at least the clearance less the
  // palm's 5 mm, at most the clearance and one step.
  EXPECT_NEAR(p1.z() - p0.z(), p0.x() - p1.x(), 1e-3);
  EXPECT_GT(p1.z(), p0.z() + 0.002);
  EXPECT_LT(p1.z(), p0.z() + 0.008 + params.backoff_step);
  EXPECT_NEAR(p1.y(), p0.y(), 1e-3);
  EXPECT_EQ(near_beside(start.back()), 0);
  world.loadState(world.initialState(), d.get());
  setArm(world, d.get(), start.back());
  for (const World::NearPoint& p : world.robotObjectsWithin(d.get(), params.transit_clearance))
    EXPECT_LT(p.away[2], 0.7) << "still under the palm";
  EXPECT_TRUE(cleared.isClear(start.back()));
  // The same from a start that touches the cube: free first, then on to the clearance.
  const panda::Joints touching = testing::armAt(world, d.get(), {touch_x, 0.0, kPi / 2});
  ASSERT_FALSE(plain.isFree(touching));
  const JointPath freed = plain.startOf(touching), beyond = cleared.startOf(touching);
  ASSERT_GE(freed.size(), 2u);
  ASSERT_GT(beyond.size(), freed.size());
  EXPECT_GT(near_beside(freed.back()), 0);
  EXPECT_EQ(near_beside(beyond.back()), 0);
}

// With backoff_separation, a start whose fingers touch a cube's face first moves straight out of
// that contact, the separation's length, and only then backs off. The palm is 5 mm over the cube's
// top, within the clearance: the separation opens that too, rising at 45 degrees as it moves back
// from the face, and so does the back-off after it. Executed, neither start moves the cube by more
// than the tolerance here; the separated one touches it for at most its first step.
TEST(Transit, SeparatesFromATouchedFaceBeforeBackingOff) {
  CubeBeforeTheHand cube_scene;
  auto& [scene, world, d] = cube_scene;
  TransitParams params = plainTransit();
  params.transit_clearance = 0.008;
  TransitParams separating = params;
  separating.transit_separation = 0.002;
  TransitPlanner plain(world, params, 1), separated(world, separating, 1);
  plain.setObstacles(world.initialState());
  separated.setObstacles(world.initialState());
  const auto tool = [&](const panda::Joints& q) { return toolAt(world, d.get(), q); };
  const double touch_x = firstTouchX(world, d.get(), plain, 0.0005);
  ASSERT_GT(touch_x, 0.0);
  const panda::Joints touching = testing::armAt(world, d.get(), {touch_x, 0.0, kPi / 2});
  const JointPath a = plain.startOf(touching), b = separated.startOf(touching);
  ASSERT_GE(a.size(), 2u);
  ASSERT_GE(b.size(), 3u);
  // Plain: the first step is a whole back-off step. Separated: the separation's length, back from
  // the face (-x) as far as up.
  const Eigen::Vector3d a0 = tool(a[0]), a1 = tool(a[1]);
  EXPECT_GT((a1 - a0).norm(), 0.004);
  const Eigen::Vector3d b0 = tool(b[0]), b1 = tool(b[1]);
  EXPECT_NEAR((b1 - b0).norm(), separating.transit_separation, 2e-4);
  EXPECT_NEAR(b1.x() - b0.x(), -separating.transit_separation * M_SQRT1_2, 2e-4);
  EXPECT_NEAR(b1.z() - b0.z(), separating.transit_separation * M_SQRT1_2, 2e-4);
  EXPECT_NEAR(b1.y(), b0.y(), 2e-4);
  EXPECT_TRUE(separated.isFree(b[1]));
  EXPECT_TRUE(separated.isClear(b.back()));
  // Then the back-off as before: up as far as away.
  const Eigen::Vector3d b2 = tool(b.back());
  EXPECT_GT(b2.z() - b1.z(), 0.001);
  EXPECT_NEAR(b2.z() - b1.z(), b1.x() - b2.x(), 1e-3);
  State start = world.initialState();
  start.setRobot(touching);
  std::vector<ExecutionReport> reports;
  for (const JointPath* path : {&a, &b}) {
    SimulatedExecutor executor(scene, start, {}, {}, 1);
    reports.push_back(executor.follow(*path));
    EXPECT_TRUE(reports.back().ok) << reports.back().reason;
    EXPECT_EQ(reports.back().displaced_object, -1) << reports.back().reason;
  }
  EXPECT_LE(reports[1].robot_object_contacts, 1);
  EXPECT_LE(reports[1].max_displacement_m, reports[0].max_displacement_m);
}

// widestOpening: the axis that opens the least-opened of a set of contacts fastest.
TEST(Transit, WidestOpeningIsTheAxisOfTheSmallestConeAroundTheNormals) {
  using V = Eigen::Vector3d;
  const auto at = [](double deg) { return V(std::cos(deg * kPi / 180), std::sin(deg * kPi / 180), 0); };
  const auto one = widestOpening({V::UnitX()});
  EXPECT_TRUE(one.first.isApprox(V::UnitX()));
  EXPECT_NEAR(one.second, 1.0, 1e-12);
  EXPECT_EQ(widestOpening({}).second, -1.0);
  // Two faces at a right angle: their bisector, 45 degrees from each.
  const auto corner = widestOpening({V::UnitX(), V::UnitY()});
  EXPECT_TRUE(corner.first.isApprox(V(1, 1, 0).normalized()));
  EXPECT_NEAR(corner.second, M_SQRT1_2, 1e-12);
  // A face, the top and a side face: the cube's corner diagonal, at acos(1/sqrt 3) from each.
  const auto three = widestOpening({-V::UnitX(), V::UnitZ(), V::UnitY()});
  EXPECT_TRUE(three.first.isApprox(V(-1, 1, 1).normalized()));
  EXPECT_NEAR(three.second, 1 / std::sqrt(3.0), 1e-12);
  // Pinched between opposite faces: no direction opens both.
  EXPECT_LE(widestOpening({V::UnitX(), -V::UnitX()}).second, 1e-12);
  // Two near-equal normals and one 85 degrees away: their sum leans to the pair, 57.5 degrees
  // from the lone one, past 45; the widest axis is halfway, at 42.5 from both ends.
  const std::vector<V> skewed = {at(0), at(5), at(85)};
  const V sum = (skewed[0] + skewed[1] + skewed[2]).normalized();
  EXPECT_LT(sum.dot(skewed[2]), M_SQRT1_2);
  const auto widest = widestOpening(skewed);
  EXPECT_TRUE(widest.first.isApprox(at(42.5), 1e-9));
  EXPECT_NEAR(widest.second, std::cos(42.5 * kPi / 180), 1e-12);
}

// With the widest separation the separation opens the fingers' contact on the cube's face, and, where
// the palm is within the clearance over the cube's top (5 mm, within the presets' 8 mm), that too:
// the widest axis of the face's normal and straight up, 45 degrees up and back (the executor's box
// may be taller than the model's). With a clearance of 4 mm the palm does not count, and the
// separation is level, straight out of the face. Executed, neither moves the cube.
TEST(Transit, WidestSeparationOpensTheTouchedFaceAndThePalmsClearance) {
  CubeBeforeTheHand cube_scene;
  auto& [scene, world, d] = cube_scene;
  for (const double clearance : {0.008, 0.004}) {
    SCOPED_TRACE(clearance);
    TransitParams params = widestSeparation();
    params.transit_clearance = clearance;
    TransitPlanner transit(world, params, 1);
    transit.setObstacles(world.initialState());
    const double touch_x = firstTouchX(world, d.get(), transit, 0.0005);
    ASSERT_GT(touch_x, 0.0);
    const panda::Joints touching = testing::armAt(world, d.get(), {touch_x, 0.0, kPi / 2});
    const JointPath path = transit.startOf(touching);
    ASSERT_GE(path.size(), 2u);
    const Eigen::Vector3d move = toolAt(world, d.get(), path[1]) - toolAt(world, d.get(), path[0]);
    const double up = clearance > 0.005 ? M_SQRT1_2 : 0.0, back = clearance > 0.005 ? M_SQRT1_2 : 1.0;
    EXPECT_NEAR(move.x(), -back * params.transit_separation, 2e-4);
    EXPECT_NEAR(move.y(), 0.0, 2e-4);
    EXPECT_NEAR(move.z(), up * params.transit_separation, 2e-4);
    EXPECT_TRUE(transit.isFree(path[1]));
    State start = world.initialState();
    start.setRobot(touching);
    SimulatedExecutor executor(scene, start, {}, {}, 1);
    const ExecutionReport report = executor.follow(path);
    EXPECT_TRUE(report.ok) << report.reason;
    EXPECT_LE(report.robot_object_contacts, 1);
    EXPECT_LT(report.max_displacement_m, 2e-4);
  }
}

// After a push the fingers often rest in a gap between boxes: here the leading finger touches the
// cube and a second cube lies 1 mm behind the hand. Straight out of the touched face for the
// separation's 2 mm would run into it (the sum's separation, 45 degrees up and back, too);
// The widest separation opens the face by a shorter move that comes no nearer the second cube than
// half its gap, and touches neither on the way; executed, neither moves.
TEST(Transit, WidestSeparationFitsTheGapBehindTheFingers) {
  // How far the trailing finger is from the second cube (object 1).
  const auto gapTo = [](const World& world, mjData* d, const panda::Joints& q) {
    setArm(world, d, q);
    const int finger = mj_name2id(world.model(), mjOBJ_GEOM, "finger_right");
    const int second = mj_name2id(world.model(), mjOBJ_GEOM, "obj1_geom");
    double gap = 1.0;
    for (const World::NearPoint& p : world.robotObjectsWithin(d, 0.2))
      if (p.robot_geom == finger && p.object_geom == second) gap = std::min(gap, p.gap);
    return gap;
  };
  // Where the hand touches the first cube, and how far it is from a second one at x = 0.3.
  double touch_x = 0, shift = 0;
  {
    const Scene far = smallScene("sorting-goals", {cube("a", 0.5, 0.0), cube("c", 0.3, 0.0)});
    World world(far);
    MjDataPtr d = world.makeData();
    TransitPlanner transit(world, plainTransit(), 1);
    transit.setObstacles(world.initialState());
    touch_x = firstTouchX(world, d.get(), transit, 0.0005);
    ASSERT_GT(touch_x, 0.0);
    world.loadState(world.initialState(), d.get());
    const double gap = gapTo(world, d.get(), testing::armAt(world, d.get(), {touch_x, 0.0, kPi / 2}));
    ASSERT_GT(gap, 0.002);
    ASSERT_LT(gap, 0.19);
    shift = gap - 0.001;
  }
  const Scene scene = smallScene("sorting-goals", {cube("a", 0.5, 0.0), cube("c", 0.3 + shift, 0.0)});
  World world(scene);
  MjDataPtr d = world.makeData();
  const TransitParams params = widestSeparation();
  TransitPlanner transit(world, params, 1);
  transit.setObstacles(world.initialState());
  world.loadState(world.initialState(), d.get());
  const panda::Joints touching = testing::armAt(world, d.get(), {touch_x, 0.0, kPi / 2});
  ASSERT_FALSE(transit.isFree(touching));
  ASSERT_NEAR(gapTo(world, d.get(), touching), 0.001, 2e-4);
  const JointPath path = transit.startOf(touching);
  ASSERT_GE(path.size(), 2u);  // the separation, then a back-off where one clears the arm
  const Eigen::Vector3d p0 = toolAt(world, d.get(), path[0]);
  const Eigen::Vector3d move = toolAt(world, d.get(), path[1]) - p0;
  // Out of the face and up from the palm over the second cube (45 degrees), a quarter of the
  // separation's length: the longest that keeps within half the gap behind (a steeper 2 mm move
  // that opened the face at a quarter of its speed dragged the cube 1 mm).
  EXPECT_NEAR(move.x(), -M_SQRT1_2 * params.transit_separation / 4, 5e-5);
  EXPECT_NEAR(move.y(), 0.0, 5e-5);
  EXPECT_NEAR(move.z(), M_SQRT1_2 * params.transit_separation / 4, 5e-5);
  EXPECT_TRUE(transit.isFree(path[1]));
  EXPECT_GT(gapTo(world, d.get(), path[1]), 0.0004);
  // The sum's separation would have touched the second cube: its start does not separate.
  TransitParams sum = params;
  sum.transit_separation_axis = SeparationAxis::Sum;
  TransitPlanner summed(world, sum, 1);
  summed.setObstacles(world.initialState());
  const JointPath plain = summed.startOf(touching);
  ASSERT_GE(plain.size(), 2u);
  EXPECT_GT((toolAt(world, d.get(), plain[1]) - p0).norm(), 0.004) << "a back-off step, not a 2 mm separation";
  for (size_t k = 2; k < path.size(); ++k) EXPECT_TRUE(transit.segmentFree(path[k - 1], path[k], 1e-4)) << k;
  State start = world.initialState();
  start.setRobot(touching);
  SimulatedExecutor executor(scene, start, {}, {}, 1);
  const ExecutionReport report = executor.follow(path);
  EXPECT_TRUE(report.ok) << report.reason;
  EXPECT_LT(report.max_displacement_m, 2e-4);
}

// The palm's lowest point, its reach along +y and its centre's x, for the arm in d.
struct PalmExtent {
  double low, y_reach, x;
};
PalmExtent palmExtent(const World& world, const mjData* d) {
  const int palm = mj_name2id(world.model(), mjOBJ_GEOM, "hand_palm");
  const mjtNum up[3] = {0, 0, 1}, side[3] = {0, 1, 0};
  const mjtNum* mat = d->geom_xmat + 9 * palm;
  const mjtNum* half = world.model()->geom_size + 3 * palm;
  return {d->geom_xpos[3 * palm + 2] - boxHalfExtentAlong(mat, half, up),
          d->geom_xpos[3 * palm + 1] + boxHalfExtentAlong(mat, half, side), d->geom_xpos[3 * palm]};
}

// With transit_contact_margin, a free start whose palm is just past a box's top edge in the model (0.5 mm
// above its top, 2 mm beside it: a sideways separating axis, so not under the palm) counts the box
// as under it and rises at 45 degrees as it moves away; without the margin it backs off level.
// The executor's box is 2.5 mm nearer and 0.6 mm taller (the real suite's observation noise and
// size spread), so the palm rests on its edge: the level back-off drags it, the rise does not.
TEST(Transit, ContactMarginRisesFromABoxThePalmMayRestOn) {
  const Pose2 hand{0.45, 0.0, kPi / 2};
  // The palm's lowest point and how far it reaches towards +y, for the hand at `hand`.
  double palm_low = 0, palm_y = 0, palm_x = 0;
  {
    const Scene empty = smallScene("sorting-goals", {cube("far", 0.65, 0.3)});
    World world(empty);
    MjDataPtr d = world.makeData();
    ASSERT_GE(mj_name2id(world.model(), mjOBJ_GEOM, "hand_palm"), 0);
    setArm(world, d.get(), testing::armAt(world, d.get(), hand));
    const PalmExtent palm = palmExtent(world, d.get());
    palm_low = palm.low;
    palm_y = palm.y_reach;
    palm_x = palm.x;
  }
  const auto box = [&](double gap, double height) {
    ObjectSpec o = cube("edge", palm_x, palm_y + gap + 0.025);
    o.size_z = height;
    return o;
  };
  const Scene model = smallScene("sorting-goals", {box(0.002, palm_low - 0.0005), cube("far", 0.65, 0.3)});
  Scene truth = model;
  truth.objects[0] = box(-0.0005, palm_low - 0.0005 + 0.0006);
  World world(model);
  MjDataPtr d = world.makeData();
  world.loadState(world.initialState(), d.get());
  const panda::Joints from = testing::armAt(world, d.get(), hand);
  // The model's palm: the box within the margin, its separating axis sideways.
  setArm(world, d.get(), from);
  const int palm = mj_name2id(world.model(), mjOBJ_GEOM, "hand_palm");
  bool beside = false;
  for (const World::NearPoint& p : world.robotObjectsWithin(d.get(), 0.003))
    if (p.robot_geom == palm) beside = std::abs(p.away[2]) < 0.1 && p.away[1] < -0.9 && p.gap > 0.0015;
  ASSERT_TRUE(beside);
  std::vector<ExecutionReport> reports;
  for (const double margin : {0.0, 0.003}) {
    SCOPED_TRACE(margin);
    TransitParams params = widestSeparation();
    params.transit_contact_margin = margin;
    TransitPlanner transit(world, params, 1);
    transit.setObstacles(world.initialState());
    ASSERT_TRUE(transit.isFree(from));
    const JointPath path = transit.startOf(from);
    ASSERT_GE(path.size(), 2u);
    const Eigen::Vector3d move = toolAt(world, d.get(), path[1]) - toolAt(world, d.get(), path[0]);
    EXPECT_LT(move.y(), -0.0004) << "away from the box";
    if (margin > 0)
      EXPECT_NEAR(move.z(), std::hypot(move.x(), move.y()), 2e-4) << "45 degrees up";
    else
      EXPECT_NEAR(move.z(), 0.0, 2e-4) << "level";
    State start(2);
    start.setRobot(from);
    start.setObject(0, {truth.objects[0].pose.x, truth.objects[0].pose.y, 0.0});
    start.setObject(1, {0.65, 0.3, 0.0});
    SimulatedExecutor executor(truth, start, {}, {}, 1);
    reports.push_back(executor.follow(path));
  }
  EXPECT_GT(reports[0].robot_object_contacts, 0) << "the executor's palm rests on the box";
  EXPECT_LT(reports[1].max_displacement_m, 2e-4);
  EXPECT_GT(reports[0].max_displacement_m, 5 * reports[1].max_displacement_m);
  std::printf("level back-off moved the box %.2f mm, the rise %.2f mm\n", 1000 * reports[0].max_displacement_m,
              1000 * reports[1].max_displacement_m);
}

// With transit_contact_margin, a start that the model sees clear, nothing beside the hand and the palm
// 2.4 mm over a box's top (within the margin: the executor's box may be that much taller), first
// lifts the palm off it; without the margin the path leaves from the start as it is. Where the
// path is a straight joint-space line (no lift-move-descend: its IK failed, as it does at the
// table's edge) the executor's box, 2.5 mm taller, is dragged by the palm; lifted first, it stays.
TEST(Transit, ContactMarginLiftsThePalmOffABoxTopFirst) {
  CubeBeforeTheHand cube_scene;
  double palm_low = 0, touch_x = 0;
  {
    auto& [scene, world, d] = cube_scene;
    TransitPlanner transit(world, plainTransit(), 1);
    transit.setObstacles(world.initialState());
    touch_x = firstTouchX(world, d.get(), transit, 0.0005);
    ASSERT_GT(touch_x, 0.0);
    setArm(world, d.get(), testing::armAt(world, d.get(), {touch_x, 0.0, kPi / 2}));
    palm_low = palmExtent(world, d.get()).low;
  }
  // The front finger 10 mm from the cube's face, beyond the clearance; the palm over the cube.
  ObjectSpec low = cube("a", 0.5, 0.0), tall = low;
  low.size_z = palm_low - 0.0024;
  tall.size_z = palm_low + 0.0001;
  const Scene model = smallScene("sorting-goals", {low, cube("b", 0.65, 0.25)});
  Scene truth = model;
  truth.objects[0] = tall;
  World world(model);
  MjDataPtr d = world.makeData();
  world.loadState(world.initialState(), d.get());
  const panda::Joints from = testing::armAt(world, d.get(), {touch_x - 0.010, 0.0, kPi / 2});
  const panda::Joints to = testing::armAt(world, d.get(), {0.40, -0.2, 1.0});
  std::vector<ExecutionReport> reports;
  for (const double margin : {0.0, 0.003}) {
    SCOPED_TRACE(margin);
    TransitParams params = widestSeparation();
    params.transit_contact_margin = margin;
    params.lift_move_descend = false;
    TransitPlanner transit(world, params, 1);
    transit.setObstacles(world.initialState());
    ASSERT_TRUE(transit.isClear(from));
    const JointPath& start = transit.startOf(from);
    if (margin == 0) {
      EXPECT_EQ(start.size(), 1u);
    } else {
      ASSERT_GE(start.size(), 2u);
      const Eigen::Vector3d move = toolAt(world, d.get(), start[1]) - toolAt(world, d.get(), start[0]);
      EXPECT_NEAR(move.z(), params.transit_separation, 2e-4) << "straight up";
      EXPECT_NEAR(std::hypot(move.x(), move.y()), 0.0, 2e-4);
    }
    const auto path = transit.executedPath(from, to, {});
    ASSERT_TRUE(path.has_value());
    State start_state(2);
    start_state.setRobot(from);
    start_state.setObject(0, {0.5, 0.0, 0.0});
    start_state.setObject(1, {0.65, 0.25, 0.0});
    SimulatedExecutor executor(truth, start_state, {}, {}, 1);
    reports.push_back(executor.follow(*path));
  }
  EXPECT_GT(reports[0].max_displacement_m, 0.002) << "the palm drags the executor's box";
  EXPECT_LT(reports[1].max_displacement_m, 2e-4);
}

// The arm as a push left it when the full executor's servo held joint 6 short of its limit while the
// other joints went on (sim sorting with goals, seed 18, build 6b10f67): the tool 6.3 mm up, tilted
// 0.068 rad, the palm in the box it pushed. The seeded IK cannot put the tool upright above that
// point within the limits, so neither the back-off nor the straight lift starts from there, and
// without transit_upright_recovery every transit (every root of every later cycle) fails. With it, one
// joint-space line to the upright tool, higher and nearer the base, free at its end and well
// inside every limit, touching nothing but that box on the way.
TEST(Transit, UprightRecoveryLeavesAHandTiltedAtAJointLimit) {
  ObjectSpec pushed = cube("obj0", 0.41975409559149524, 0.04548316855442012, 0.8738349594350936);
  pushed.size_x = 0.05014090768182007, pushed.size_y = 0.04890169230523729, pushed.size_z = 0.04942600737806234;
  const Scene scene = smallScene("sorting-goals", {pushed});
  World world(scene);
  MjDataPtr d = world.makeData();
  const panda::Joints tilted = {0.5845560194234917,  0.8663431383067459, -0.5925674045894213, -1.8432812251737158,
                                -2.3869842221620696, 3.7448580642002627, -1.0031069348885138};
  State start = world.initialState();
  start.setRobot(tilted);
  world.loadState(start, d.get());
  ASSERT_EQ(world.collideRobot(d.get()).touched_objects, std::vector<int>{0});
  TransitionFunction gamma(world);
  ASSERT_NE(gamma.startError(d.get(), start), "") << "the tool is off the manifold";
  const Eigen::Vector3d before = toolAt(world, d.get(), tilted);
  for (const bool recovery : {false, true}) {
    SCOPED_TRACE(recovery);
    TransitParams params = widestSeparation();
    params.transit_contact_margin = 0.008;
    params.transit_line_refinement = 4;
    params.transit_upright_recovery = recovery;
    TransitPlanner transit(world, params, 1);
    transit.setObstacles(start);
    ASSERT_FALSE(transit.isFree(tilted));
    const JointPath path = transit.startOf(tilted);
    if (!recovery) {
      EXPECT_TRUE(path.empty());
      continue;
    }
    ASSERT_EQ(path.size(), 2u);
    const panda::Joints& end = path.back();
    EXPECT_TRUE(transit.isFree(end));
    for (int j = 0; j < panda::kDof; ++j) {
      EXPECT_GE(end[j], panda::kJointLower[j] + 0.05 - 1e-9) << "joint " << j + 1;
      EXPECT_LE(end[j], panda::kJointUpper[j] - 0.05 + 1e-9) << "joint " << j + 1;
    }
    // Upright: on the manifold's orientation, a little higher, drawn in towards the base.
    const Eigen::Vector3d after = toolAt(world, d.get(), end);
    EXPECT_GT(after.z(), before.z() + 0.005);
    EXPECT_LT(std::hypot(after.x(), after.y()), std::hypot(before.x(), before.y()) + 1e-3);
    setArm(world, d.get(), end);
    EXPECT_LT(tcpPose(world, d.get()).tilt(), 0.01);
    // From there a transit goes on as usual: to a root across the table.
    const panda::Joints root = testing::armAt(world, d.get(), {0.6, -0.2, 0.0});
    EXPECT_TRUE(transit.plan(tilted, root).has_value());
  }
}

// ExistsPath's answer for a root is a witness checked at the planning resolution only (a free
// straight line costs about length / check_resolution checks, not four times that); the chosen
// tree's refine() makes it fit to execute: free when re-checked ten times finer than it was built.
TEST(Transit, WitnessIsCheckedCoarselyAndRefinedDensely) {
  GeneratorOptions options;
  options.setup = "sim";
  options.num_objects = 20;
  World world(generateScene("relocating", 1, options));
  MjDataPtr d = world.makeData();
  const State start = world.initialState();
  TransitPlanner transit(world, plainTransit(), 3);
  transit.setObstacles(start);
  ASSERT_TRUE(transit.isFree(start.robot()));
  const TransitParams params = plainTransit();
  Rng rng(7);
  int straight = 0, searched = 0;
  for (int attempt = 0; attempt < 400 && (straight < 3 || searched < 3); ++attempt) {
    const Pose2 pose = sampleToolPoseNear(start.object(uniformIndex(rng, world.numObjects())), {}, rng);
    if (!world.onTable(pose.x, pose.y)) continue;
    const auto root = solvePlanarIk(world, d.get(), pose, world.scene().robot.push_height, start.robot(), rng);
    if (!root || !transit.isFree(*root)) continue;
    const long before = transit.collisionChecks();
    const auto witness = transit.plan(start.robot(), *root);
    if (!witness) continue;
    const long checks = transit.collisionChecks() - before;
    for (size_t k = 1; k < witness->size(); ++k)
      EXPECT_TRUE(transit.segmentFree((*witness)[k - 1], (*witness)[k], params.check_resolution)) << k;
    if (witness->size() == 2) {
      ++straight;
      const double length = jointPathLength(*witness);
      EXPECT_LE(checks, std::ceil(length / params.check_resolution) + 2) << "a straight line of " << length << " rad";
    } else {
      ++searched;
    }
    const auto refined = transit.refine(start.robot(), *witness);
    ASSERT_TRUE(refined.has_value());
    EXPECT_EQ(refined->front(), start.robot());
    EXPECT_EQ(refined->back(), *root);
    for (size_t k = 1; k < refined->size(); ++k)
      EXPECT_TRUE(transit.segmentFree((*refined)[k - 1], (*refined)[k], params.final_check_resolution / 10)) << k;
  }
  EXPECT_GE(straight, 1);
  EXPECT_GE(searched, 1);
}

// contact_penalty keeps, of an expansion's rollouts, one that touches less: over one forest grown
// to S_max in a cluttered scene, the edges kept make fewer concurrent contacts on average.
TEST(Planner, ContactPenaltyKeepsEdgesWithFewerContacts) {
  const Scene scene = relocatingScene();
  const auto task = makeTask(scene);
  World world(scene);
  const auto meanPairs = [&](double penalty) {
    ParamSet p = plannerParams("kdrrf", "relocating");
    p.set("progress", "1000");  // no progress ends the cycle: the forest grows to S_max
    p.set("max_forest_size", "60");
    p.set("contact_penalty", fmt::format("{}", penalty));
    ForestPlanner planner(world, *task, p, 5);
    PlanningClock clock;
    EXPECT_TRUE(planner.plan(world.initialState(), planningBudget(clock, 120)).has_value());
    const CycleStats& st = planner.stats();
    const int nodes = st.forest_size - static_cast<int>(st.tree_sizes.size());  // edges: non-root nodes
    EXPECT_GT(nodes, 20);
    return static_cast<double>(st.edge_contact_pairs) / std::max(nodes, 1);
  };
  const double plain = meanPairs(0), penalized = meanPairs(1000);
  EXPECT_GT(plain, 0.0) << "no edge touched anything: the scene tests nothing";
  EXPECT_LT(penalized, plain);
}

// At S_max without progress the segment ends at the forest's best leaf (Alg. 4), or with
// forest_limit_node = best at its best node of all, leaf or not.
TEST(Planner, TheForestLimitEndsAtTheBestLeafOrTheBestNode) {
  const Scene scene = relocatingScene();
  const auto task = makeTask(scene);
  World world(scene);
  for (const char* choice : {"leaf", "best"}) {
    SCOPED_TRACE(choice);
    ParamSet p = plannerParams("kdrrf", "relocating");
    p.set("progress", "1000");  // no progress ends the cycle: the forest grows to S_max
    p.set("max_forest_size", "60");
    p.set("forest_limit_node", choice);
    ForestPlanner planner(world, *task, p, 5);
    PlanningClock clock;
    const auto segment = planner.plan(world.initialState(), planningBudget(clock, 120));
    ASSERT_TRUE(segment.has_value());
    EXPECT_EQ(segment->reason, SegmentReason::ForestLimit);
    const Forest& f = planner.forest();
    const int chosen = std::string(choice) == "best" ? f.bestNode() : f.bestLeaf();
    ASSERT_GE(chosen, 0);
    EXPECT_EQ(segment->predicted_heuristic, f.node(chosen).heuristic);
    EXPECT_EQ(segment->controls.size(), static_cast<size_t>(f.node(chosen).depth));
    double lowest = 1e9;
    for (int i = 0; i < f.size(); ++i)
      if (f.node(i).parent >= 0 && (std::string(choice) == "best" || f.node(i).children == 0))
        lowest = std::min(lowest, f.node(i).heuristic);
    EXPECT_EQ(segment->predicted_heuristic, lowest);
  }
}

// The transit roots (trees 1 on; tree 0 is rooted at the current state) of kdrrf's first forest
// from the scene's start, grown to S_max = 30 so that every tree gets its root, for four planner
// seeds, with parameter `name` set to `value`.
std::vector<State> firstForestRoots(const World& world, const Task& task, const std::string& name,
                                    const std::string& value, const std::optional<State>& start = std::nullopt,
                                    const std::vector<std::uint64_t>& seeds = {3, 5, 7, 9}) {
  std::vector<State> roots;
  for (std::uint64_t seed : seeds) {
    ParamSet p = plannerParams("kdrrf", world.scene().task.type);
    p.set("progress", "1000");
    p.set("max_forest_size", "30");
    p.set(name, value);
    ForestPlanner planner(world, task, p, seed);
    PlanningClock clock;
    EXPECT_TRUE(planner.plan(start ? *start : world.initialState(), planningBudget(clock, 120)).has_value());
    const Forest& f = planner.forest();
    for (int t = 1; t < f.numTrees(); ++t) roots.push_back(f.node(f.root(t)).state);
  }
  EXPECT_GE(roots.size(), 8u);
  return roots;
}

// no_transit_progress lowers p for the tree that needs no transit only: over a whole run, every
// cycle that ended on progress behind a transit made more than p, every one from where the hand was
// more than its share of p, and some of those less than p (the lower bar was what ended them).
TEST(Planner, NoTransitProgressLowersTheBarForTheCurrentStatesTreeOnly) {
  const Scene scene = sortingScene();
  const double p = 0.002;  // small, so that many cycles end on progress in this small scene
  for (const double share : {1.0, 0.2}) {
    SCOPED_TRACE(share);
    const PlannedRun run =
        runOn(scene, "kdrrf", 3, 120, {fmt::format("progress={}", p), fmt::format("no_transit_progress={}", share)});
    ASSERT_TRUE(run.result.success) << run.result.message;
    int below_p = 0, progress_cycles = 0;
    for (const CycleRecord& c : run.result.cycles) {
      if (c.reason != "progress") continue;
      ++progress_cycles;
      const double made = c.stats.heuristic_start - c.heuristic_predicted;
      EXPECT_GT(made, c.transit ? p : share * p) << "cycle " << c.cycle;
      below_p += !c.transit && made <= p;
    }
    EXPECT_GT(progress_cycles, 0);
    if (share < 1) {
      EXPECT_GT(below_p, 0);
    }
  }
}

// root_joint_margin keeps every sampled root's arm that far inside each joint limit; the default
// (the IK solver's 1 mrad) lets roots come closer, which is what the option is for.
TEST(Planner, RootJointMarginKeepsRootsInsideTheLimits) {
  const Scene scene = relocatingScene();
  const auto task = makeTask(scene);
  World world(scene);
  constexpr double kMargin = 0.7;
  // The smallest distance of any transit root's joint to its limit.
  const auto closest = [&](const std::string& margin) {
    double nearest = 1e9;
    for (const State& root : firstForestRoots(world, *task, "root_joint_margin", margin)) {
      const panda::Joints q = root.robot();
      for (int j = 0; j < panda::kDof; ++j)
        nearest = std::min({nearest, q[j] - panda::kJointLower[j], panda::kJointUpper[j] - q[j]});
    }
    return nearest;
  };
  EXPECT_LT(closest("0.001"), kMargin) << "no default root came near a limit: the scene tests nothing";
  EXPECT_GE(closest(fmt::format("{}", kMargin)), kMargin - 1e-12);  // clamped to the margin, up to rounding
}

// With transit_clearance, no transit root has an object beside the arm within the clearance, where
// roots without it come nearer (the descent onto such a root brushes a box that is a little
// larger, or nearer, than the model has it).
TEST(Planner, TransitClearanceKeepsRootsClearOfObjects) {
  const Scene scene = sortingGoalsScene();
  const auto task = makeTask(scene);
  World world(scene);
  MjDataPtr d = world.makeData();
  constexpr double kClearance = 0.01;
  // The smallest gap beside the arm at any transit root.
  const auto nearest_gap = [&](const std::string& clearance) {
    double nearest = 1e9;
    for (const State& root : firstForestRoots(world, *task, "transit_clearance", clearance)) {
      world.loadState(root, d.get());
      for (const World::NearPoint& n : world.robotObjectsWithin(d.get(), 0.05))
        if (std::abs(n.away[2]) <= M_SQRT1_2) nearest = std::min(nearest, n.gap);
    }
    return nearest;
  };
  EXPECT_LT(nearest_gap("0"), kClearance) << "no root came near an object without the clearance: the scene tests nothing";
  EXPECT_GE(nearest_gap(fmt::format("{}", kClearance)), kClearance);
}

// With the wrist near its limit, the yaw nearest the tool's can lie past it: the root's IK then
// winds the wrist most of a turn the other way (and the transit with it). root_yaw=wrist takes the
// other, equivalent yaw there, so no root turns the wrist by half a turn or more.
TEST(Planner, RootYawWristSparesTheWristTheLongWayRound) {
  const Scene scene = relocatingScene();
  const auto task = makeTask(scene);
  World world(scene);
  State start = world.initialState();
  panda::Joints q = start.robot();
  q[6] = panda::kJointUpper[6] - 0.1;  // the hand turned about its axis: still on the manifold
  // (16 first forests: with `tool`, 7 of their roots wind the wrist 4.1-5.4 rad; with `wrist` at
  // most 1.9.)
  start.setRobot(q);
  {
    MjDataPtr d = world.makeData();
    ASSERT_EQ(world.validity(start, d.get()), Validity::Valid);
  }
  const auto largest_turn = [&](const std::string& choice) {
    double largest = 0;
    for (const State& root : firstForestRoots(world, *task, "root_yaw", choice, start,
                                              {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16}))
      largest = std::max(largest, std::abs(root.robot()[6] - q[6]));
    return largest;
  };
  EXPECT_GT(largest_turn("tool"), kPi) << "no root wound the wrist the long way: the scene tests nothing";
  EXPECT_LT(largest_turn("wrist"), kPi);
}

// The controls of an extracted segment, replayed from its root in the planner's model, give the
// predicted node states bit for bit; and the unperturbed executor observes exactly the prediction.
TEST(Planner, ExtractedControlsReplayBitForBit) {
  const Scene scene = relocatingScene();
  const auto task = makeTask(scene);
  World world(scene);
  ForestPlanner planner(world, *task, plannerParams("kdrrf", "relocating"), 11);
  PlanningClock clock;
  const auto segment = planner.plan(world.initialState(), planningBudget(clock, 60));
  ASSERT_TRUE(segment.has_value());
  ASSERT_FALSE(segment->controls.empty());
  MjDataPtr d = world.makeData();
  State q = segment->root;
  for (size_t k = 0; k < segment->controls.size(); ++k) {
    const TransitionResult r = planner.transition()(d.get(), q, segment->controls[k], segment->control_duration);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.state, segment->predicted[k]) << "control " << k;
    q = r.state;
  }
  SimulatedExecutor executor(scene, world.initialState(), planner.transition().params(), {}, 1);
  ASSERT_TRUE(executor.follow(segment->transit).ok);
  ASSERT_TRUE(executor.execute(segment->controls, segment->control_duration).ok);
  const State observed = executor.observe();
  for (int i = 0; i < world.numObjects(); ++i) EXPECT_EQ(observed.object(i), segment->predicted.back().object(i));
  EXPECT_EQ(observed.robot(), segment->predicted.back().robot());
}

TEST(Planner, SameSeedSameResult) {
  const Scene scene = sortingGoalsScene();
  const PlannedRun a = runOn(scene, "kdrrf", 5, 120), b = runOn(scene, "kdrrf", 5, 120);
  ASSERT_TRUE(a.result.success && b.result.success);
  EXPECT_EQ(a.result.num_actions, b.result.num_actions);
  EXPECT_EQ(a.result.final_state, b.result.final_state);
  ASSERT_EQ(a.result.cycles.size(), b.result.cycles.size());
  for (size_t k = 0; k < a.result.cycles.size(); ++k) {
    EXPECT_EQ(a.result.cycles[k].controls, b.result.cycles[k].controls);
    EXPECT_EQ(a.result.cycles[k].transit_path, b.result.cycles[k].transit_path);
  }
}

// Steered controls head for q_rand's tool at the speed bound when it is far, and never beyond it:
// with every control steered, the run still solves the task, every executed twist is inside the
// bounds, and some sit exactly on the linear bound, which uniform sampling would never give.
TEST(Planner, SteeredControlsStayInsideTheSpeedBounds) {
  const Scene scene = relocatingScene();
  const PlannedRun run =
      runOn(scene, "kdrrf", 6, 120, {"controls=3", "steered_controls=3", "max_linear_speed=0.05"});
  ASSERT_TRUE(run.result.success) << toString(run.result.outcome);
  int on_bound = 0, total = 0;
  for (const CycleRecord& c : run.result.cycles)
    for (const Twist2& v : c.controls) {
      ++total;
      EXPECT_LE(std::abs(v.vx), 0.05);
      EXPECT_LE(std::abs(v.vy), 0.05);
      EXPECT_LE(std::abs(v.omega), 1.0);
      if (std::max(std::abs(v.vx), std::abs(v.vy)) > 0.05 - 1e-12) ++on_bound;
    }
  EXPECT_GT(total, 0);
  EXPECT_GT(on_bound, 0);
}

// With N_tree = 1 and no transit motions the kdRRF engine is dhRRT.
TEST(Planner, SingleTreeWithoutTransitIsDhrrt) {
  const Scene scene = relocatingScene();
  const PlannedRun kd = runOn(scene, "kdrrf", 9, 120, {"trees=1", "transit=false"});
  const PlannedRun dh = runOn(scene, "dhrrt", 9, 120);
  ASSERT_TRUE(kd.result.success);
  ASSERT_TRUE(dh.result.success);
  EXPECT_EQ(kd.result.num_actions, dh.result.num_actions);
  EXPECT_EQ(kd.result.final_state, dh.result.final_state);
  ASSERT_EQ(kd.result.cycles.size(), dh.result.cycles.size());
  for (size_t k = 0; k < kd.result.cycles.size(); ++k) EXPECT_EQ(kd.result.cycles[k].controls, dh.result.cycles[k].controls);
  EXPECT_EQ(kd.result.num_transit_motions, 0);
}

// A planner whose only tree is the current state's cannot grow from a state no push starts from:
// plan() says why at once instead of failing expansions until the budget ends. Here no state is
// startable (the manipulability threshold above the arm's); kdRRF, with its other roots, plans on.
TEST(Planner, WithNoOtherRootAStateNoPushStartsFromIsRefused) {
  const Scene scene = relocatingScene();
  const auto task = makeTask(scene);
  World world(scene);
  for (const std::string name : {"dhrrt", "kdrrf"}) {
    SCOPED_TRACE(name);
    ParamSet params = plannerParams(name, "relocating");
    params.set("min_manipulability", "1");
    ForestPlanner planner(world, *task, params, 1);
    int polls = 0;
    const TerminationCondition ptc = [&] { return ++polls > 200; };
    if (name == "dhrrt") {
      try {
        planner.plan(world.initialState(), ptc);
        ADD_FAILURE() << "dhrrt planned from a state no push starts from";
      } catch (const UnstartableState& e) {
        EXPECT_NE(std::string(e.what()).find("manipulability"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("below threshold 1"), std::string::npos) << e.what();
      }
      EXPECT_LE(polls, 1);
      continue;
    }
    EXPECT_FALSE(planner.plan(world.initialState(), ptc).has_value());
    EXPECT_GT(planner.stats().expansions, 0);
    EXPECT_EQ(planner.stats().failed_expansions, planner.stats().expansions);
  }
}

// kdRRF at a state no push can start from grows nothing from the current state's tree; where a
// cycle's root attempts all failed, it samples roots again (the paper's unbounded "while True")
// instead of failing expansions until the budget ends.
TEST(Planner, KdrrfSamplesRootsAgainWhereNothingCanGrow) {
  const Scene scene = relocatingScene();
  const auto task = makeTask(scene);
  World world(scene);
  State drifted = world.initialState();
  panda::Joints arm = drifted.robot();
  arm[1] -= 0.04;  // the shoulder back: the tool up and tilted, off the pushing height
  drifted.setRobot(arm);
  {
    TransitionFunction gamma(world);
    MjDataPtr d = world.makeData();
    ASSERT_NE(gamma.startError(d.get(), drifted).find("off the manifold"), std::string::npos);
    ASSERT_EQ(world.validity(drifted, d.get()), Validity::Valid);
  }
  ParamSet params = plannerParams("kdrrf", "relocating");
  params.set("trees", "2");
  params.set("root_attempts", "1");
  params.set("transit_clearance", "0.03");  // most sampled roots too near an object
  int respawned = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE(seed);
    ForestPlanner planner(world, *task, params, seed);
    int polls = 0;
    const TerminationCondition ptc = [&] { return ++polls > 2000000; };
    const std::optional<MotionSegment> segment = planner.plan(drifted, ptc);
    ASSERT_TRUE(segment.has_value());
    EXPECT_EQ(segment->tree, 1);
    EXPECT_EQ(planner.stats().root_attempts, planner.stats().root_respawns + 1);
    respawned += planner.stats().root_respawns > 0;
  }
  EXPECT_GT(respawned, 0) << "no seed needed a second sample: the test does not reach the respawn";
  // With a startable current state a failed sample is not repeated: the current tree grows.
  ForestPlanner planner(world, *task, params, 1);
  int polls = 0;
  ASSERT_TRUE(planner.plan(world.initialState(), [&] { return ++polls > 2000000; }).has_value());
  EXPECT_EQ(planner.stats().root_respawns, 0);
}

// A wall-clock budget is respected: the planner stops at the first poll of its termination
// condition past it, so it returns within the longest stretch between two polls (an expansion,
// a root attempt: measured here by the condition itself) and 50 ms of its own bookkeeping.
TEST(Planner, WallClockBudgetIsRespected) {
  Scene scene = relocatingScene();
  scene.task.params["goal_x"] = 0.8;  // far: not reached in the budget
  scene.task.params["goal_y"] = 0.4;
  const auto task = makeTask(scene);
  World world(scene);
  ParamSet params = plannerParams("kdrrf", "relocating");
  params.setAssignment("horizon=goal");  // the cycle ends only at the goal, out of reach here
  ForestPlanner planner(world, *task, params, 2);
  const double budget = 1.5, start = steadySeconds();
  double last = start, longest_gap = 0;
  const TerminationCondition ptc = [&] {
    const double now = steadySeconds();
    longest_gap = std::max(longest_gap, now - last);
    last = now;
    return now - start >= budget;
  };
  const std::optional<MotionSegment> segment = planner.plan(world.initialState(), ptc);
  const double returned = steadySeconds() - start;
  EXPECT_FALSE(segment.has_value());
  EXPECT_GT(longest_gap, 0.0);
  EXPECT_GE(returned, budget);
  EXPECT_LE(returned, budget + longest_gap + 0.05) << "longest stretch between polls " << longest_gap << " s";
}

// An observed state outside Q_valid ends the run at once, saying why, instead of letting the
// planner spin on rollouts that all fail until the budget is gone.
TEST(Planner, ObservedStateOutsideQValidEndsTheRun) {
  const Scene scene = relocatingScene();
  const auto task = makeTask(scene);
  World world(scene);
  State start = world.initialState();
  start.setObject(1, {0.6, 0.62, 0.0});  // centre beyond the table's edge at y = 0.5
  ForestPlanner planner(world, *task, plannerParams("kdrrf", "relocating"), 3);
  SimulatedExecutor executor(scene, start, planner.transition().params(), {}, 4);
  RunOptions options;
  options.budget_s = 30;
  options.clock = pollClock(0.01);
  const RunResult r = runClosedLoop(planner, *task, executor, options);
  EXPECT_EQ(r.outcome, RunOutcome::ExecutionFailed);
  EXPECT_NE(r.message.find("off the table"), std::string::npos) << r.message;
  EXPECT_LT(r.planning_time_s, 1.0);
  EXPECT_EQ(r.num_actions, 0);
}

TEST(Planner, KdrrtExecutesOneOpenLoopPlan) {
  const Scene scene = relocatingScene();
  const PlannedRun run = runOn(scene, "kdrrt", 4, 60);
  EXPECT_EQ(run.result.cycles.size(), 1u);
  EXPECT_TRUE(run.result.success);  // unperturbed execution follows the plan exactly
  EXPECT_EQ(run.result.cycles[0].reason, "goal");
}

TEST(Planner, RejectsBadParameters) {
  ParamSet p = plannerParams("kdrrf", "relocating");
  EXPECT_THROW(p.setAssignment("trees=0"), ParamError);
  EXPECT_THROW(p.setAssignment("controls=2.5"), ParamError);
  EXPECT_THROW(p.setAssignment("root_selection=random"), ParamError);
  EXPECT_THROW(p.setAssignment("no_such=1"), ParamError);
  EXPECT_THROW(p.setAssignment("progress"), ParamError);
  EXPECT_THROW(plannerParams("rrt-star", "relocating"), ParamError);
  const Scene scene = relocatingScene();
  const auto task = makeTask(scene);
  World world(scene);
  ParamSet bad = plannerParams("kdrrf", "relocating");
  bad.set("control_duration", "0.21");  // not a multiple of the 8 ms timestep
  EXPECT_THROW(ForestPlanner(world, *task, bad, 1), std::invalid_argument);
}

// Chi-square goodness of fit of the task-oriented object selection against P(i).
TEST(RootSampling, TaskOrientedFrequenciesMatchTheDistribution) {
  const Scene scene = sortingGoalsScene();
  const auto task = makeTask(scene);
  World world(scene);
  State q = world.initialState();
  q.setObject(0, {0.45, 0.1, 0.0});
  for (const Stretch stretch : {Stretch::Exp, Stretch::Power}) {
    RootSamplingParams params;
    params.stretch = stretch;
    const std::vector<double> p =
        objectSelectionProbabilities(task->objectGradients(q, {0.3, 0.0, 0.0}), ObjectSelection::Task, params);
    ASSERT_EQ(p.size(), 2u);
    EXPECT_NE(p[0], p[1]);
    Rng rng(77);
    const int draws = 20000;
    std::vector<int> counts(p.size(), 0);
    for (int k = 0; k < draws; ++k) counts[sampleIndex(p, rng)]++;
    double chi2 = 0;
    for (size_t i = 0; i < p.size(); ++i) chi2 += std::pow(counts[i] - draws * p[i], 2) / (draws * p[i]);
    EXPECT_LT(chi2, 10.83) << static_cast<int>(stretch);  // 1 degree of freedom, p = 0.001
  }
}

// Edge cases of P(i): with every gradient zero the power stretch has Z = 0 and falls back to
// uniform (so does a NaN gradient); uniform selection draws every object alike (chi-square).
TEST(RootSampling, ZeroGradientsAndUniformSelection) {
  const std::vector<Eigen::Vector3d> zero(5, Eigen::Vector3d::Zero());
  RootSamplingParams power;
  power.stretch = Stretch::Power;
  for (double p : objectSelectionProbabilities(zero, ObjectSelection::Task, power)) EXPECT_DOUBLE_EQ(p, 0.2);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector3d> poisoned(5, Eigen::Vector3d(nan, 0, 0));
  for (double p : objectSelectionProbabilities(poisoned, ObjectSelection::Task, power)) EXPECT_DOUBLE_EQ(p, 0.2);
  std::vector<Eigen::Vector3d> skewed = zero;
  skewed[3] = {5, 0, 0};
  const std::vector<double> p = objectSelectionProbabilities(skewed, ObjectSelection::Uniform, RootSamplingParams{});
  for (double pi : p) EXPECT_DOUBLE_EQ(pi, 0.2);
  Rng rng(3);
  const int draws = 50000;
  std::vector<int> counts(5, 0);
  for (int k = 0; k < draws; ++k) counts[sampleIndex(p, rng)]++;
  double chi2 = 0;
  for (int c : counts) chi2 += std::pow(c - draws / 5.0, 2) / (draws / 5.0);
  EXPECT_LT(chi2, 18.47);  // 4 degrees of freedom, p = 0.001
}

TEST(Forest, GnatAndLinearNearestAgree) {
  Forest gnat({}, Forest::Index::Gnat), linear({}, Forest::Index::Linear);
  Rng rng(8);
  const auto randomState = [&] {
    State s(4);
    for (int i = 0; i < 4; ++i) s.setObject(i, {uniform(rng, 0.3, 0.8), uniform(rng, -0.4, 0.4), 0});
    return s;
  };
  const auto randomTcp = [&] { return Pose2{uniform(rng, 0.3, 0.8), uniform(rng, -0.4, 0.4), uniform(rng, -3, 3)}; };
  for (auto* f : {&gnat, &linear}) f->clear();
  State s0 = randomState();
  Pose2 t0 = randomTcp();
  gnat.addRoot(s0, t0, 0, {});
  linear.addRoot(s0, t0, 0, {});
  for (int k = 0; k < 500; ++k) {
    const State s = randomState();
    const Pose2 t = randomTcp();
    const int parent = uniformIndex(rng, gnat.size());
    gnat.addNode(parent, s, t, {}, 0);
    linear.addNode(parent, s, t, {}, 0);
  }
  for (int k = 0; k < 200; ++k) {
    const State s = randomState();
    const Pose2 t = randomTcp();
    EXPECT_EQ(gnat.nearest(s, t), linear.nearest(s, t));
  }
}

// Alg. 4's forest-limit choice: the best leaf; forest_limit_node = best may stop a branch short
// where its later controls made the heuristic worse.
TEST(Forest, BestNodeMayEndABranchShortOfItsLeaf) {
  Forest f({});
  const State s(1);
  f.addRoot(s, {}, 1.0, {});                   // 0, a root: never chosen
  const int a = f.addNode(0, s, {}, {}, 0.2);  // 1, interior: the best state of all
  f.addNode(a, s, {}, {}, 0.5);                // 2, leaf: worse than its parent
  const int c = f.addNode(0, s, {}, {}, 0.4);  // 3, leaf: the best leaf
  EXPECT_EQ(f.bestLeaf(), c);
  EXPECT_EQ(f.bestNode(), a);
  Forest roots_only({});
  roots_only.addRoot(s, {}, 0.1, {});
  EXPECT_EQ(roots_only.bestLeaf(), -1);
  EXPECT_EQ(roots_only.bestNode(), -1);
}

// What a node really costs the heap at N = 36, measured by the allocator (bytes in use), the
// nearest-neighbour index included, over 2000 nodes of distinct states.
TEST(Forest, NodeIsUnderTwoKibibytesAt36Objects) {
  Rng rng(4);
  std::vector<State> states(2000, State(36));
  for (State& s : states)
    for (int i = 0; i < 36; ++i) s.setObject(i, {uniform(rng, 0.3, 0.8), uniform(rng, -0.4, 0.4), 0});
  Forest f({});
  f.addRoot(states[0], {}, 0, {});
  f.addNode(0, states[1], {}, {}, 0);
  const size_t before = testing::heapInUse();
  for (size_t k = 2; k < states.size(); ++k)
    f.addNode(uniformIndex(rng, f.size()), states[k], {uniform(rng, 0.3, 0.8), 0, 0}, {}, 0);
  const size_t after = testing::heapInUse();
  const double per_node = static_cast<double>(after - before) / static_cast<double>(states.size() - 2);
  std::printf("heap per forest node at N = 36: %.0f bytes\n", per_node);
  EXPECT_GT(per_node, 36 * 3 * sizeof(double));  // it holds the poses, at least
  EXPECT_LE(per_node, 2048.0);
}

}  // namespace
}  // namespace kdrrf
