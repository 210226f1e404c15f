#include <cmath>

#include <gtest/gtest.h>

#include "fixtures.h"
#include "kdrrf/model/panda.h"

namespace kdrrf {
namespace {

using testing::kReadyJoints;
using testing::randomJoints;

// The MJCF's flange frame must be the DH table's at any configuration.
TEST(Kinematics, MjcfFlangeMatchesDhParameters) {
  World world(Scene{});
  MjDataPtr d = world.makeData();
  const int flange = mj_name2id(world.model(), mjOBJ_SITE, "flange");
  ASSERT_GE(flange, 0);
  Rng rng(42);
  std::vector<panda::Joints> configs = {panda::Joints{}, kReadyJoints};
  for (int k = 0; k < 50; ++k) configs.push_back(randomJoints(rng));
  for (const auto& q : configs) {
    setArm(world, d.get(), q);
    const Eigen::Isometry3d expected = panda::dhFlangePose(q);
    const Eigen::Vector3d p(d->site_xpos + 3 * flange);
    const Eigen::Matrix3d r = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->site_xmat + 9 * flange);
    // The MJCF is written from the DH table: the same frames up to rounding.
    EXPECT_LT((p - expected.translation()).norm(), 1e-6);
    const double angle = Eigen::AngleAxisd(r.transpose() * expected.rotation()).angle();
    EXPECT_LT(angle, 1e-6);
  }
}

// The published DH table puts the flange of the zero configuration at (0.088, 0, 0.926).
TEST(Kinematics, DhZeroConfigurationIsPublishedPose) {
  const Eigen::Isometry3d t = panda::dhFlangePose(panda::Joints{});
  EXPECT_NEAR(t.translation().x(), 0.088, 1e-9);
  EXPECT_NEAR(t.translation().y(), 0.0, 1e-9);
  EXPECT_NEAR(t.translation().z(), 0.333 + 0.316 + 0.384 - 0.107, 1e-9);
}

// J from mj_jacSite must predict how the tool moves for a small joint step.
TEST(Kinematics, JacobianMatchesFiniteDifferences) {
  World world(Scene{});
  MjDataPtr d = world.makeData();
  Rng rng(3);
  for (int k = 0; k < 10; ++k) {
    const panda::Joints q = randomJoints(rng);
    setArm(world, d.get(), q);
    mj_comPos(world.model(), d.get());
    const Jacobian jac = tcpJacobian(world, d.get());
    const TcpPose p0 = tcpPose(world, d.get());
    const double h = 1e-6;
    for (int j = 0; j < panda::kDof; ++j) {
      panda::Joints qj = q;
      qj[j] += h;
      setArm(world, d.get(), qj);
      const TcpPose p1 = tcpPose(world, d.get());
      const Eigen::Vector3d lin = (p1.position - p0.position) / h;
      const Eigen::AngleAxisd aa(p1.rotation * p0.rotation.transpose());
      const Eigen::Vector3d ang = aa.angle() * aa.axis() / h;
      EXPECT_LT((lin - jac.col(j).head<3>()).norm(), 1e-4);
      EXPECT_LT((ang - jac.col(j).tail<3>()).norm(), 1e-4);
    }
  }
}

TEST(Kinematics, PlanarIkReachesPosesOnTheManifold) {
  World world(Scene{});
  MjDataPtr d = world.makeData();
  const double h = world.scene().robot.push_height;
  Rng rng(11);
  int solved = 0;
  for (int k = 0; k < 20; ++k) {
    const Pose2 target{uniform(rng, 0.35, 0.7), uniform(rng, -0.3, 0.3), uniform(rng, -kPi, kPi)};
    const auto q = solvePlanarIk(world, d.get(), target, h, kReadyJoints, rng);
    if (!q) continue;
    ++solved;
    for (int j = 0; j < panda::kDof; ++j) {
      EXPECT_GE((*q)[j], panda::kJointLower[j]);
      EXPECT_LE((*q)[j], panda::kJointUpper[j]);
    }
    setArm(world, d.get(), *q);
    const TcpPose p = tcpPose(world, d.get());
    EXPECT_NEAR(p.position.x(), target.x, 2e-4);
    EXPECT_NEAR(p.position.y(), target.y, 2e-4);
    EXPECT_NEAR(p.position.z(), h, 2e-4);
    EXPECT_LT(p.tilt(), 2e-3);
    EXPECT_LT(std::abs(wrapAngle(p.yaw() - target.yaw)), 2e-3);
  }
  // Every pose in this box is within the Panda's reach.
  EXPECT_EQ(solved, 20);
}

TEST(Kinematics, UnreachablePoseFailsCleanly) {
  World world(Scene{});
  MjDataPtr d = world.makeData();
  Rng rng(5);
  PlanarIkOptions options;
  options.random_restarts = 5;
  EXPECT_FALSE(solvePlanarIk(world, d.get(), {1.5, 0.0, 0.0}, 0.01, kReadyJoints, rng, options).has_value());
  EXPECT_FALSE(solvePlanarIk(world, d.get(), {0.5, 0.0, 0.0}, 1.5, kReadyJoints, rng, options).has_value());
}

TEST(Kinematics, IkIsDeterministicForASeed) {
  World world(Scene{});
  MjDataPtr d = world.makeData();
  Rng a(9), b(9);
  const Pose2 target{0.5, 0.2, 1.0};
  const auto qa = solvePlanarIk(world, d.get(), target, 0.01, panda::Joints{}, a);
  const auto qb = solvePlanarIk(world, d.get(), target, 0.01, panda::Joints{}, b);
  ASSERT_TRUE(qa && qb);
  EXPECT_EQ(*qa, *qb);
}

}  // namespace
}  // namespace kdrrf
