// The system state q = (q_R, q_1..q_N) of the paper (Sec. III-A): the arm's 7 joint angles and each
// object's pose in SE(2), plus each object's planar velocity, which a rollout needs to continue
// exactly where it stopped (the arm's velocity is set by every control, so it is not state).
// Stored flat in one vector: (7 + 6N) doubles, 1784 bytes for N = 36.
#pragma once

#include <span>
#include <vector>

#include "kdrrf/model/geometry.h"
#include "kdrrf/model/panda.h"

namespace kdrrf {

class State {
 public:
  State() = default;
  explicit State(int num_objects) : v_(panda::kDof + 6 * num_objects, 0.0) {}

  int numObjects() const { return static_cast<int>((v_.size() - panda::kDof) / 6); }

  panda::Joints robot() const {
    panda::Joints q;
    for (int j = 0; j < panda::kDof; ++j) q[j] = v_[j];
    return q;
  }
  void setRobot(const panda::Joints& q) {
    for (int j = 0; j < panda::kDof; ++j) v_[j] = q[j];
  }

  Pose2 object(int i) const {
    const double* p = &v_[poseIndex(i)];
    return {p[0], p[1], p[2]};
  }
  void setObject(int i, const Pose2& pose) {
    double* p = &v_[poseIndex(i)];
    p[0] = pose.x, p[1] = pose.y, p[2] = pose.yaw;
  }

  Twist2 objectVelocity(int i) const {
    const double* p = &v_[velocityIndex(i)];
    return {p[0], p[1], p[2]};
  }
  void setObjectVelocity(int i, const Twist2& v) {
    double* p = &v_[velocityIndex(i)];
    p[0] = v.vx, p[1] = v.vy, p[2] = v.omega;
  }
  // Sets every object velocity to zero: the objects at rest in their poses.
  void clearVelocities() {
    for (size_t k = panda::kDof + 3 * numObjects(); k < v_.size(); ++k) v_[k] = 0.0;
  }

  std::span<const double> values() const { return v_; }
  // Heap bytes plus the object itself: what a forest node pays for its state.
  size_t memoryBytes() const { return sizeof(State) + v_.capacity() * sizeof(double); }

  bool operator==(const State&) const = default;

 private:
  size_t poseIndex(int i) const { return panda::kDof + 3 * static_cast<size_t>(i); }
  size_t velocityIndex(int i) const { return panda::kDof + 3 * static_cast<size_t>(numObjects() + i); }

  std::vector<double> v_;
};

}  // namespace kdrrf
