#include <cmath>

#include <gtest/gtest.h>

#include "fixtures.h"

namespace kdrrf {
namespace {

using testing::cube;
using testing::stateWithArmAt;

// Random twists for 2 s keep the tool at the pushing height and pointing down.
TEST(Transition, StaysOnTheManifoldUnderRandomTwists) {
  World world(Scene{});
  MjDataPtr d = world.makeData();
  TransitionFunction gamma(world);
  const double h = world.scene().robot.push_height;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Rng rng(seed);
    State q = stateWithArmAt(world, d.get(), {0.5, 0.0, uniform(rng, -kPi, kPi)});
    double max_dz = 0, max_tilt = 0, simulated = 0;
    const auto watch = [&](int, const mjData* data) {
      const TcpPose p = tcpPose(world, data);  // kinematics of the step's start configuration
      max_dz = std::max(max_dz, std::abs(p.position.z() - h));
      max_tilt = std::max(max_tilt, p.tilt());
    };
    for (int attempts = 0; simulated < 2.0 - 1e-9 && attempts < 40; ++attempts) {
      const Twist2 v{uniform(rng, -0.2, 0.2), uniform(rng, -0.2, 0.2), uniform(rng, -1, 1)};
      const TransitionResult r = gamma(d.get(), q, v, 0.2, watch);
      if (!r.ok()) continue;  // out of reach or near a singularity: draw another twist
      q = r.state;
      simulated += 0.2;
    }
    EXPECT_NEAR(simulated, 2.0, 1e-9) << "seed " << seed;
    setArm(world, d.get(), q.robot());
    const TcpPose end = tcpPose(world, d.get());
    max_dz = std::max(max_dz, std::abs(end.position.z() - h));
    max_tilt = std::max(max_tilt, end.tilt());
    EXPECT_LT(max_dz, 0.002) << "seed " << seed;
    EXPECT_LT(max_tilt, kPi / 180) << "seed " << seed;
  }
}

TEST(Transition, TwistMovesTheToolAsCommanded) {
  World world(Scene{});
  MjDataPtr d = world.makeData();
  TransitionFunction gamma(world);
  const State q = stateWithArmAt(world, d.get(), {0.45, 0.1, 0.3});
  const TransitionResult r = gamma(d.get(), q, {0.1, -0.05, 0.5}, 0.4);
  ASSERT_TRUE(r.ok()) << r.reason;
  setArm(world, d.get(), r.state.robot());
  const TcpPose p = tcpPose(world, d.get());
  EXPECT_NEAR(p.position.x(), 0.45 + 0.04, 2e-3);
  EXPECT_NEAR(p.position.y(), 0.1 - 0.02, 2e-3);
  EXPECT_NEAR(wrapAngle(p.yaw() - 0.3), 0.2, 5e-3);
}

TEST(Transition, PushMovesTheObjectInTheTwistDirection) {
  Scene s;
  s.objects = {cube("a", 0.55, 0.0)};
  World world(s);
  MjDataPtr d = world.makeData();
  TransitionFunction gamma(world);
  // Fingers side by side along x (yaw pi/2): the leading finger pushes the cube's face.
  const State q = stateWithArmAt(world, d.get(), {0.48, 0.0, kPi / 2});
  const TransitionResult r = gamma(d.get(), q, {0.15, 0.0, 0.0}, 0.8);
  ASSERT_TRUE(r.ok()) << r.reason;
  const Pose2 after = r.state.object(0);
  EXPECT_GT(after.x - 0.55, 0.03);
  EXPECT_LT(std::abs(after.y), 0.01);
  EXPECT_EQ(r.touched_objects, std::vector<int>{0});
}

// A finger that has just touched a cube's face (moved up to it in 0.1 mm steps) then slips along
// it at `slip` m/s while opening the contact at `opening` m/s for 48 ms: how far the cube moves.
// A transit's back-off starts so (docs/experiments/2026-12-18-transit-separation.md).
double slipDisplacement(FrictionCone cone, double robot_friction, double opening, double slip) {
  Scene s;
  s.physics.friction_cone = cone;
  s.physics.robot_friction = robot_friction;
  s.objects = {cube("a", 0.55, 0.0)};
  World world(s);
  MjDataPtr d = world.makeData();
  TransitionFunction gamma(world);
  State q;
  double x = 0.46;  // fingers side by side along x (yaw pi/2): the leading one meets the face
  for (; x < 0.55; x += 1e-4) {
    q = stateWithArmAt(world, d.get(), {x, 0.0, kPi / 2});
    if (world.robotInCollision(q, d.get())) break;
  }
  EXPECT_LT(x, 0.55) << "the finger never touched the cube";
  const TransitionResult r = gamma(d.get(), q, {-opening, slip, 0.0}, 0.048);
  EXPECT_TRUE(r.ok()) << r.reason;
  const Pose2 a = q.object(0), b = r.state.object(0);
  return std::hypot(b.x - a.x, b.y - a.y);
}

// What moves the cube is the slip while the contact is still closed, under either cone: an
// elliptic (Coulomb) cone drags it as far as MuJoCo's pyramid does (within 15 %), a lower finger
// friction does not stop it, and opening the contact as fast as the finger slips does.
TEST(Transition, ASlippingFingerDragsABoxUnderEitherConeUnlessItOpensAsFast) {
  for (const double mu : {1.0, 0.5}) {
    const double pyramidal = slipDisplacement(FrictionCone::Pyramidal, mu, 0.02, 0.2);
    const double elliptic = slipDisplacement(FrictionCone::Elliptic, mu, 0.02, 0.2);
    EXPECT_GT(pyramidal, 5e-4) << "robot friction " << mu;
    EXPECT_NEAR(elliptic / pyramidal, 1.0, 0.15) << "robot friction " << mu;
    for (const FrictionCone cone : {FrictionCone::Pyramidal, FrictionCone::Elliptic})
      EXPECT_LT(slipDisplacement(cone, mu, 0.2, 0.2), 1e-5) << "robot friction " << mu;
  }
}

TEST(Transition, PushedObjectPushesTheNextOne) {
  Scene s;
  s.objects = {cube("a", 0.55, 0.0), cube("b", 0.62, 0.0)};
  World world(s);
  MjDataPtr d = world.makeData();
  TransitionFunction gamma(world);
  const State q = stateWithArmAt(world, d.get(), {0.48, 0.0, kPi / 2});
  const TransitionResult r = gamma(d.get(), q, {0.15, 0.0, 0.0}, 1.2);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(r.touched_objects, std::vector<int>{0});  // the arm touches only a ...
  EXPECT_GT(r.state.object(1).x - 0.62, 0.05);        // ... and a pushes b along
}

TEST(Transition, ObjectStopsSoonAfterContactEnds) {
  Scene s;
  s.objects = {cube("a", 0.55, 0.0)};
  World world(s);
  MjDataPtr d = world.makeData();
  TransitionFunction gamma(world);
  const State q = stateWithArmAt(world, d.get(), {0.48, 0.0, kPi / 2});
  TransitionResult r = gamma(d.get(), q, {0.2, 0.0, 0.0}, 0.6);
  ASSERT_TRUE(r.ok()) << r.reason;
  // Pull back: the cube slides on, then table friction stops it.
  r = gamma(d.get(), r.state, {-0.2, 0.0, 0.0}, 0.2);
  ASSERT_TRUE(r.ok()) << r.reason;
  const Twist2 v = r.state.objectVelocity(0);
  EXPECT_LT(std::hypot(v.vx, v.vy), 1e-3);
}

TEST(Transition, TwistThatTouchesNothingMovesNoObject) {
  Scene s;
  s.objects = {cube("a", 0.7, 0.3), cube("b", 0.7, -0.3)};
  World world(s);
  MjDataPtr d = world.makeData();
  TransitionFunction gamma(world);
  const State q = stateWithArmAt(world, d.get(), {0.4, 0.0, 0.0});
  const TransitionResult r = gamma(d.get(), q, {0.1, 0.0, 0.5}, 0.6);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_TRUE(r.touched_objects.empty());
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(r.state.object(i), q.object(i));
    EXPECT_EQ(r.state.objectVelocity(i), Twist2{});
  }
}

