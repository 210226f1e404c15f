#include "kdrrf/model/footprint.h"

#include <cmath>

#include <gtest/gtest.h>

namespace kdrrf {
namespace {

Footprint square(double x, double y, double yaw, double size = 0.1) { return {{x, y, yaw}, size, size}; }

TEST(Footprint, CornersAreCounterClockwiseFromLocalMinusMinus) {
  const auto c = corners({{1.0, 2.0, 0.0}, 0.4, 0.2});
  EXPECT_NEAR(c[0].x(), 0.8, 1e-12);
  EXPECT_NEAR(c[0].y(), 1.9, 1e-12);
  EXPECT_NEAR(c[1].x(), 1.2, 1e-12);
  EXPECT_NEAR(c[1].y(), 1.9, 1e-12);
  EXPECT_NEAR(c[2].x(), 1.2, 1e-12);
  EXPECT_NEAR(c[2].y(), 2.1, 1e-12);
  EXPECT_NEAR(c[3].x(), 0.8, 1e-12);
  EXPECT_NEAR(c[3].y(), 2.1, 1e-12);
}

TEST(Footprint, RotatedCornersFollowTheYaw) {
  // A quarter turn maps the local (-x, -y) corner to the world (+x, -y) side.
  const auto c = corners({{0.0, 0.0, kPi / 2}, 0.4, 0.2});
  EXPECT_NEAR(c[0].x(), 0.1, 1e-12);
  EXPECT_NEAR(c[0].y(), -0.2, 1e-12);
}

TEST(Footprint, OverlapIsSymmetricAndNeedsSharedArea) {
  EXPECT_TRUE(overlaps(square(0, 0, 0), square(0.05, 0.05, 0)));
  EXPECT_TRUE(overlaps(square(0.05, 0.05, 0), square(0, 0, 0)));
  EXPECT_FALSE(overlaps(square(0, 0, 0), square(0.2, 0, 0)));
  // Edge to edge is touching, not overlapping, even for rotated pairs with rounded corners.
  EXPECT_FALSE(overlaps(square(0, 0, 0), square(0.1, 0, 0)));
  const double yaw = 0.7;
  EXPECT_FALSE(overlaps(square(0, 0, yaw), square(0.1 * std::cos(yaw), 0.1 * std::sin(yaw), yaw)));
}

TEST(Footprint, OverlapFindsTheSeparatingAxisOfRotatedRectangles) {
  // A diamond and a square off its diagonal: their bounding boxes overlap up to an offset of
  // 0.1207, but the diamond's edge separates them beyond (0.05 sqrt 2 + 0.1) / 2 = 0.0854.
  EXPECT_FALSE(overlaps(square(0, 0, kPi / 4), square(0.095, 0.095, 0)));
  EXPECT_TRUE(overlaps(square(0, 0, kPi / 4), square(0.08, 0.08, 0)));
  // A square inside another overlaps it.
  EXPECT_TRUE(overlaps(square(0, 0, 0, 1.0), square(0.1, 0.1, 0.3)));
}

TEST(Footprint, ContainsPointsInsideAndOnTheBoundary) {
  const Footprint r{{0.5, 0.0, kPi / 6}, 0.4, 0.2};
  EXPECT_TRUE(contains(r, {0.5, 0.0}));
  for (const Eigen::Vector2d& c : corners(r)) EXPECT_TRUE(contains(r, c));
  EXPECT_FALSE(contains(r, {0.5, 0.2}));
}

TEST(Footprint, ContainsFootprintChecksEveryCorner) {
  const Footprint table{{0.55, 0.0, 0.0}, 0.8, 1.0};
  EXPECT_TRUE(containsFootprint(table, square(0.55, 0.0, 1.0)));
  EXPECT_TRUE(containsFootprint(table, square(0.9, 0.0, 0.0)));      // flush with the edge
  EXPECT_FALSE(containsFootprint(table, square(0.9, 0.0, kPi / 4)));  // a corner pokes out
}

}  // namespace
}  // namespace kdrrf
