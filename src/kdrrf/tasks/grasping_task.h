// Grasping (paper Sec. V, defined as in Ren et al. IROS 2022): clear the way until the target object
// can be grasped from the current tool pose, i.e. its centre lies in the grasp region G_R between
// the open fingers and the closing axis is within eps_alpha of a face normal of the target.
// Formulas and choices: docs/tasks.md.
#pragma once

#include "kdrrf/tasks/task.h"

namespace kdrrf {

struct GraspingParams {
  double eps_alpha = 0.2;  // rad: yaw tolerance to the nearest feasible grasp angle
  double w_d = 0.7;        // heuristic weight of the TCP-target distance (per m)
  double w_a = 0.3;        // heuristic weight of the yaw error (per rad)
  // G_R in the hand frame: |x_h| <= depth (along tool x, the fingers' thickness direction) and
  // |y_h| <= width (along tool y, the closing axis). Defaults: the finger pads (half thickness
  // 9 mm) stay fully on a 5 cm face, 0.025 - 0.009 > 0.015; a 5 cm cube fits between the open
  // fingers, kFingerHalfGap - 0.025 = 0.015.
  double region_half_depth = 0.015;  // m
  double region_half_width = 0.015;  // m
};

class GraspingTask final : public Task {
 public:
  // Throws std::invalid_argument unless exactly one object is the target and it fits between the
  // open fingers across at least one pair of faces. Parameters are taken as given (the registry
  // validates them).
  GraspingTask(const Scene& scene, const GraspingParams& params);

  std::string name() const override { return "grasping"; }
  bool goal(const State& q, const Pose2& tcp) const override;
  // h_g = w_d |p_tcp - p_target| + w_a |yawError|.
  double heuristic(const State& q, const Pose2& tcp) const override;
  std::vector<Eigen::Vector3d> objectGradients(const State& q, const Pose2& tcp) const override;

  int target() const { return target_; }
  const GraspingParams& params() const { return params_; }
  // The target's centre in the hand frame (x_h along tool x, y_h along tool y).
  Eigen::Vector2d targetInHandFrame(const State& q, const Pose2& tcp) const;
  // Signed angle from the nearest feasible grasp yaw to the tool yaw, in [-period/2, period/2].
  double yawError(const State& q, const Pose2& tcp) const;
  // Feasible tool yaws are target yaw + offset + k * period: period pi/2 when the target fits
  // between the fingers across both face pairs, pi when across one only.
  double graspPeriod() const { return period_; }
  double graspOffset() const { return offset_; }

 private:
  GraspingParams params_;
  int target_ = -1;
  double period_ = kPi / 2;
  double offset_ = 0;
};

}  // namespace kdrrf