// The concurrent contacts an edge makes: none in free space; the hand and a, then a and b, when a
// pushed cube pushes the next.
TEST(Transition, CountsTheConcurrentObjectContactsOfAnEdge) {
  Scene s;
  s.objects = {cube("a", 0.55, 0.0), cube("b", 0.62, 0.0), cube("far", 0.7, 0.35)};
  World world(s);
  MjDataPtr d = world.makeData();
  TransitionFunction gamma(world);
  const State q = stateWithArmAt(world, d.get(), {0.44, 0.0, kPi / 2});
  const TransitionResult push = gamma(d.get(), q, {0.15, 0.0, 0.0}, 1.4);
  ASSERT_TRUE(push.ok()) << push.reason;
  EXPECT_GE(push.max_object_contact_pairs, 2);  // finger-a and a-b at once
  EXPECT_LE(push.max_object_contact_pairs, 4);  // both fingers at most, not every contact point
  EXPECT_GT(push.max_object_penetration, 0.0);
  const TransitionResult free = gamma(d.get(), q, {-0.1, 0.0, 0.0}, 0.4);
  ASSERT_TRUE(free.ok()) << free.reason;
  EXPECT_EQ(free.max_object_contact_pairs, 0);
  EXPECT_EQ(free.max_object_penetration, 0.0);
}

