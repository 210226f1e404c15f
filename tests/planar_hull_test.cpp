// Convex hull (monotone chain), polygon distance and rectangle footprints.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "kdrrf/model/random.h"
#include "kdrrf/tasks/planar_hull.h"

namespace kdrrf {
namespace {

Polygon2 square(double cx, double cy, double half) {
  return {{cx - half, cy - half}, {cx + half, cy - half}, {cx + half, cy + half}, {cx - half, cy + half}};
}

double signedArea(const Polygon2& p) {
  double a = 0;
  for (size_t k = 0; k < p.size(); ++k) {
    const Point2& u = p[k];
    const Point2& v = p[(k + 1) % p.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return a / 2;
}

TEST(PlanarHull, SquareWithInteriorAndCollinearPoints) {
  std::vector<Point2> pts = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.5, 0}, {1, 0.25}, {0.2, 0.7}, {0, 0}};
  const Polygon2 h = convexHull(pts);
  ASSERT_EQ(h.size(), 4u);
  EXPECT_EQ(h[0], Point2(0, 0));  // lowest x, then lowest y
  EXPECT_EQ(h[1], Point2(1, 0));  // counter-clockwise
  EXPECT_EQ(h[2], Point2(1, 1));
  EXPECT_EQ(h[3], Point2(0, 1));
  EXPECT_DOUBLE_EQ(signedArea(h), 1.0);
}

TEST(PlanarHull, DegenerateInputs) {
  EXPECT_TRUE(convexHull({}).empty());
  EXPECT_EQ(convexHull({{1, 2}, {1, 2}}).size(), 1u);
  const Polygon2 line = convexHull({{0, 0}, {2, 2}, {1, 1}, {0.5, 0.5}});
  ASSERT_EQ(line.size(), 2u);
  EXPECT_EQ(line[0], Point2(0, 0));
  EXPECT_EQ(line[1], Point2(2, 2));
}

// Every input point lies inside or on the hull, and the hull turns left at every vertex.
TEST(PlanarHull, RandomPointsAreEnclosed) {
  Rng rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Point2> pts;
    const int n = 3 + uniformIndex(rng, 40);
    for (int i = 0; i < n; ++i) pts.emplace_back(uniform(rng, -1, 1), uniform(rng, -1, 1));
    const Polygon2 h = convexHull(pts);
    ASSERT_GE(h.size(), 3u);
    for (size_t k = 0; k < h.size(); ++k) {
      const Point2 e = h[(k + 1) % h.size()] - h[k];
      const Point2 f = h[(k + 2) % h.size()] - h[(k + 1) % h.size()];
      EXPECT_GT(e.x() * f.y() - e.y() * f.x(), 0);
      for (const Point2& p : pts) {
        const Point2 r = p - h[k];
        EXPECT_GE(e.x() * r.y() - e.y() * r.x(), -1e-12);
      }
    }
  }
}

TEST(PolygonDistance, SeparatedTouchingOverlappingContained) {
  const Polygon2 a = square(0, 0, 0.5);
  EXPECT_DOUBLE_EQ(convexPolygonDistance(a, square(2, 0, 0.5)), 1.0);             // edge to edge
  EXPECT_DOUBLE_EQ(convexPolygonDistance(a, square(2, 2, 0.5)), std::sqrt(2.0));  // corner to corner
  EXPECT_DOUBLE_EQ(convexPolygonDistance(a, square(1, 0.3, 0.5)), 0.0);           // touching edges
  EXPECT_DOUBLE_EQ(convexPolygonDistance(a, square(0.7, 0.7, 0.5)), 0.0);         // overlapping
  EXPECT_DOUBLE_EQ(convexPolygonDistance(a, square(0.1, 0, 0.1)), 0.0);           // b inside a
  EXPECT_DOUBLE_EQ(convexPolygonDistance(square(0.1, 0, 0.1), a), 0.0);           // a inside b
  // A point and a segment as degenerate polygons.
  EXPECT_DOUBLE_EQ(convexPolygonDistance(a, {{0, 3}}), 2.5);
  EXPECT_DOUBLE_EQ(convexPolygonDistance(a, {{0.2, 0.1}}), 0.0);
  EXPECT_DOUBLE_EQ(convexPolygonDistance({{-2, 1.5}, {2, 1.5}}, a), 1.0);
  EXPECT_DOUBLE_EQ(convexPolygonDistance({{-2, 0}, {2, 0}}, a), 0.0);  // crossing
}

// The distance agrees with a brute-force sampled boundary distance on random rectangles.
TEST(PolygonDistance, MatchesSampledBoundaries) {
  Rng rng(11);
  int overlapping = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Pose2 pa{uniform(rng, -0.1, 0.1), uniform(rng, -0.1, 0.1), uniform(rng, -kPi, kPi)};
    const Pose2 pb{uniform(rng, -0.1, 0.1), uniform(rng, -0.1, 0.1), uniform(rng, -kPi, kPi)};
    const double d = rectangleDistance(pa, 0.05, 0.04, pb, 0.06, 0.05);
    const auto ca = rectangleCorners(pa, 0.05, 0.04);
    const auto cb = rectangleCorners(pb, 0.06, 0.05);
    double sampled = 1e9;
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k <= 200; ++k) {
        const Point2 p = ca[i] + (ca[(i + 1) % 4] - ca[i]) * (k / 200.0);
        for (int j = 0; j < 4; ++j) sampled = std::min(sampled, pointSegmentDistance(p, cb[j], cb[(j + 1) % 4]));
      }
    if (d == 0) {
      // Overlap: the boundaries cross (the sampled boundary distance is within the sampling step)
      // or one rectangle holds a corner, and so all, of the other.
      const Polygon2 a(ca.begin(), ca.end()), b(cb.begin(), cb.end());
      const bool a_holds_b = convexPolygonDistance(a, {cb[0]}) == 0.0;
      const bool b_holds_a = convexPolygonDistance(b, {ca[0]}) == 0.0;
      EXPECT_TRUE(sampled < 2e-4 || a_holds_b || b_holds_a) << "trial " << trial << ": sampled " << sampled;
      ++overlapping;
    } else {
      EXPECT_NEAR(d, sampled, 2e-4);
      EXPECT_LE(d, sampled + 1e-12);
    }
  }
  EXPECT_GT(overlapping, 10);  // both branches are exercised
  EXPECT_LT(overlapping, 190);
}

