#include "kdrrf/world/kinematics.h"

#include <algorithm>
#include <cmath>

namespace kdrrf {

double TcpPose::yaw() const { return std::atan2(rotation(1, 0), rotation(0, 0)); }

double TcpPose::tilt() const {
  const double c = std::clamp(-rotation(2, 2), -1.0, 1.0);
  return std::acos(c);
}

void setArm(const World& world, mjData* d, const panda::Joints& q) {
  for (int j = 0; j < panda::kDof; ++j) d->qpos[world.robotQpos(j)] = q[j];
  mujocoCall(d, "mj_kinematics", [&] { mj_kinematics(world.model(), d); });
}

panda::Joints readArm(const World& world, const mjData* d) {
  panda::Joints q;
  for (int j = 0; j < panda::kDof; ++j) q[j] = d->qpos[world.robotQpos(j)];
  return q;
}

TcpPose tcpPose(const World& world, const mjData* d) { return tcpPoseAt(d, world.tcpSite()); }

Jacobian tcpJacobian(const World& world, const mjData* d) {
  ArmIndices dofs;
  for (int j = 0; j < panda::kDof; ++j) dofs[j] = world.robotDof(j);
  return tcpJacobianAt(world.model(), d, world.tcpSite(), dofs);
}

TcpPose tcpPoseAt(const mjData* d, int s) {
  TcpPose p;
  p.position = Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * s);
  p.rotation = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->site_xmat + 9 * s);
  return p;
}

Jacobian tcpJacobianAt(const mjModel* m, const mjData* d, int site, const ArmIndices& dofs) {
  // mj_jacSite writes 3 x nv row-major blocks; keep only the arm's columns.
  thread_local std::vector<mjtNum> jacp, jacr;
  jacp.resize(3 * m->nv);
  jacr.resize(3 * m->nv);
  mujocoCall(nullptr, "mj_jacSite", [&] { mj_jacSite(m, d, jacp.data(), jacr.data(), site); });
  Jacobian j;
  for (int c = 0; c < panda::kDof; ++c) {
    const int dof = dofs[c];
    for (int r = 0; r < 3; ++r) {
      j(r, c) = jacp[r * m->nv + dof];
      j(3 + r, c) = jacr[r * m->nv + dof];
    }
  }
  return j;
}

double manipulability(const Jacobian& j) {
  const double det = (j * j.transpose()).determinant();
  return det > 0 ? std::sqrt(det) : 0.0;
}

Eigen::Matrix3d downwardRotation(double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

namespace {

// 6-D pose error (position, rotation vector) taking `current` to `goal`, world frame.
Eigen::Matrix<double, 6, 1> poseError(const TcpPose& current, const Eigen::Vector3d& goal_p,
                                      const Eigen::Matrix3d& goal_r) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = goal_p - current.position;
  const Eigen::AngleAxisd aa(goal_r * current.rotation.transpose());
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

}  // namespace

std::optional<panda::Joints> solvePlanarIk(const World& world, mjData* scratch, const Pose2& target, double height,
                                           const panda::Joints& seed, Rng& rng, const PlanarIkOptions& options) {
  const mjModel* m = world.model();
  const Eigen::Vector3d goal_p(target.x, target.y, height);
  const Eigen::Matrix3d goal_r = downwardRotation(target.yaw);
  const double lambda2 = options.damping * options.damping;

  JointVector lower, upper;
  for (int j = 0; j < panda::kDof; ++j) {
    lower[j] = panda::kJointLower[j] + options.limit_margin;
    upper[j] = panda::kJointUpper[j] - options.limit_margin;
  }

  for (int attempt = 0; attempt <= options.random_restarts; ++attempt) {
    JointVector q;
    if (attempt == 0) {
      q = toVector(seed).cwiseMax(lower).cwiseMin(upper);
    } else {
      for (int j = 0; j < panda::kDof; ++j) q[j] = uniform(rng, lower[j], upper[j]);
    }
    for (int it = 0; it < options.max_iterations; ++it) {
      setArm(world, scratch, toJoints(q));
      const TcpPose pose = tcpPose(world, scratch);
      const Eigen::Matrix<double, 6, 1> e = poseError(pose, goal_p, goal_r);
      if (e.head<3>().norm() < options.position_tolerance && e.tail<3>().norm() < options.angle_tolerance)
        return toJoints(q);
      mujocoCall(scratch, "mj_comPos", [&] { mj_comPos(m, scratch); });
      const Jacobian jac = tcpJacobian(world, scratch);
      // Damped least squares step, then back inside the limits: the search stays in the valid box.
      const Eigen::Matrix<double, 6, 6> jjt = jac * jac.transpose() + lambda2 * Eigen::Matrix<double, 6, 6>::Identity();
      JointVector dq = jac.transpose() * jjt.ldlt().solve(e);
      const double step = dq.cwiseAbs().maxCoeff();
      if (step > 0.3) dq *= 0.3 / step;  // trust region: large steps wander across branches
      q = (q + dq).cwiseMax(lower).cwiseMin(upper);
    }
  }
  return std::nullopt;
}

}  // namespace kdrrf