// The hand starts 3 mm short of the cube (the other tests' start at 0.48 m already presses a finger
// 8.5 mm into it). A cube pushed against a wall: the planner's soft model squeezes it in;
// with max_penetration set, the step that squeezes deeper is outside Q_valid.
TEST(Transition, ThePenetrationBoundRefusesASqueeze) {
  Scene s;
  s.objects = {cube("a", 0.55, 0.0)};
  ObstacleSpec wall;
  wall.id = "wall";
  wall.size_x = 0.04, wall.size_y = 0.4, wall.size_z = 0.15;
  wall.pose = {0.6, 0.0, 0.0};  // its face 5 mm beyond the cube's
  s.obstacles.push_back(wall);
  World world(s);
  MjDataPtr d = world.makeData();
  const State q = stateWithArmAt(world, d.get(), {0.44, 0.0, kPi / 2});
  const TransitionResult soft = TransitionFunction(world)(d.get(), q, {0.2, 0.0, 0.0}, 1.0);
  ASSERT_GT(soft.max_object_penetration, 0.002) << soft.reason;  // squeezed (or stopped) past 2 mm
  TransitionParams bounded;
  bounded.max_penetration = 0.002;
  const TransitionFunction gamma(world, bounded);
  const TransitionResult r = gamma(d.get(), q, {0.2, 0.0, 0.0}, 1.0);
  EXPECT_EQ(r.status, TransitionStatus::Invalid);
  EXPECT_EQ(r.validity, Validity::Squeezed);
  EXPECT_LT(r.steps, gamma.stepsFor(1.0));
  EXPECT_LE(r.max_object_penetration, soft.max_object_penetration);
  // A push that squeezes nothing is not refused.
  EXPECT_TRUE(gamma(d.get(), q, {-0.1, 0.0, 0.0}, 0.4).ok());

  // A start squeezed past the bound already (a finger about 3 mm into the cube, as an observed
  // state can be): backing away is allowed, pressing deeper is not.
  State pressed;
  double start_depth = 0;
  for (double x = 0.445; x < 0.48 && start_depth < 0.003; x += 0.0005) {
    pressed = stateWithArmAt(world, d.get(), {x, 0.0, kPi / 2});
    world.loadState(pressed, d.get());
    mj_forward(world.model(), d.get());
    start_depth = world.summarizeContacts(d.get()).deepest_object_penetration;
  }
  ASSERT_GT(start_depth, 0.003);
  ASSERT_LT(start_depth, 0.005);
  const TransitionResult away = gamma(d.get(), pressed, {-0.1, 0.0, 0.0}, 0.4);
  EXPECT_TRUE(away.ok()) << away.reason;
  EXPECT_LE(away.max_object_penetration, start_depth);
  const TransitionResult deeper = gamma(d.get(), pressed, {0.2, 0.0, 0.0}, 1.0);
  EXPECT_EQ(deeper.validity, Validity::Squeezed) << toString(deeper.status) << ": " << deeper.reason;
  EXPECT_GT(deeper.max_object_penetration, start_depth);
}

