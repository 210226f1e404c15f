#include "kdrrf/tasks/grasping_task.h"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "kdrrf/tasks/target_object.h"

namespace kdrrf {

GraspingTask::GraspingTask(const Scene& scene, const GraspingParams& params) : params_(params) {
  target_ = findTargetObject(scene, "grasping");
  const ObjectSpec& t = scene.objects[target_];
  // Tool yaw = object yaw + k pi/2: even k closes the fingers across size_y, odd k across size_x.
  const double gap = 2 * panda::kFingerHalfGap;
  const bool across_y = t.size_y < gap, across_x = t.size_x < gap;
  if (!across_x && !across_y)
    throw std::invalid_argument(
        fmt::format("task 'grasping': target '{}' ({} x {} m) does not fit between the open "
                    "fingers ({} m)",
                    t.id, t.size_x, t.size_y, gap));
  period_ = across_x && across_y ? kPi / 2 : kPi;
  offset_ = across_y ? 0.0 : kPi / 2;
}

Eigen::Vector2d GraspingTask::targetInHandFrame(const State& q, const Pose2& tcp) const {
  const Pose2 p = q.object(target_);
  const double dx = p.x - tcp.x, dy = p.y - tcp.y;
  const double c = std::cos(tcp.yaw), s = std::sin(tcp.yaw);
  // Tool axes of a downward tool, Rz(yaw) Rx(pi): x = (c, s), y = (s, -c).
  return {c * dx + s * dy, s * dx - c * dy};
}

double GraspingTask::yawError(const State& q, const Pose2& tcp) const {
  const double a = tcp.yaw - q.object(target_).yaw - offset_;
  return a - period_ * std::round(a / period_);
}

bool GraspingTask::goal(const State& q, const Pose2& tcp) const {
  const Eigen::Vector2d h = targetInHandFrame(q, tcp);
  return std::abs(h.x()) <= params_.region_half_depth && std::abs(h.y()) <= params_.region_half_width &&
         std::abs(yawError(q, tcp)) <= params_.eps_alpha;
}

double GraspingTask::heuristic(const State& q, const Pose2& tcp) const {
  const Pose2 p = q.object(target_);
  return params_.w_d * std::hypot(p.x - tcp.x, p.y - tcp.y) + params_.w_a * std::abs(yawError(q, tcp));
}

std::vector<Eigen::Vector3d> GraspingTask::objectGradients(const State& q, const Pose2& tcp) const {
  std::vector<Eigen::Vector3d> grad(q.numObjects(), Eigen::Vector3d::Zero());
  const Pose2 p = q.object(target_);
  const double dx = p.x - tcp.x, dy = p.y - tcp.y;
  const double dist = std::hypot(dx, dy);
  // d|p - tcp|/dp is the unit vector away from the tool (taken as 0 at the tool itself);
  // d|yawError|/d(object yaw) = -sign(yawError).
  if (dist > 0) grad[target_].head<2>() = params_.w_d * Eigen::Vector2d(dx, dy) / dist;
  const double e = yawError(q, tcp);
  grad[target_].z() = e > 0 ? -params_.w_a : e < 0 ? params_.w_a : 0.0;
  return grad;
}

}  // namespace kdrrf
