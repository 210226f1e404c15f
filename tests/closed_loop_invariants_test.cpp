// What a closed-loop run promises, checked from what it recorded with definitions written here
// (the paper's tasks, Sec. V), on both executors, two tasks and two seeds: it reaches the goal,
// its true final state meets the goal by this file's own check, every observation saw the objects
// at rest, no transit that ran to its end moved an object farther than the executor's tolerance,
// and on the full executor every box ends upright on the table.
#include <cmath>
#include <functional>
#include <memory>
#include <utility>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fixtures.h"
#include "forwarding_executor.h"
#include "kdrrf/execution/full_executor.h"
#include "kdrrf/execution/simulated_run.h"
#include "kdrrf/planners/forest_planner.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/start_configuration.h"

namespace kdrrf {
namespace {

// Relocating: the target's centre within goal_radius of the goal point.
bool relocatingGoalHolds(const Scene& s, const std::vector<Pose2>& objects) {
  for (size_t i = 0; i < s.objects.size(); ++i)
    if (s.objects[i].target)
      return std::hypot(objects[i].x - s.task.params.at("goal_x"), objects[i].y - s.task.params.at("goal_y")) <=
             s.task.params.at("goal_radius");
  return false;
}

// Sorting with goals: every object's centre inside the region of its class.
bool sortingGoalsHold(const Scene& s, const std::vector<Pose2>& objects) {
  for (size_t i = 0; i < s.objects.size(); ++i) {
    bool inside = false;
    for (const GoalRegion& g : s.goal_regions)
      if (g.class_id == s.objects[i].class_id)
        inside = std::abs(objects[i].x - g.center_x) <= g.size_x / 2 && std::abs(objects[i].y - g.center_y) <= g.size_y / 2;
    if (!inside) return false;
  }
  return true;
}

// The executor as it is, but at every observation the fastest object's planar speed (m/s) and
// yaw rate (rad/s) in the executor's physics are noted. Slower than 1 mm/s, a box on a table
// with friction stops within a micrometre: "at rest".
class RestWatch : public testing::ForwardingExecutor {
 public:
  RestWatch(Executor& inner, std::function<std::pair<double, double>()> fastest)
      : ForwardingExecutor(inner), fastest_(std::move(fastest)) {}
  State observe() override {
    const auto [speed, yaw_rate] = fastest_();
    max_speed = std::max(max_speed, speed), max_yaw_rate = std::max(max_yaw_rate, yaw_rate);
    ++observations;
    return inner_.observe();
  }

  double max_speed = 0, max_yaw_rate = 0;
  int observations = 0;

 private:
  std::function<std::pair<double, double>()> fastest_;
};

// The fastest object of a planar world (x, y, yaw joints) or of the full one (a free joint each).
template <class WorldT>
std::pair<double, double> fastestObject(const WorldT& world, const mjData* d, bool free_joints) {
  double speed = 0, yaw_rate = 0;
  for (int i = 0; i < world.numObjects(); ++i) {
    const mjtNum* v = d->qvel + world.objectDof(i);
    speed = std::max(speed, free_joints ? std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) : std::hypot(v[0], v[1]));
    yaw_rate = std::max(yaw_rate, free_joints ? std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5]) : std::abs(v[2]));
  }
  return {speed, yaw_rate};
}

// runSimulated's assembly with the executor watched at each observation.
struct WatchedRun {
  std::unique_ptr<Executor> executor;
  std::unique_ptr<RestWatch> watch;
  RunResult result;
};

WatchedRun runWatched(const Scene& given, ExecutorKind kind, int seed) {
  const Scene scene = withStartJoints(given);
  const ParamSet params = plannerParams("kdrrf", scene.task.type);
  const TransitionParams gamma = transitionParams(params);
  const State initial = World(scene).initialState();
  const std::uint64_t executor_seed = static_cast<std::uint64_t>(seed) + 100;
  WatchedRun w;
  std::function<std::pair<double, double>()> fastest;
  if (kind == ExecutorKind::Full) {
    auto full = std::make_unique<FullExecutor>(scene, initial, gamma, ExecutorPerturbation{}, executor_seed);
    fastest = [e = full.get()] { return fastestObject(e->world(), e->data(), true); };
    w.executor = std::move(full);
  } else {
    auto simple = std::make_unique<SimulatedExecutor>(scene, initial, gamma, ExecutorPerturbation{}, executor_seed);
    fastest = [e = simple.get()] { return fastestObject(e->world(), e->data(), false); };
    w.executor = std::move(simple);
  }
  w.watch = std::make_unique<RestWatch>(*w.executor, fastest);
  RunOptions run;
  run.budget_s = 60;
  run.clock = pollClock(0.01);  // 6,000 polls: the same run on a busy machine
  w.result = runOnExecutor(scene, params, static_cast<std::uint64_t>(seed), 1, *w.watch, run);
  return w;
}

