#include "kdrrf/planners/joint_path.h"

namespace kdrrf {

double jointDistance(const panda::Joints& a, const panda::Joints& b) {
  double s = 0;
  for (int j = 0; j < panda::kDof; ++j) s += (a[j] - b[j]) * (a[j] - b[j]);
  return std::sqrt(s);
}

double jointPathLength(const JointPath& path) {
  double len = 0;
  for (size_t k = 1; k < path.size(); ++k) len += jointDistance(path[k - 1], path[k]);
  return len;
}

JointPath joined(const JointPath& start, JointPath rest) {
  if (start.size() == 1) return rest;
  JointPath path = start;
  path.insert(path.end(), rest.begin() + 1, rest.end());
  return path;
}

}  // namespace kdrrf
