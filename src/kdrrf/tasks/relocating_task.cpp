#include "kdrrf/tasks/relocating_task.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "kdrrf/tasks/target_object.h"

namespace kdrrf {

RelocatingTask::RelocatingTask(const Scene& scene, const RelocatingParams& params) : params_(params) {
  target_ = findTargetObject(scene, "relocating");
  const TableSpec& t = scene.table;
  const double x0 = t.center_x - t.size_x / 2, x1 = t.center_x + t.size_x / 2;
  const double y0 = t.center_y - t.size_y / 2, y1 = t.center_y + t.size_y / 2;
  if (!(params.goal_x >= x0 && params.goal_x <= x1))
    throw std::invalid_argument(fmt::format("task.goal_x: {} is off the table (x in [{}, {}])", params.goal_x, x0, x1));
  if (!(params.goal_y >= y0 && params.goal_y <= y1))
    throw std::invalid_argument(fmt::format("task.goal_y: {} is off the table (y in [{}, {}])", params.goal_y, y0, y1));
}

bool RelocatingTask::goal(const State& q, const Pose2&) const {
  const Pose2 p = q.object(target_);
  return std::hypot(p.x - params_.goal_x, p.y - params_.goal_y) <= params_.goal_radius;
}

double RelocatingTask::leastObjectTravel(const State& q) const {
  const Pose2 p = q.object(target_);
  return std::max(0.0, std::hypot(p.x - params_.goal_x, p.y - params_.goal_y) - params_.goal_radius);
}

double RelocatingTask::heuristic(const State& q, const Pose2& tcp) const {
  const Pose2 p = q.object(target_);
  return std::hypot(p.x - tcp.x, p.y - tcp.y) + std::hypot(p.x - params_.goal_x, p.y - params_.goal_y);
}

std::vector<Eigen::Vector3d> RelocatingTask::objectGradients(const State& q, const Pose2& tcp) const {
  std::vector<Eigen::Vector3d> grad(q.numObjects(), Eigen::Vector3d::Zero());
  const Pose2 p = q.object(target_);
  // Sum of the unit vectors from the tool and from the goal centre to the target (a term is taken
  // as 0 where its distance vanishes).
  const Eigen::Vector2d c(p.x, p.y);
  for (const Eigen::Vector2d& from : {Eigen::Vector2d(tcp.x, tcp.y), Eigen::Vector2d(params_.goal_x, params_.goal_y)}) {
    const Eigen::Vector2d d = c - from;
    const double n = d.norm();
    if (n > 0) grad[target_].head<2>() += d / n;
  }
  return grad;
}

}  // namespace kdrrf
