// The active set (world/object_freeze.h) changes no rollout of Gamma: from states the planner
// reaches on the sim suite's scenes at N = 9, 20 and 36, random controls rolled out with the
// unreachable objects frozen end where the same rollouts with every object live end.
// KDRRF_FREEZE_ROLLOUTS sets the rollouts per N (the suite's default keeps the test short).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>

#include "kdrrf/model/random.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/scene_generator.h"
#include "kdrrf/world/object_freeze.h"
#include "kdrrf/world/transition.h"
#include "planner_states.h"

namespace kdrrf {
namespace {

int rolloutsPerSize() {
  const char* env = std::getenv("KDRRF_FREEZE_ROLLOUTS");
  return env ? std::atoi(env) : 240;
}

// The nodes of the forests kdrrf grows on `scene` with the freeze off over `cycles` cycles.
std::vector<State> plannerStates(const Scene& scene, std::uint64_t seed, int cycles) {
  ParamSet params = plannerParams("kdrrf", scene.task.type);
  params.set("freeze_unreachable", "false");
  return testing::forestStates(scene, params, seed, cycles);
}

struct Tally {
  int rollouts = 0, differing = 0, redone = 0;
  long frozen = 0;
  double worst_m = 0;
  double live_s = 0, frozen_s = 0;  // CPU spent, for the printout only
};

// Rolls `count` random controls out from `states`, freeze off and on, and compares the outcomes.
void compareRollouts(const Scene& scene, const std::vector<State>& states, int count, Rng& rng, Tally& tally) {
  World world(scene);
  TransitionParams live, frozen;
  live.freeze_unreachable = false;
  frozen.freeze_unreachable = true;
  const TransitionFunction gamma_live(world, live), gamma_frozen(world, frozen);
  ObjectFreeze freeze(world, frozen.freeze_reach_margin);
  ObjectFreeze unused(world, 0);
  MjDataPtr d = world.makeData();
  const double duration = 0.2;
  for (int k = 0; k < count; ++k) {
    const State& q = states[uniformIndex(rng, static_cast<int>(states.size()))];
    const Twist2 v{uniform(rng, -live.max_linear_speed, live.max_linear_speed),
                   uniform(rng, -live.max_linear_speed, live.max_linear_speed),
                   uniform(rng, -live.max_angular_speed, live.max_angular_speed)};
    const auto t0 = std::chrono::steady_clock::now();
    const TransitionResult a = gamma_live(d.get(), unused, q, v, duration);
    const auto t1 = std::chrono::steady_clock::now();
    const TransitionResult b = gamma_frozen(d.get(), freeze, q, v, duration);
    const auto t2 = std::chrono::steady_clock::now();
    tally.live_s += std::chrono::duration<double>(t1 - t0).count();
    tally.frozen_s += std::chrono::duration<double>(t2 - t1).count();
    ++tally.rollouts;
    tally.frozen += b.frozen_objects;
    tally.redone += b.freeze_redos > 0;
    EXPECT_EQ(a.frozen_objects, 0);
    EXPECT_EQ(a.status, b.status) << a.reason << " / " << b.reason;
    EXPECT_EQ(a.validity, b.validity);
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.touched_objects, b.touched_objects);
    double worst = 0;
    for (int i = 0; i < q.numObjects(); ++i) {
      const Pose2 p = a.state.object(i), r = b.state.object(i);
      worst = std::max({worst, std::abs(p.x - r.x), std::abs(p.y - r.y), std::abs(wrapAngle(p.yaw - r.yaw))});
    }
    for (int j = 0; j < panda::kDof; ++j) worst = std::max(worst, std::abs(a.state.robot()[j] - b.state.robot()[j]));
    EXPECT_LE(worst, 1e-9) << "rollout " << k;
    tally.worst_m = std::max(tally.worst_m, worst);
    tally.differing += !(a.state == b.state);
  }
}

TEST(ObjectFreeze, FreezingChangesNoRolloutAtAnySize) {
  Rng rng(7);
  for (const int n : {9, 20, 36}) {
    Tally tally;
    const int per_scene = rolloutsPerSize() / 2;
    for (const auto& [task, seed] : {std::pair{"relocating", 1}, std::pair{"grasping", 2}}) {
      GeneratorOptions options;
      options.num_objects = n;
      const Scene scene = generateScene(task, seed, options);
      const std::vector<State> states = plannerStates(scene, seed, 4);
      ASSERT_GT(states.size(), 30u) << task;
      compareRollouts(scene, states, per_scene, rng, tally);
    }
    // The freeze is worth its check: most objects sit out most rollouts, and few are redone.
    EXPECT_GT(static_cast<double>(tally.frozen) / tally.rollouts, 0.5 * n) << "N = " << n;
    EXPECT_LT(tally.redone, tally.rollouts / 10) << "N = " << n;
    std::printf(
        "N = %d: %d rollouts, %.1f objects frozen a rollout, %d redone, %d not bit-identical, worst %.3g; "
        "%.0f us a rollout live, %.0f frozen\n",
        n, tally.rollouts, static_cast<double>(tally.frozen) / tally.rollouts, tally.redone, tally.differing,
        tally.worst_m, 1e6 * tally.live_s / tally.rollouts, 1e6 * tally.frozen_s / tally.rollouts);
  }
}

// With a prediction that reaches nothing (a reach margin of -1 m freezes every object at rest that
// touches nothing), every object the arm or a pushed object comes to is found by the check and
// the rollout redone: the outcomes are still those of the live rollouts, bit for bit.
TEST(ObjectFreeze, TheCheckCatchesEveryObjectThePredictionMissed) {
  GeneratorOptions options;
  options.num_objects = 20;
  const Scene scene = generateScene("relocating", 3, options);
  const std::vector<State> states = plannerStates(scene, 3, 2);
  World world(scene);
  TransitionParams live;
  live.freeze_unreachable = false;
  const TransitionFunction gamma_live(world, live), gamma_frozen(world, TransitionParams{});
  ObjectFreeze blind(world, -1.0), unused(world, 0);
  MjDataPtr d = world.makeData();
  Rng rng(11);
  int touching = 0, redone = 0;
  for (int k = 0; k < 150; ++k) {
    const State& q = states[uniformIndex(rng, static_cast<int>(states.size()))];
    const Twist2 v{uniform(rng, -0.2, 0.2), uniform(rng, -0.2, 0.2), uniform(rng, -1.0, 1.0)};
    const TransitionResult a = gamma_live(d.get(), unused, q, v, 0.2);
    const TransitionResult b = gamma_frozen(d.get(), blind, q, v, 0.2);
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.touched_objects, b.touched_objects);
    EXPECT_EQ(a.state, b.state) << "rollout " << k;
    touching += !a.touched_objects.empty();
    redone += b.freeze_redos > 0;
  }
  EXPECT_GT(touching, 10);
  EXPECT_GT(redone, 10);
}

}  // namespace
}  // namespace kdrrf
