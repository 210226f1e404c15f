// Every way MuJoCo can fail, forced: an error inside a guarded call (a stack overflow in a real
// step) comes back as MujocoError without unwinding through MuJoCo's C frames; one outside a guard
// aborts with its message; a full contact buffer and a diverged step fail the one rollout; a bad
// model is a clear error. model/mujoco_support.h describes the strategy.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "fixtures.h"

#include "kdrrf/model/mjcf_builder.h"
#include "kdrrf/model/mujoco_support.h"
#include "kdrrf/world/transition.h"
#include "kdrrf/world/world.h"

namespace kdrrf {
namespace {

using testing::cube;
using testing::stateWithArmAt;

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const MujocoError& e) {
    return e.what();
  }
  return "(no MujocoError)";
}

TEST(MujocoErrors, AnErrorInAGuardedCallIsAnException) {
  EXPECT_EQ(messageOf([] { mujocoCall(nullptr, "a test", [] { mju_error("deliberate"); }); }),
            "a test: MuJoCo error: deliberate");
  // The guard is left as it was: the next call runs normally, and an error again comes back.
  int ran = 0;
  mujocoCall(nullptr, "a test", [&] { ++ran; });
  EXPECT_EQ(ran, 1);
  EXPECT_EQ(messageOf([] { mujocoCall(nullptr, "again", [] { mju_error_i("number %d", 7); }); }),
            "again: MuJoCo error: number 7");
}

// Outside a guard the handler must not return into MuJoCo (2.2.2 carries on after it): it aborts.
TEST(MujocoErrorsDeathTest, AnErrorOutsideAGuardAbortsWithItsMessage) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(mju_error("unguarded"), "MuJoCo error outside mujocoCall \\(a bug in kdrrf\\): unguarded");
}

// A real MuJoCo error deep in mj_step: a stack too small for the contacts. It comes back as an
// exception naming the call and MuJoCo's reason, and d's stack is released.
TEST(MujocoErrors, StackOverflowInAStepIsAnErrorAndReleasesTheStack) {
  Scene s;
  for (int i = 0; i < 4; ++i) s.objects.push_back(cube(fmt::format("c{}", i), 0.5 + 0.01 * i, 0.0));
  MjModelPtr m = loadModelFromXml(buildSceneMjcf(s), "small stack");
  m->nstack = 2000;  // mj_makeData sizes d's stack from the model
  MjDataPtr d(mj_makeData(m.get()));
  for (int i = 0; i < 4; ++i) d->qpos[panda::kDof + 3 * i] = 0.5 + 0.01 * i;  // overlapping cubes
  const std::string message = messageOf([&] { mujocoCall(d.get(), "mj_step", [&] { mj_step(m.get(), d.get()); }); });
  EXPECT_NE(message.find("mj_step: MuJoCo error: "), std::string::npos) << message;
  EXPECT_NE(message.find("tack"), std::string::npos) << message;  // "Stack overflow" / "stack"
  EXPECT_EQ(d->pstack, 0);
}

// Contacts that do not fit the contact buffer (ten cubes loaded on top of each other: up to 8
// contacts per pair, 45 pairs, for room sized for 60 + 8 x 10) fail that rollout with the reason,
// and do not throw; the warning is that rollout's own, so the next one on the mjData succeeds.
TEST(MujocoErrors, AFullContactBufferFailsTheRolloutNotTheCaller) {
  Scene s;
  for (int i = 0; i < 10; ++i) s.objects.push_back(cube(fmt::format("c{}", i), 0.45 + 0.06 * (i % 5), 0.25 - 0.1 * (i / 5)));
  World world(s);
  TransitionFunction gamma(world);
  MjDataPtr d = world.makeData();
  const State apart = stateWithArmAt(world, d.get(), {0.48, 0.0, kPi / 2});
  State piled = apart;
  for (int i = 0; i < 10; ++i) piled.setObject(i, {0.7, -0.3, 0.1 * i});

  TransitionResult full;
  ASSERT_NO_THROW(full = gamma(d.get(), piled, {0.05, 0.0, 0.0}, 0.4));
  EXPECT_EQ(full.status, TransitionStatus::SimulationFailed);
  EXPECT_EQ(full.reason, "contact buffer full (nconmax): contacts would be dropped");
  EXPECT_LT(d->maxuse_stack, d->nstack);  // the stack MuJoCo sizes for njmax holds even then

  const TransitionResult next = gamma(d.get(), apart, {0.05, 0.0, 0.0}, 0.4);
  EXPECT_TRUE(next.ok()) << next.reason;
}

// A diverged step: MuJoCo resets the data and warns; the rollout fails naming the bad quantity.
TEST(MujocoErrors, ADivergedStepFailsTheRollout) {
  Scene s;
  s.objects = {cube("a", 0.7, 0.2)};
  World world(s);
  TransitionFunction gamma(world);
  MjDataPtr d = world.makeData();
  State q = stateWithArmAt(world, d.get(), {0.48, 0.0, kPi / 2});

  // A huge force on the cube: qacc beyond MuJoCo's bound (mjMAXVAL), mjWARN_BADQACC.
  world.loadState(q, d.get());
  d->qfrc_applied[world.objectDof(0)] = 1e20;
  TransitionResult r = gamma.rollout(d.get(), {0.05, 0.0, 0.0}, 0.4);
  EXPECT_EQ(r.status, TransitionStatus::SimulationFailed);
  EXPECT_EQ(r.reason.rfind("simulation diverged: bad number in qacc", 0), 0u) << r.reason;
  EXPECT_EQ(r.steps, 0);

  // A huge velocity: mjWARN_BADQVEL, before any acceleration is computed.
  q.setObjectVelocity(0, {1e12, 0, 0});
  r = gamma(d.get(), q, {0.05, 0.0, 0.0}, 0.4);
  EXPECT_EQ(r.status, TransitionStatus::SimulationFailed);
  EXPECT_EQ(r.reason.rfind("simulation diverged: bad number in qvel", 0), 0u) << r.reason;

  q.setObjectVelocity(0, {0, 0, 0});
  EXPECT_TRUE(gamma(d.get(), q, {0.05, 0.0, 0.0}, 0.4).ok());
}

// A model MuJoCo cannot compile is an error that names the model and MuJoCo's reason.
TEST(MujocoErrors, ABadModelIsAClearError) {
  const std::string message = messageOf(
      [] { loadModelFromXml("<mujoco><worldbody><geom type='nonsense'/></worldbody></mujoco>", "bad.xml"); });
  EXPECT_EQ(message.rfind("bad.xml: MJCF does not compile: ", 0), 0u) << message;
  EXPECT_NE(message.find("nonsense"), std::string::npos) << message;
}

}  // namespace
}  // namespace kdrrf
