// Published facts about the Franka Emika Panda that the MJCF (models/panda_body.xml), the tests and
// the planners share: joint limits; velocity, acceleration and jerk limits of the joints and the
// end effector; the Craig DH parameters with a reference forward kinematics written from them
// alone (used to check the MJCF).
#pragma once

#include <array>

#include <Eigen/Geometry>

namespace kdrrf::panda {

inline constexpr int kDof = 7;
using Joints = std::array<double, kDof>;

// Franka Control Interface documentation, "Robot and interface specifications".
inline constexpr Joints kJointLower = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973};
inline constexpr Joints kJointUpper = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};
inline constexpr Joints kJointVelocityLimit = {2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100};
inline constexpr Joints kJointAccelerationLimit = {15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0};  // rad/s^2
inline constexpr Joints kJointJerkLimit = {7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0};  // rad/s^3
// The end effector's, in translation (m/s, m/s^2, m/s^3) and rotation (rad/s, rad/s^2, rad/s^3).
inline constexpr double kToolSpeedLimit = 1.7, kToolAccelerationLimit = 13.0, kToolJerkLimit = 6500.0;
inline constexpr double kToolAngularSpeedLimit = 2.5, kToolAngularAccelerationLimit = 25.0,
                        kToolAngularJerkLimit = 12500.0;

// Whether every joint of q is within its limits, the limits themselves included.
inline bool withinLimits(const Joints& q) {
  for (int j = 0; j < kDof; ++j)
    if (q[j] < kJointLower[j] || q[j] > kJointUpper[j]) return false;
  return true;
}

// Modified DH (Craig) parameters a_{i-1}, d_i, alpha_{i-1} for joints 1..7, then the flange.
struct DhRow {
  double a;
  double d;
  double alpha;
};
inline constexpr std::array<DhRow, 8> kDh = {{{0.0, 0.333, 0.0},
                                              {0.0, 0.0, -1.5707963267948966},
                                              {0.0, 0.316, 1.5707963267948966},
                                              {0.0825, 0.0, 1.5707963267948966},
                                              {-0.0825, 0.384, -1.5707963267948966},
                                              {0.0, 0.0, 1.5707963267948966},
                                              {0.088, 0.0, 1.5707963267948966},
                                              {0.0, 0.107, 0.0}}};

// Distance from the flange to the fingertip centre of the Franka Hand, along the flange z axis.
inline constexpr double kFlangeToTcp = 0.1034;
// The hand is mounted rotated by -45 deg about the flange z axis.
inline constexpr double kHandMountYaw = -0.7853981633974483;
// Half of the open gap between the fingers' inner faces, and the fingers' extent along the approach.
inline constexpr double kFingerHalfGap = 0.04;
inline constexpr double kFingerLength = 0.045;
inline constexpr double kFingerHalfThickness = 0.009;

// Flange pose in the robot base frame from the DH table alone (no MuJoCo): T = prod RotX(alpha)
// TransX(a) RotZ(q) TransZ(d).
Eigen::Isometry3d dhFlangePose(const Joints& q);

// The robot body tree as an MJCF <body> element (generated from models/panda_body.xml).
const char* bodyMjcf();

}  // namespace kdrrf::panda
