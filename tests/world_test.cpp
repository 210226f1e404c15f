#include <algorithm>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "fixtures.h"
#include "heap_in_use.h"
#include "kdrrf/model/mjcf_builder.h"

namespace kdrrf {
namespace {

using testing::cube;
using testing::stateWithArmAt;

Scene twoCubes() {
  Scene s;
  s.objects = {cube("a", 0.55, 0.0), cube("b", 0.6, 0.2)};
  ObstacleSpec wall;
  wall.id = "wall";
  wall.size_x = 0.05, wall.size_y = 0.3, wall.size_z = 0.12;
  wall.pose = {0.75, -0.2, 0.0};
  s.obstacles.push_back(wall);
  return s;
}

TEST(World, StateRoundTripsThroughMjData) {
  World world(twoCubes());
  MjDataPtr d = world.makeData();
  State q = stateWithArmAt(world, d.get(), {0.4, 0.0, 0.0});
  q.setObjectVelocity(1, {0.1, -0.05, 0.3});
  world.loadState(q, d.get());
  EXPECT_EQ(world.readState(d.get()), q);
  EXPECT_EQ(world.model()->nq, panda::kDof + 3 * world.numObjects());
}

// A state's heap cost at N = 36, measured by the allocator (mallinfo2), over 1000 copies.
TEST(World, NodeStateIsCompact) {
  const State q(36);
  const size_t before = testing::heapInUse();
  std::vector<State> copies;
  copies.reserve(1000);
  const size_t reserved = testing::heapInUse();
  for (int k = 0; k < 1000; ++k) copies.push_back(q);
  const double per_state = static_cast<double>(testing::heapInUse() - reserved) / 1000 + sizeof(State);
  EXPECT_GE(reserved - before, 1000 * sizeof(State));
  // 7 joints + 36 poses + 36 velocities as doubles is 1784 bytes; allocator headers on top.
  EXPECT_GE(per_state, (7 + 6 * 36) * sizeof(double));
  EXPECT_LE(per_state, 2048.0);
}

TEST(World, RestingStateIsValidAndTouchesNothing) {
  World world(twoCubes());
  MjDataPtr d = world.makeData();
  const State q = stateWithArmAt(world, d.get(), {0.4, 0.0, 0.0});
  EXPECT_EQ(world.validity(q, d.get()), Validity::Valid);
  EXPECT_FALSE(world.robotInCollision(q, d.get()));
}

// The partial pipeline (kinematics + collision) must find the same contacts as mj_forward.
TEST(World, PartialPipelineMatchesForward) {
  World world(twoCubes());
  MjDataPtr a = world.makeData(), b = world.makeData();
  Rng rng(4);
  for (int k = 0; k < 40; ++k) {
    State q(world.numObjects());
    panda::Joints j;
    for (int i = 0; i < panda::kDof; ++i) j[i] = uniform(rng, panda::kJointLower[i], panda::kJointUpper[i]);
    q.setRobot(j);
    for (int i = 0; i < world.numObjects(); ++i) q.setObject(i, world.scene().objects[i].pose);
    const Validity partial = world.validity(q, a.get());
    world.loadState(q, b.get());
    mj_forward(world.model(), b.get());
    ASSERT_EQ(a->ncon, b->ncon);
    Validity full = world.checkPositions(b.get());
    if (full == Validity::Valid) full = world.summarizeContacts(b.get()).validity;
    EXPECT_EQ(partial, full);
  }
}

TEST(World, TouchingAnObjectIsValidButNotFree) {
  World world(twoCubes());
  MjDataPtr d = world.makeData();
  // Tool centred on cube a: fingers straddle or hit it.
  const State q = stateWithArmAt(world, d.get(), {0.55 - 0.03, 0.0, kPi / 2});
  EXPECT_EQ(world.validity(q, d.get()), Validity::Valid);
  EXPECT_TRUE(world.robotInCollision(q, d.get()));
}

// Robot-object contacts have physics.robot_friction whether it is below or above the objects'
// contact_friction (the arm's geoms win their contacts), object-object contacts contact_friction;
// the default is the 1 every earlier figure was measured with.
TEST(World, ContactFrictionIsTheScenesRobotAndObjectFriction) {
  EXPECT_EQ(PhysicsSpec{}.robot_friction, 1.0);
  for (const double robot_mu : {0.3, 1.0, 1.4}) {
    Scene s;
    s.physics.contact_friction = 0.5;
    s.physics.robot_friction = robot_mu;
    s.objects = {cube("a", 0.55, 0.0), cube("b", 0.6, 0.2)};
    World world(s);
    MjDataPtr d = world.makeData();
    State q = stateWithArmAt(world, d.get(), {0.55 - 0.03, 0.0, kPi / 2});  // fingers on cube a
    q.setObject(1, {0.55, 0.0499, 0.0});  // b overlapping a's side by 0.1 mm
    world.loadState(q, d.get());
    world.collide(d.get());
    const mjModel* m = world.model();
    int robot_contacts = 0, object_contacts = 0;
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& con = d->contact[c];
      const std::string g1 = mj_id2name(m, mjOBJ_GEOM, con.geom1), g2 = mj_id2name(m, mjOBJ_GEOM, con.geom2);
      const bool obj1 = g1.rfind("obj", 0) == 0, obj2 = g2.rfind("obj", 0) == 0;
      if (obj1 && obj2) {
        ++object_contacts;
        EXPECT_DOUBLE_EQ(con.friction[0], 0.5) << g1 << "-" << g2;
      } else if (obj1 || obj2) {
        ++robot_contacts;
        EXPECT_DOUBLE_EQ(con.friction[0], robot_mu) << g1 << "-" << g2;
        EXPECT_EQ(con.dim, 3);
      }
    }
    EXPECT_GT(robot_contacts, 0) << robot_mu;
    EXPECT_GT(object_contacts, 0) << robot_mu;
  }
}

// Near points: a hand a few mm short of a cube's face has the front finger's within a margin
// larger than the gap, at that gap and pointing back along the approach, and none within a
// smaller margin (the palm, over the cube's top, is 5 mm above it: pointing up).
TEST(World, NearPointsAreThoseWithinTheMargin) {
  World world(twoCubes());
  MjDataPtr d = world.makeData();
  // Fingers side by side along x, approaching cube a's face (x = 0.525) from -x until they touch.
  double touch_x = 0;
  for (double x = 0.40; x < 0.55; x += 0.0005) {
    world.loadState(stateWithArmAt(world, d.get(), {x, 0.0, kPi / 2}), d.get());
    if (world.collideRobot(d.get()).robot_touches_object) {
      touch_x = x;
      break;
    }
  }
  ASSERT_GT(touch_x, 0.0);
  world.loadState(stateWithArmAt(world, d.get(), {touch_x - 0.004, 0.0, kPi / 2}), d.get());
  ASSERT_FALSE(world.collideRobot(d.get()).robot_touches_object);
  EXPECT_TRUE(world.robotObjectsWithin(d.get(), 0.003).empty());
  int beside = 0, above = 0;
  for (const World::NearPoint& p : world.robotObjectsWithin(d.get(), 0.01)) {
    EXPECT_TRUE(world.isRobotGeom(p.robot_geom));
    EXPECT_TRUE(world.isObjectGeom(p.object_geom));
    EXPECT_GT(p.gap, 0.003);
    EXPECT_LT(p.gap, 0.01);
    if (p.away[0] < -0.99) {
      ++beside;
      EXPECT_NEAR(p.gap, 0.004, 0.0006);  // the approach stepped 0.5 mm
    }
    above += p.away[2] > 0.99 ? 1 : 0;
  }
  EXPECT_EQ(beside, 1);
  EXPECT_EQ(above, 1);
}

TEST(World, RobotOnTheTableIsInvalid) {
  World world(twoCubes());
  MjDataPtr d = world.makeData();
  State q = stateWithArmAt(world, d.get(), {0.45, -0.2, 0.0});
  // Lower the wrist: joint 2 forward pushes the hand into the table.
  panda::Joints j = q.robot();
  j[1] += 0.15;
  q.setRobot(j);
  EXPECT_EQ(world.validity(q, d.get()), Validity::RobotTable);
}

TEST(World, ObjectOffTheTableIsInvalid) {
  World world(twoCubes());
  MjDataPtr d = world.makeData();
  State q = stateWithArmAt(world, d.get(), {0.4, 0.0, 0.0});
  q.setObject(1, {0.6, 0.6, 0.0});  // the table spans y in [-0.5, 0.5]
  EXPECT_EQ(world.validity(q, d.get()), Validity::ObjectOffTable);
}

TEST(World, JointOutsideLimitsIsInvalid) {
  World world(twoCubes());
  MjDataPtr d = world.makeData();
  State q = stateWithArmAt(world, d.get(), {0.4, 0.0, 0.0});
  panda::Joints j = q.robot();
  j[3] = -0.01;  // joint 4 must stay below -0.0698
  q.setRobot(j);
  EXPECT_EQ(world.validity(q, d.get()), Validity::JointLimit);
}

TEST(World, FoldedArmCollidesWithItself) {
  World world(Scene{});
  MjDataPtr d = world.makeData();
  State q(0);
  // Elbow fully folded with the wrist bent back: the hand meets the upper arm.
  q.setRobot({0.0, 0.0, 0.0, -3.0, 0.0, 0.2, 0.0});
  const Validity v = world.validity(q, d.get());
  EXPECT_EQ(v, Validity::SelfCollision) << toString(v);
}

TEST(World, SnapshotRestoresBitIdenticalReplay) {
  World world(twoCubes());
  MjDataPtr d = world.makeData();
  const State q = stateWithArmAt(world, d.get(), {0.45, 0.0, kPi / 2});
  TransitionFunction gamma(world);
  ASSERT_TRUE(gamma(d.get(), q, {0.15, 0.0, 0.0}, 0.2).ok());  // into contact with cube a
  const SimSnapshot snap = SimSnapshot::capture(world.model(), d.get());
  ASSERT_TRUE(gamma.rollout(d.get(), {0.1, 0.05, 0.2}, 0.2).ok());
  const State first = world.readState(d.get());
  snap.restore(world.model(), d.get());
  ASSERT_TRUE(gamma.rollout(d.get(), {0.1, 0.05, 0.2}, 0.2).ok());
  EXPECT_EQ(world.readState(d.get()), first);
}

// A full contact buffer is an error, not a silently dropped contact.
TEST(World, FullContactBufferIsAnError) {
  Scene s;
  for (int i = 0; i < 4; ++i) s.objects.push_back(cube(fmt::format("c{}", i), 0.5 + 0.01 * i, 0.0));
  std::string xml = buildSceneMjcf(s);
  const std::string size = "<size nconmax=\"";
  const size_t at = xml.find(size);
  ASSERT_NE(at, std::string::npos);
  xml.replace(at, xml.find('"', at + size.size()) - at, "<size nconmax=\"2");
  MjModelPtr m = loadModelFromXml(xml, "tiny buffer");
  MjDataPtr d(mj_makeData(m.get()));
  for (int i = 0; i < 4; ++i) d->qpos[panda::kDof + 3 * i] = 0.5 + 0.01 * i;  // overlapping cubes
  mj_forward(m.get(), d.get());
  EXPECT_THROW(checkSimulationWarnings(d.get()), MujocoError);
}

}  // namespace
}  // namespace kdrrf

