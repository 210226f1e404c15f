#include "kdrrf/tasks/task.h"

#include <limits>

namespace kdrrf {

double Task::leastObjectTravel(const State&) const { return std::numeric_limits<double>::quiet_NaN(); }

std::vector<Eigen::Vector3d> Task::objectGradients(const State& q, const Pose2& tcp) const {
  return numericObjectGradients(q, tcp);
}

std::vector<Eigen::Vector3d> Task::numericObjectGradients(const State& q, const Pose2& tcp) const {
  std::vector<Eigen::Vector3d> grad(q.numObjects(), Eigen::Vector3d::Zero());
  State probe = q;
  for (int i = 0; i < q.numObjects(); ++i) {
    const Pose2 p = q.object(i);
    for (int k = 0; k < 3; ++k) {
      Pose2 plus = p, minus = p;
      double* a = k == 0 ? &plus.x : k == 1 ? &plus.y : &plus.yaw;
      double* b = k == 0 ? &minus.x : k == 1 ? &minus.y : &minus.yaw;
      *a += kGradientStep;
      *b -= kGradientStep;
      probe.setObject(i, plus);
      const double hp = heuristic(probe, tcp);
      probe.setObject(i, minus);
      const double hm = heuristic(probe, tcp);
      grad[i][k] = (hp - hm) / (2 * kGradientStep);
    }
    probe.setObject(i, p);
  }
  return grad;
}

}  // namespace kdrrf
