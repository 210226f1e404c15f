#include <cmath>

#include <gtest/gtest.h>

#include "kdrrf/world/box_separation.h"

namespace kdrrf {
namespace {

constexpr mjtNum kIdentity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

// Row-major rotation about z by `yaw`.
std::array<mjtNum, 9> aboutZ(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c, -s, 0, s, c, 0, 0, 0, 1};
}

TEST(BoxSeparation, FaceToFaceIsTheDistanceAlongTheFaceNormal) {
  const mjtNum finger[3] = {0.009, 0.011, 0.0225}, cube[3] = {0.025, 0.025, 0.025};
  const mjtNum at_finger[3] = {-0.025 - 0.009 - 0.004, 0.003, 0.03}, at_cube[3] = {0, 0, 0.025};
  const BoxSeparation s = boxSeparation(at_finger, kIdentity, finger, at_cube, kIdentity, cube);
  EXPECT_NEAR(s.gap, 0.004, 1e-12);
  EXPECT_NEAR(s.axis[0], -1.0, 1e-12);  // from the cube to the finger
  // Swapped, the axis points the other way.
  const BoxSeparation t = boxSeparation(at_cube, kIdentity, cube, at_finger, kIdentity, finger);
  EXPECT_NEAR(t.gap, 0.004, 1e-12);
  EXPECT_NEAR(t.axis[0], 1.0, 1e-12);
}

TEST(BoxSeparation, OverlapIsNegativeAndItsDepth) {
  const mjtNum half[3] = {0.025, 0.025, 0.025};
  const mjtNum p1[3] = {0.048, 0.01, 0}, p2[3] = {0, 0, 0};
  const BoxSeparation s = boxSeparation(p1, kIdentity, half, p2, kIdentity, half);
  EXPECT_NEAR(s.gap, -0.002, 1e-12);
  EXPECT_NEAR(s.axis[0], 1.0, 1e-12);
}

// Edge to face, one cube turned by 45 degrees about z: its vertical edge 3 mm from the other's
// face; the best axis is that face's normal, so the gap is exact.
TEST(BoxSeparation, ARotatedCornerIsAtItsTrueDistance) {
  const mjtNum half[3] = {0.025, 0.025, 0.025};
  const auto turned = aboutZ(M_PI / 4);
  const double corner = 0.025 * std::sqrt(2.0);
  const mjtNum p1[3] = {0.025 + corner + 0.003, 0, 0}, p2[3] = {0, 0, 0};
  const BoxSeparation s = boxSeparation(p1, turned.data(), half, p2, kIdentity, half);
  EXPECT_NEAR(s.gap, 0.003, 1e-12);
  // Edge to edge (both turned, vertical edges facing 3 mm apart): never more than the true
  // distance, and at least 1/sqrt(3) of it.
  const mjtNum p3[3] = {2 * corner + 0.003, 0, 0};
  const BoxSeparation e = boxSeparation(p3, turned.data(), half, p2, turned.data(), half);
  EXPECT_LE(e.gap, 0.003 + 1e-12);
  EXPECT_GT(e.gap, 0.003 / std::sqrt(3.0));
}

}  // namespace
}  // namespace kdrrf
