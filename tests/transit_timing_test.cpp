// The full executor's transit timing (execution/transit_timing.h): strokes split at corners only,
// and the reference they give stays within half the Panda's velocity and acceleration limits.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "kdrrf/execution/transit_timing.h"
#include "kdrrf/model/random.h"

namespace kdrrf {
namespace {

// A Cartesian-like line: many small steps along one joint-space direction, with a little wobble.
std::vector<panda::Joints> denseLine(const JointVector& from, const JointVector& to, int steps, Rng& rng) {
  std::vector<panda::Joints> path;
  for (int k = 0; k <= steps; ++k) {
    JointVector q = from + (static_cast<double>(k) / steps) * (to - from);
    if (k > 0 && k < steps)
      for (int j = 0; j < panda::kDof; ++j) q[j] += uniform(rng, -1e-4, 1e-4);
    path.push_back(toJoints(q));
  }
  return path;
}

TEST(TransitTiming, AStraightDenseLineIsOneStrokeAndACornerStartsAnother) {
  Rng rng(1);
  const JointVector a = JointVector::Zero();
  JointVector b = a, c = a;
  b[1] = 0.4;               // joint 2 only
  c = b, c[0] = 0.4;        // then joint 1 only: a 90 degree corner
  std::vector<panda::Joints> path = denseLine(a, b, 16, rng);
  const std::vector<panda::Joints> across = denseLine(b, c, 8, rng);
  path.insert(path.end(), across.begin() + 1, across.end());
  path.insert(path.begin() + 3, path[3]);  // a repeated waypoint is dropped, not a stroke of its own
  const std::vector<TransitStroke> strokes = transitStrokes(path);
  ASSERT_EQ(strokes.size(), 2u);
  EXPECT_EQ(strokes[0].waypoints().size(), 17u);
  EXPECT_EQ(strokes[1].waypoints().size(), 9u);
  EXPECT_TRUE(strokes[0].waypoints().back().isApprox(toVector(path[17])));  // they meet at the corner
  EXPECT_TRUE(strokes[1].waypoints().front().isApprox(toVector(path[17])));
  EXPECT_TRUE(transitStrokes({path[0]}).empty());
  EXPECT_TRUE(transitStrokes({path[0], path[0]}).empty());
}

TEST(TransitTiming, TheReferenceStaysWithinHalfTheVelocityAndAccelerationLimits) {
  Rng rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    // Three strokes of random lengths (short ones are the ones that used to ask too much).
    std::vector<panda::Joints> path;
    JointVector q = JointVector::Zero();
    for (int leg = 0; leg < 3; ++leg) {
      JointVector to = q;
      const double scale = leg == 1 ? 0.01 : 0.5;
      for (int j = 0; j < panda::kDof; ++j) to[j] += uniform(rng, -scale, scale);
      const std::vector<panda::Joints> line = denseLine(q, to, 1 + static_cast<int>(uniform(rng, 0, 20)), rng);
      path.insert(path.end(), line.begin() + (path.empty() ? 0 : 1), line.end());
      q = to;
    }
    for (const TransitStroke& stroke : transitStrokes(path)) {
      const double seconds = stroke.duration();
      ASSERT_GT(seconds, 0);
      JointVector p, v, p0, v0;
      stroke.sample(0, seconds, p0, v0);
      EXPECT_TRUE(p0.isApprox(stroke.waypoints().front()));
      EXPECT_NEAR(v0.norm(), 0, 1e-12);
      stroke.sample(1, seconds, p, v);
      EXPECT_TRUE(p.isApprox(stroke.waypoints().back()));
      EXPECT_NEAR(v.norm(), 0, 1e-12);
      // Fine samples: the speed within the limit everywhere, and the acceleration (finite
      // differences of the velocity) within it wherever no inner waypoint's small turn falls
      // between two samples; there the velocity turns by at most kStrokeTurn, at a constant speed.
      const int n = 4000;
      const double h = seconds / n;
      JointVector prev_v = v0;
      for (int i = 1; i <= n; ++i) {
        stroke.sample(static_cast<double>(i) / n, seconds, p, v);
        const JointVector acc = (v - prev_v) / h;
        for (int j = 0; j < panda::kDof; ++j) {
          EXPECT_LE(std::abs(v[j]), 0.5 * panda::kJointVelocityLimit[j] * (1 + 1e-9)) << "joint " << j;
          const double jump = kStrokeTurn * v.norm() / h + 1e-9;  // 2 sin(turn / 2) <= turn
          EXPECT_LE(std::abs(acc[j]), 0.5 * panda::kJointAccelerationLimit[j] * 1.01 + jump) << "joint " << j;
        }
        prev_v = v;
      }
    }
  }
}

TEST(TransitTiming, TheSlowestJointSetsTheDuration) {
  // One segment: joint 2 (7.5 rad/s^2) moves 0.01 rad. The acceleration bound, not the speed one,
  // rules a short step: sqrt(5.77 * 0.01 / 3.75) = 0.124 s against 1.875 * 0.01 / 1.0875 = 0.017 s.
  JointVector a = JointVector::Zero(), b = a;
  b[1] = 0.01;
  const std::vector<TransitStroke> s = transitStrokes({toJoints(a), toJoints(b)});
  ASSERT_EQ(s.size(), 1u);
  EXPECT_NEAR(s[0].duration(), std::sqrt(kMinimumJerkPeakAcceleration * 0.01 / (0.5 * 7.5)), 1e-12);
  // A long one: joint 1 moves 2 rad, and the speed bound rules.
  b = a, b[0] = 2.0;
  EXPECT_NEAR(transitStrokes({toJoints(a), toJoints(b)})[0].duration(), kMinimumJerkPeakSpeed * 2.0 / (0.5 * 2.175),
              1e-12);
}

}  // namespace
}  // namespace kdrrf