namespace kdrrf {
namespace {

// A cube sliding towards the table's edge (y = 0.5) is off the table when it will coast past the
// edge, although its centre is still on it; and the prediction agrees with MuJoCo's own physics:
// left alone, the fast cube ends off the table and the slow one on it, and each stops within 6 % (or half a millimetre)
// of the distance coastingDistance gave, never past it (MuJoCo's soft friction loss brakes a
// little harder than the ideal Coulomb force the formula assumes, so the check is conservative).
TEST(World, AnObjectThatWillCoastOffTheTableIsOffTheTable) {
  const Scene scene = testing::smallScene("sorting-goals", {testing::cube("a", 0.5, 0.45)});
  World world(scene);
  MjDataPtr d = world.makeData();
  for (const double speed : {0.05, 0.6}) {
    State q = world.initialState();
    q.setObjectVelocity(0, {0.0, speed, 0.0});
    const double predicted = 0.45 + world.coastingDistance(world.objectDof(0) + 1, speed);
    const bool will_fall = speed > 0.1;
    EXPECT_EQ(world.validity(q, d.get()), will_fall ? Validity::ObjectOffTable : Validity::Valid) << speed;
    q.setObjectVelocity(0, {0.0, 0.0, 0.0});
    EXPECT_EQ(world.validity(q, d.get()), Validity::Valid);  // at rest it stays where it is
    // Ground truth: the free slide in MuJoCo, arm held still.
    q.setObjectVelocity(0, {0.0, speed, 0.0});
    world.loadState(q, d.get());
    for (int step = 0; step < 500; ++step) mj_step(world.model(), d.get());
    const State rest = world.readState(d.get());
    const double slid = rest.object(0).y - 0.45, said = predicted - 0.45;
    EXPECT_NEAR(slid, said, std::max(0.06 * said, 5e-4)) << speed;
    EXPECT_LE(slid, said + 1e-6) << speed;
    EXPECT_EQ(world.onTable(rest.object(0).x, rest.object(0).y), !will_fall) << speed;
  }
}

}  // namespace
}  // namespace kdrrf
