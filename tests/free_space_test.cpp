// The transit check (FreeSpaceCheck) against the full MuJoCo check it stands for, on configurations
// of the kinds transit queries meet: random joints, roots at the pushing height beside objects,
// points along the straight lines between them, and lifted poses over the clutter.
#include <gtest/gtest.h>

#include "fixtures.h"
#include "kdrrf/planners/root_sampler.h"
#include "kdrrf/tasks/scene_generator.h"
#include "kdrrf/world/free_space_check.h"
#include "kdrrf/world/kinematics.h"

namespace kdrrf {
namespace {

struct Tally {
  int configurations = 0, free = 0, blocked = 0, touching_ok = 0;
};

// The full check's answers for the arm at q with the objects of `scene_state`.
bool fullFree(const World& world, mjData* d, State q, const panda::Joints& joints) {
  q.setRobot(joints);
  for (int j = 0; j < panda::kDof; ++j)
    if (joints[j] < panda::kJointLower[j] || joints[j] > panda::kJointUpper[j]) return false;
  return !world.robotInCollision(q, d);
}

bool fullValidTouchingObjects(const World& world, mjData* d, State q, const panda::Joints& joints) {
  q.setRobot(joints);
  for (int j = 0; j < panda::kDof; ++j)
    if (joints[j] < panda::kJointLower[j] || joints[j] > panda::kJointUpper[j]) return false;
  world.loadState(q, d);
  return world.collide(d).validity == Validity::Valid;
}

void compareOn(const Scene& scene, int samples, std::uint64_t seed, Tally& tally) {
  World world(scene);
  MjDataPtr d = world.makeData();
  const State start = world.initialState();
  FreeSpaceCheck check(world);
  check.setObstacles(start);
  Rng rng(seed);
  RootSamplingParams near;
  const auto compare = [&](const panda::Joints& q, const char* kind) {
    const bool expected = fullFree(world, d.get(), start, q);
    ASSERT_EQ(check.isFree(q), expected) << scene.name << ", " << kind << " configuration";
    const bool expected_touching = fullValidTouchingObjects(world, d.get(), start, q);
    ASSERT_EQ(check.isValidTouchingObjects(q), expected_touching) << scene.name << ", " << kind;
    ++tally.configurations;
    (expected ? tally.free : tally.blocked)++;
    tally.touching_ok += expected_touching && !expected;
  };
  for (int k = 0; k < samples / 4; ++k) {
    // Anywhere in the joint box.
    panda::Joints random;
    for (int j = 0; j < panda::kDof; ++j)
      random[j] = uniform(rng, panda::kJointLower[j] - 0.05, panda::kJointUpper[j] + 0.05);
    compare(random, "random");
    // A root: the tool beside an object at the pushing height, and lifted 5 cm.
    const Pose2 pose = sampleToolPoseNear(start.object(uniformIndex(rng, start.numObjects())), near, rng);
    const double lift = uniform(rng, 0.0, 1.0) < 0.5 ? 0.0 : 0.05;
    const auto root = solvePlanarIk(world, d.get(), pose, scene.robot.push_height + lift, start.robot(), rng);
    const panda::Joints target = root ? *root : random;
    compare(target, "root");
    // Along the straight line from the start to it, and a step beyond the root.
    const double t = uniform(rng, 0.0, 1.0);
    panda::Joints mid, beyond;
    for (int j = 0; j < panda::kDof; ++j) {
      mid[j] = start.robot()[j] + t * (target[j] - start.robot()[j]);
      beyond[j] = target[j] + uniform(rng, -0.1, 0.1);
    }
    compare(mid, "interpolated");
    compare(beyond, "perturbed root");
  }
}

// >= 10,000 configurations over generated scenes of every task, the answers identical, both
// answers common, and the shortcut taken often.
TEST(FreeSpaceCheck, AgreesWithTheFullCheckEverywhere) {
  Tally tally;
  long checks = 0, full = 0;
  int scene_count = 0;
  for (const char* task : {"relocating", "grasping", "sorting-goals", "sorting"})
    for (std::uint64_t seed : {1u, 2u}) {
      const Scene scene = generateScene(task, seed, {});
      compareOn(scene, 1300, 100 * seed + scene_count, tally);
      if (HasFatalFailure()) return;
      ++scene_count;
    }
  // The same through a check that counts: how often the bounding volumes spared MuJoCo.
  {
    const Scene scene = generateScene("relocating", 3, {});
    World world(scene);
    FreeSpaceCheck check(world);
    check.setObstacles(world.initialState());
    Rng rng(5);
    for (int k = 0; k < 2000; ++k) {
      check.isFree(testing::randomJoints(rng));
    }
    checks = check.checks(), full = check.fullChecks();
  }
  EXPECT_GE(tally.configurations, 10000);
  EXPECT_GT(tally.free, 1000);
  EXPECT_GT(tally.blocked, 1000);
  EXPECT_GT(tally.touching_ok, 10);  // the retreat's case: touching objects only
  EXPECT_LT(full, checks * 3 / 4) << "the bounding volumes should spare most random configurations";
  std::printf("%d configurations in %d scenes: %d free, %d blocked (%d touching objects only); %ld of %ld random "
              "checks needed MuJoCo\n",
              tally.configurations, scene_count, tally.free, tally.blocked, tally.touching_ok, full, checks);
}

}  // namespace
}  // namespace kdrrf
