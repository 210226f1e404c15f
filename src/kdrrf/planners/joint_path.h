// Joint-space paths of the arm: waypoints with straight joint-space segments between them, and
// the checks along a segment that both transit planning and leaving a contact make.
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "kdrrf/model/panda.h"

namespace kdrrf {

using JointPath = std::vector<panda::Joints>;  // waypoints, linear interpolation between them

// L2 distance in joint space, rad.
double jointDistance(const panda::Joints& a, const panda::Joints& b);
// Joint-space path length (sum of L2 distances between waypoints), rad.
double jointPathLength(const JointPath& path);
// `start` followed by `rest`, whose first waypoint is start's last.
JointPath joined(const JointPath& start, JointPath rest);

// Whether `ok` holds at every point of the straight joint-space segment a -> b, both ends included,
// sampled at most `resolution` rad apart: the n + 1 points k / n, visited in bisection order (the
// ends, then the middle of every interval still unvisited, level by level), so that an obstacle
// in the middle of a long segment is met after a few checks rather than half of them. The set of
// points, and so the answer, is that of a sweep from a to b.
template <typename Predicate>
bool holdsAlong(const panda::Joints& a, const panda::Joints& b, double resolution, Predicate ok) {
  const int n = std::max(1, static_cast<int>(std::ceil(jointDistance(a, b) / resolution)));
  const auto at = [&](int k) {
    const double t = static_cast<double>(k) / n;
    panda::Joints q;
    for (int j = 0; j < panda::kDof; ++j) q[j] = a[j] + t * (b[j] - a[j]);
    return ok(q);
  };
  if (!at(0) || !at(n)) return false;
  // Intervals (lo, hi) whose ends are checked and whose inside is not, broadest first.
  std::vector<std::pair<int, int>> level = {{0, n}}, next;
  while (!level.empty()) {
    next.clear();
    for (const auto& [lo, hi] : level) {
      if (hi - lo < 2) continue;
      const int mid = lo + (hi - lo) / 2;
      if (!at(mid)) return false;
      next.push_back({lo, mid}), next.push_back({mid, hi});
    }
    level.swap(next);
  }
  return true;
}

}  // namespace kdrrf