// With joint_limit_margin a push may not bring a joint within the margin of its limit, as the
// full executor's servo stops short of it; a start already within the margin may turn that joint
// away, not on. Joint 7 is turned (pure yaw twists) to within 0.35 rad of its upper limit, then a
// short turn ends inside a margin that the start is outside of.
TEST(Transition, JointLimitMarginRefusesAPushTowardsTheLimit) {
  World world(Scene{});
  MjDataPtr d = world.makeData();
  const TransitionFunction plain(world);
  const double kTurn = 0.096;  // s, 12 steps
  State q = stateWithArmAt(world, d.get(), {0.45, 0.1, 0.3});
  const auto gap = [](const State& s) { return panda::kJointUpper[6] - s.robot()[6]; };
  // Which way of yaw turns joint 7 towards its upper limit.
  const TransitionResult probe = plain(d.get(), q, {0, 0, 1.0}, kTurn);
  ASSERT_TRUE(probe.ok()) << probe.reason;
  const double towards = gap(probe.state) < gap(q) ? 1.0 : -1.0;
  for (int k = 0; k < 80 && gap(q) > 0.35; ++k) {
    const TransitionResult r = plain(d.get(), q, {0, 0, towards}, kTurn);
    ASSERT_TRUE(r.ok()) << "turn " << k << ": " << r.reason;
    q = r.state;
  }
  ASSERT_LE(gap(q), 0.35);
  ASSERT_GT(gap(q), 0.15);
  const TransitionResult turned = plain(d.get(), q, {0, 0, towards}, kTurn);
  ASSERT_TRUE(turned.ok()) << turned.reason;
  ASSERT_LT(gap(turned.state), gap(q) - 0.03);

  TransitionParams margined;
  margined.joint_limit_margin = 0.5 * (gap(q) + gap(turned.state));
  const TransitionFunction gamma(world, margined);
  const TransitionResult refused = gamma(d.get(), q, {0, 0, towards}, kTurn);
  EXPECT_EQ(refused.status, TransitionStatus::Invalid);
  EXPECT_EQ(refused.validity, Validity::JointLimit) << refused.reason;
  EXPECT_LT(refused.steps, gamma.stepsFor(kTurn));
  // The other way is free, and from inside the margin turning away is too, turning on is not.
  EXPECT_TRUE(gamma(d.get(), q, {0, 0, -towards}, kTurn).ok());
  EXPECT_TRUE(gamma(d.get(), turned.state, {0, 0, -towards}, kTurn).ok());
  EXPECT_EQ(gamma(d.get(), turned.state, {0, 0, towards}, kTurn).validity, Validity::JointLimit);
}

