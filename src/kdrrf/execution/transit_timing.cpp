#include "kdrrf/execution/transit_timing.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace kdrrf {

TransitStroke::TransitStroke(std::vector<JointVector> waypoints) : waypoints_(std::move(waypoints)), duration_(0) {
  if (waypoints_.size() < 2) throw std::invalid_argument("TransitStroke: fewer than two waypoints");
  arc_.assign(waypoints_.size(), 0.0);
  for (size_t k = 1; k < waypoints_.size(); ++k) arc_[k] = arc_[k - 1] + (waypoints_[k] - waypoints_[k - 1]).norm();
  const double length = arc_.back();
  if (!(length > 0)) throw std::invalid_argument("TransitStroke: the waypoints do not move");
  // Along segment k joint j moves at rate r = dq_j/ds (s the normalised arc), so its peak speed is
  // r * kMinimumJerkPeakSpeed / T and its peak acceleration r * kMinimumJerkPeakAcceleration / T^2.
  for (size_t k = 1; k < waypoints_.size(); ++k) {
    const double segment = arc_[k] - arc_[k - 1];
    if (!(segment > 0)) throw std::invalid_argument("TransitStroke: two consecutive waypoints are equal");
    for (int j = 0; j < panda::kDof; ++j) {
      const double rate = std::abs(waypoints_[k][j] - waypoints_[k - 1][j]) / segment * length;
      duration_ = std::max({duration_, kMinimumJerkPeakSpeed * rate / (0.5 * panda::kJointVelocityLimit[j]),
                            std::sqrt(kMinimumJerkPeakAcceleration * rate / (0.5 * panda::kJointAccelerationLimit[j]))});
    }
  }
  for (double& a : arc_) a /= length;
  arc_.back() = 1.0;
}

void TransitStroke::sample(double fraction, double seconds, JointVector& q, JointVector& qd) const {
  const double t = std::clamp(fraction, 0.0, 1.0);
  const double s = t * t * t * (10 - 15 * t + 6 * t * t);
  const double s_dot = 30 * t * t * (1 - t) * (1 - t) / seconds;
  // The segment that holds s: the last waypoint at or before it (the end belongs to the last one).
  const size_t k = std::min<size_t>(std::upper_bound(arc_.begin(), arc_.end(), s) - arc_.begin(), arc_.size() - 1) - 1;
  const double width = arc_[k + 1] - arc_[k];
  const JointVector direction = (waypoints_[k + 1] - waypoints_[k]) / width;
  q = waypoints_[k] + (s - arc_[k]) * direction;
  qd = s_dot * direction;
}

std::vector<TransitStroke> transitStrokes(const std::vector<panda::Joints>& path) {
  std::vector<TransitStroke> strokes;
  std::vector<JointVector> current;
  JointVector heading = JointVector::Zero();
  for (const panda::Joints& p : path) {
    const JointVector w = toVector(p);
    if (current.empty()) {
      current.push_back(w);
      continue;
    }
    const JointVector step = w - current.back();
    if (step.norm() == 0) continue;
    const JointVector direction = step.normalized();
    if (current.size() >= 2 && std::acos(std::clamp(direction.dot(heading), -1.0, 1.0)) > kStrokeTurn) {
      const JointVector corner = current.back();
      strokes.emplace_back(std::move(current));
      current = {corner};
    }
    current.push_back(w);
    heading = direction;
  }
  if (current.size() >= 2) strokes.emplace_back(std::move(current));
  return strokes;
}

}  // namespace kdrrf