struct Case {
  Scene scene;
  bool (*goal)(const Scene&, const std::vector<Pose2>&);
};

class ClosedLoopInvariants : public ::testing::TestWithParam<std::tuple<ExecutorKind, int, int>> {};

TEST_P(ClosedLoopInvariants, Hold) {
  const auto& [executor, which, seed] = GetParam();
  const Case c = which == 0 ? Case{testing::relocatingScene(), relocatingGoalHolds}
                            : Case{testing::sortingGoalsScene(), sortingGoalsHold};
  const WatchedRun w = runWatched(c.scene, executor, seed);
  const RunResult& r = w.result;
  ASSERT_EQ(r.outcome, RunOutcome::Goal) << r.message;
  // Observed at rest: the first observation and one after every executed cycle.
  EXPECT_GT(w.watch->observations, 1);
  EXPECT_LE(w.watch->max_speed, 1e-3) << "an observation saw an object moving";
  EXPECT_LE(w.watch->max_yaw_rate, 1e-2) << "an observation saw an object turning";
  ASSERT_FALSE(r.trajectory.empty());
  const TrajectoryFrame& last = r.trajectory.back();
  EXPECT_TRUE(c.goal(c.scene, last.objects)) << "the true final state misses the goal";
  ASSERT_TRUE(r.success_true.has_value());
  EXPECT_EQ(*r.success_true, c.goal(c.scene, last.objects));

  // Every transit that was not stopped: each object within the tolerance of where the transit found
  // it, in every recorded frame of it (the frame before the transit is where it found them).
  ASSERT_GT(r.transit_tolerance_m, 0);
  int transits_checked = 0;
  for (size_t k = 1; k < r.trajectory.size(); ++k) {
    if (r.trajectory[k].phase != TrajectoryFrame::Phase::Transit || r.trajectory[k - 1].phase == TrajectoryFrame::Phase::Transit)
      continue;
    const TrajectoryFrame& before = r.trajectory[k - 1];
    const int cycle = r.trajectory[k].cycle;
    bool stopped = false;
    for (const CycleRecord& rec : r.cycles)
      if (rec.cycle == cycle && rec.transit) stopped = rec.transit_report.displaced_object >= 0 || rec.transit_report.reflex;
    if (stopped) continue;
    ++transits_checked;
    for (size_t f = k; f < r.trajectory.size() && r.trajectory[f].phase == TrajectoryFrame::Phase::Transit; ++f)
      for (size_t i = 0; i < before.objects.size(); ++i)
        EXPECT_LE(std::hypot(r.trajectory[f].objects[i].x - before.objects[i].x,
                             r.trajectory[f].objects[i].y - before.objects[i].y),
                  r.transit_tolerance_m)
            << "cycle " << cycle << ", object " << i << ", frame " << f;
  }
  EXPECT_GT(transits_checked, 0);

  if (executor == ExecutorKind::Full) {
    // Upright on the table: at the height it started at, its z axis within 2 degrees of vertical.
    const TrajectoryFrame& first = r.trajectory.front();
    ASSERT_EQ(last.objects_3d.size(), c.scene.objects.size());
    for (size_t i = 0; i < last.objects_3d.size(); ++i) {
      const auto& p = last.objects_3d[i];
      EXPECT_NEAR(p[2], first.objects_3d[i][2], 1e-3) << "object " << i << " height";
      const Eigen::Quaterniond q(p[3], p[4], p[5], p[6]);
      const double tilt = std::acos(std::clamp((q.normalized() * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
      EXPECT_LT(tilt, 2 * kPi / 180) << "object " << i << " tilted";
    }
  }
}

std::string caseName(const ::testing::TestParamInfo<ClosedLoopInvariants::ParamType>& info) {
  return std::string(toString(std::get<0>(info.param))) +
         (std::get<1>(info.param) == 0 ? "_relocating" : "_sorting_goals") + "_seed" + std::to_string(std::get<2>(info.param));
}

INSTANTIATE_TEST_SUITE_P(BothExecutorsTwoTasksTwoSeeds, ClosedLoopInvariants,
                         ::testing::Combine(::testing::Values(ExecutorKind::Simple, ExecutorKind::Full),
                                            ::testing::Values(0, 1), ::testing::Values(1, 2)),
                         caseName);

}  // namespace
}  // namespace kdrrf
