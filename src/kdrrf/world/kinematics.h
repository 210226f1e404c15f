// Forward kinematics, the 6x7 end-effector Jacobian and planar inverse kinematics of the arm,
// all from MuJoCo's model of the world (so they agree with what the physics does).
// Every function takes the caller's mjData: these are safe to call from many threads.
#pragma once

#include <array>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "kdrrf/model/random.h"
#include "kdrrf/world/world.h"

namespace kdrrf {

using Jacobian = Eigen::Matrix<double, 6, panda::kDof>;  // rows: linear (3), angular (3), world frame
using JointVector = Eigen::Matrix<double, panda::kDof, 1>;

inline JointVector toVector(const panda::Joints& q) { return Eigen::Map<const JointVector>(q.data()); }
inline panda::Joints toJoints(const JointVector& v) {
  panda::Joints q;
  for (int j = 0; j < panda::kDof; ++j) q[j] = v[j];
  return q;
}

// Pose of the tool centre point (fingertip centre, site "tcp") in the world frame.
struct TcpPose {
  Eigen::Vector3d position;
  Eigen::Matrix3d rotation;  // columns: the tool's x, y, z (approach) axes
  // Yaw of the tool's x axis about world z; meaningful when the tool points down.
  double yaw() const;
  // Angle between the tool's approach axis and straight down (roll/pitch error on the manifold).
  double tilt() const;
};

// Sets the arm's joints in d and runs mj_kinematics (objects as they are in d).
void setArm(const World& world, mjData* d, const panda::Joints& q);
panda::Joints readArm(const World& world, const mjData* d);
// Requires current kinematics (mj_kinematics) in d.
TcpPose tcpPose(const World& world, const mjData* d);
// Requires mj_kinematics and mj_comPos in d.
Jacobian tcpJacobian(const World& world, const mjData* d);
// The same for any model holding the arm (the full-physics world): its tool site and arm dofs.
TcpPose tcpPoseAt(const mjData* d, int site);
using ArmIndices = std::array<int, panda::kDof>;  // the arm's 7 dof (or qpos) addresses
Jacobian tcpJacobianAt(const mjModel* m, const mjData* d, int site, const ArmIndices& dofs);
// Yoshikawa's manipulability sqrt(det(J J^T)).
double manipulability(const Jacobian& j);

// Rotation of a tool pointing straight down with yaw `yaw`: Rz(yaw) * Rx(pi).
Eigen::Matrix3d downwardRotation(double yaw);

struct PlanarIkOptions {
  int max_iterations = 300;          // per attempt
  int random_restarts = 30;          // attempts after the seed, from uniformly random joints
  double position_tolerance = 1e-4;  // m
  double angle_tolerance = 1e-3;     // rad, of the orientation error
  double damping = 0.02;             // damped least squares lambda
  double limit_margin = 1e-3;        // solutions stay this far inside the joint limits (rad)
};

// Joint angles that put the tool centre point at (target.x, target.y, height) with yaw target.yaw,
// zero roll and pitch, within the joint limits. Damped least squares from `seed` first, then from
// random configurations drawn from `rng`. Returns nullopt when no attempt converges (for instance,
// an unreachable pose); never a configuration that misses the tolerances. Collisions are not checked.
std::optional<panda::Joints> solvePlanarIk(const World& world, mjData* scratch, const Pose2& target, double height,
                                           const panda::Joints& seed, Rng& rng, const PlanarIkOptions& options = {});

}  // namespace kdrrf
