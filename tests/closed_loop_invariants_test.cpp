// What a closed-loop run promises, checked from what it recorded with definitions written here
// (the paper's tasks, Sec. V), on both executors, two tasks and two seeds: it reaches the goal,
// its true final state meets the goal by this file's own check, no transit that ran to its end
// moved an object farther than the executor's tolerance, and on the full executor every box ends
// upright on the table.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fixtures.h"
#include "kdrrf/execution/simulated_run.h"
#include "kdrrf/planners/planner_registry.h"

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

struct Case {
  Scene scene;
  bool (*goal)(const Scene&, const std::vector<Pose2>&);
};

class ClosedLoopInvariants : public ::testing::TestWithParam<std::tuple<ExecutorKind, int, int>> {};

TEST_P(ClosedLoopInvariants, Hold) {
  const auto& [executor, which, seed] = GetParam();
  const Case c = which == 0 ? Case{testing::relocatingScene(), relocatingGoalHolds}
                            : Case{testing::sortingGoalsScene(), sortingGoalsHold};
  SimulatedRunSpec spec;
  spec.executor = executor;
  spec.planner_seed = static_cast<std::uint64_t>(seed);
  spec.executor_seed = static_cast<std::uint64_t>(seed) + 100;
  spec.run.budget_s = 60;
  spec.run.clock = pollClock(0.01);  // 6,000 polls: the same run on a busy machine
  const RunResult r = runSimulated(c.scene, plannerParams("kdrrf", c.scene.task.type), spec);
  ASSERT_EQ(r.outcome, RunOutcome::Goal) << r.message;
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

INSTANTIATE_TEST_SUITE_P(BothExecutorsTwoTasksTwoSeeds, ClosedLoopInvariants,
                         ::testing::Combine(::testing::Values(ExecutorKind::Simple, ExecutorKind::Full),
                                            ::testing::Values(0, 1), ::testing::Values(1, 2)));

}  // namespace
}  // namespace kdrrf
