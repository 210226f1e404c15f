#include "kdrrf/model/panda.h"

namespace kdrrf::panda {

Eigen::Isometry3d dhFlangePose(const Joints& q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 8; ++i) {
    const DhRow& row = kDh[i];
    const double theta = i < kDof ? q[i] : 0.0;
    t = t * Eigen::AngleAxisd(row.alpha, Eigen::Vector3d::UnitX()) * Eigen::Translation3d(row.a, 0, 0) *
        Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(0, 0, row.d);
  }
  return t;
}

}  // namespace kdrrf::panda