TEST(Transition, SameInputsGiveBitIdenticalOutputs) {
  Scene s;
  s.objects = {cube("a", 0.55, 0.0), cube("b", 0.6, 0.06, 0.4)};
  World world(s);
  MjDataPtr d1 = world.makeData(), d2 = world.makeData();
  TransitionFunction gamma(world);
  const State q = stateWithArmAt(world, d1.get(), {0.48, 0.0, kPi / 2});
  const TransitionResult a = gamma(d1.get(), q, {0.2, 0.05, 0.3}, 0.8);
  // A different mjData that has seen another rollout first must give the same result.
  (void)gamma(d2.get(), q, {-0.1, 0.1, -1.0}, 0.4);
  const TransitionResult b = gamma(d2.get(), q, {0.2, 0.05, 0.3}, 0.8);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.state, b.state);
  EXPECT_FALSE(a.touched_objects.empty());
  // Chaining two controls equals the rollout continued in the same mjData.
  const TransitionResult first = gamma(d1.get(), q, {0.2, 0.0, 0.0}, 0.4);
  const TransitionResult chained = gamma(d1.get(), first.state, {0.1, 0.1, 0.0}, 0.4);
  (void)gamma(d2.get(), q, {0.2, 0.0, 0.0}, 0.4);
  const TransitionResult continued = gamma.rollout(d2.get(), {0.1, 0.1, 0.0}, 0.4);
  EXPECT_EQ(chained.state, continued.state);
}

TEST(Transition, TwistIntoAStaticObstacleIsInvalid) {
  Scene s;
  ObstacleSpec wall;
  wall.id = "wall";
  wall.size_x = 0.04, wall.size_y = 0.4, wall.size_z = 0.15;
  wall.pose = {0.6, 0.0, 0.0};
  s.obstacles.push_back(wall);
  World world(s);
  MjDataPtr d = world.makeData();
  TransitionFunction gamma(world);
  const State q = stateWithArmAt(world, d.get(), {0.45, 0.0, 0.0});
  const TransitionResult r = gamma(d.get(), q, {0.2, 0.0, 0.0}, 1.0);
  EXPECT_EQ(r.status, TransitionStatus::Invalid);
  EXPECT_EQ(r.validity, Validity::RobotObstacle);
  EXPECT_LT(r.steps, gamma.stepsFor(1.0));
}

TEST(Transition, RejectsTwistsOutsideTheBoundsAndBadDurations) {
  World world(Scene{});
  MjDataPtr d = world.makeData();
  TransitionFunction gamma(world);
  const State q = stateWithArmAt(world, d.get(), {0.45, 0.0, 0.0});
  EXPECT_THROW(gamma(d.get(), q, {0.25, 0.0, 0.0}, 0.2), std::invalid_argument);
  EXPECT_THROW(gamma(d.get(), q, {0.0, 0.0, -1.5}, 0.2), std::invalid_argument);
  EXPECT_THROW(gamma(d.get(), q, {0.0, std::nan(""), 0.0}, 0.2), std::invalid_argument);
  EXPECT_THROW(gamma(d.get(), q, {0.1, 0.0, 0.0}, 0.201), std::invalid_argument);
  EXPECT_THROW(gamma(d.get(), q, {0.1, 0.0, 0.0}, 0.0), std::invalid_argument);
  TransitionParams slow;
  slow.max_linear_speed = 0.1;
  TransitionFunction real_robot(world, slow);
  EXPECT_THROW(real_robot(d.get(), q, {0.15, 0.0, 0.0}, 0.2), std::invalid_argument);
}

TEST(Transition, StartOffTheManifoldIsAProjectionFailure) {
  World world(Scene{});
  MjDataPtr d = world.makeData();
  TransitionFunction gamma(world);
  State q(0);
  q.setRobot(testing::kReadyJoints);  // hand well above the table
  const TransitionResult r = gamma(d.get(), q, {0.1, 0.0, 0.0}, 0.2);
  EXPECT_EQ(r.status, TransitionStatus::ProjectionFailed);
  EXPECT_EQ(r.steps, 0);
}