// Nearly touching but apart, by a gap known exactly: edge to edge along x, and a corner of a
// rectangle turned by 45 degrees pointing at a face.
TEST(PolygonDistance, NearButSeparatedPairsHaveTheirExactGap) {
  const double gap = 1e-4;
  // a spans x in [-0.025, 0.025]; b (0.06 wide) starts `gap` beyond.
  EXPECT_NEAR(rectangleDistance({0, 0, 0}, 0.05, 0.04, {0.025 + gap + 0.03, 0.01, 0}, 0.06, 0.05), gap, 1e-12);
  // A square of side 0.04 turned by 45 degrees reaches 0.02 * sqrt(2) from its centre along x.
  const double reach = 0.02 * std::sqrt(2.0);
  EXPECT_NEAR(rectangleDistance({0, 0, 0}, 0.05, 0.04, {0.025 + gap + reach, 0, kPi / 4}, 0.04, 0.04), gap, 1e-12);
  EXPECT_GT(rectangleDistance({0, 0, 0}, 0.05, 0.04, {0.025 + gap + reach, 0, kPi / 4}, 0.04, 0.04), 0.0);
}

TEST(RectangleCorners, RotatedCounterClockwise) {
  const auto c = rectangleCorners({1, 2, kPi / 2}, 0.4, 0.2);
  // Rotated by 90 deg: the x edge (0.4) now runs along world y.
  EXPECT_NEAR(c[0].x(), 1.1, 1e-12);
  EXPECT_NEAR(c[0].y(), 1.8, 1e-12);
  EXPECT_NEAR(c[2].x(), 0.9, 1e-12);
  EXPECT_NEAR(c[2].y(), 2.2, 1e-12);
  EXPECT_NEAR(signedArea(Polygon2(c.begin(), c.end())), 0.08, 1e-12);
}

}  // namespace
}  // namespace kdrrf
