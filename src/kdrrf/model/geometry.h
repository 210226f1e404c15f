// Planar geometry shared by every layer: a pose in SE(2) and a twist in se(2).
#pragma once

#include <cmath>

namespace kdrrf {

inline constexpr double kPi = 3.14159265358979323846;

// Wraps an angle to (-pi, pi].
inline double wrapAngle(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a <= 0) a += 2 * kPi;
  return a - kPi;
}

// A pose in SE(2): position on the table plane and yaw about the world z axis.
struct Pose2 {
  double x = 0;
  double y = 0;
  double yaw = 0;
  bool operator==(const Pose2&) const = default;
};

// A twist in se(2), expressed in the world frame: linear velocity (vx, vy) of the end-effector's
// tool centre point and angular velocity omega about the world z axis.
struct Twist2 {
  double vx = 0;
  double vy = 0;
  double omega = 0;
  bool operator==(const Twist2&) const = default;
};

}  // namespace kdrrf