// A control that ends off M is refused, so that no node or executed state leaves M. The start is
// 3 mm above M (inside the 5 mm start tolerance). With the default height feedback the tool returns
// to M; with the feedback reversed (-5 / s) the error grows to 3 mm * e^(5 * 0.2) = 8 mm, past the
// tolerance, and the same control is refused, having run every step.
TEST(Transition, AControlThatEndsOffTheManifoldIsRefused) {
  World world(Scene{});
  MjDataPtr d = world.makeData();
  const double h = world.scene().robot.push_height;
  Rng rng(1);
  const auto high = solvePlanarIk(world, d.get(), {0.45, 0.1, 0.3}, h + 0.003, testing::kReadyJoints, rng);
  ASSERT_TRUE(high.has_value());
  State q(0);
  q.setRobot(*high);
  const Twist2 v{0.05, 0.0, 0.0};

  const TransitionResult held = TransitionFunction(world)(d.get(), q, v, 0.2);
  ASSERT_TRUE(held.ok()) << held.reason;
  setArm(world, d.get(), held.state.robot());
  EXPECT_LT(std::abs(tcpPose(world, d.get()).position.z() - h), 0.001);

  TransitionParams reversed;
  reversed.height_gain = -5;
  const TransitionResult drifted = TransitionFunction(world, reversed)(d.get(), q, v, 0.2);
  EXPECT_EQ(drifted.status, TransitionStatus::ProjectionFailed);
  EXPECT_NE(drifted.reason.find("the control ends off the manifold"), std::string::npos) << drifted.reason;
  EXPECT_EQ(drifted.steps, held.steps);
  setArm(world, d.get(), drifted.state.robot());
  EXPECT_GT(tcpPose(world, d.get()).position.z() - h, 0.006);
}

// The Jacobian projection fails, rather than clamps, at the manipulability threshold: with the
// threshold a hair above the lowest manipulability a rollout meets, the same rollout fails where it
// meets it; a hair below, it is the same rollout as with the default threshold, bit for bit.
TEST(Transition, ManipulabilityThresholdFailsTheControl) {
  World world(Scene{});
  MjDataPtr d = world.makeData();
  const State q = stateWithArmAt(world, d.get(), {0.45, 0.1, 0.3});
  const Twist2 v{0.15, 0.1, 0.8};
  const TransitionResult free = TransitionFunction(world)(d.get(), q, v, 0.4);
  ASSERT_TRUE(free.ok()) << free.reason;
  const double lowest = free.min_manipulability;
  ASSERT_GT(lowest, 0.01);

  TransitionParams above;
  above.min_manipulability = lowest * (1 + 1e-9);
  const TransitionResult failed = TransitionFunction(world, above)(d.get(), q, v, 0.4);
  EXPECT_EQ(failed.status, TransitionStatus::ProjectionFailed);
  EXPECT_NE(failed.reason.find("manipulability"), std::string::npos) << failed.reason;
  EXPECT_LT(failed.steps, free.steps);

  TransitionParams below;
  below.min_manipulability = lowest * (1 - 1e-9);
  const TransitionResult same = TransitionFunction(world, below)(d.get(), q, v, 0.4);
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same.state, free.state);
}

// A joint velocity beyond the Panda's limit fails the control before any step: the arm does not
// move at a clamped speed. (A null-space gain of 1000 / s asks the redundant joints for far more
// than their limits.)
TEST(Transition, JointVelocityLimitFailsTheControl) {
  World world(Scene{});
  MjDataPtr d = world.makeData();
  const State q = stateWithArmAt(world, d.get(), {0.45, 0.1, 0.3});
  TransitionParams greedy;
  greedy.nullspace_gain = 1000;
  const TransitionResult r = TransitionFunction(world, greedy)(d.get(), q, {0.05, 0.0, 0.0}, 0.2);
  EXPECT_EQ(r.status, TransitionStatus::ProjectionFailed);
  EXPECT_NE(r.reason.find("exceeds its limit"), std::string::npos) << r.reason;
  EXPECT_EQ(r.steps, 0);
  EXPECT_EQ(r.state.robot(), q.robot());
}

}  // namespace
}  // namespace kdrrf
