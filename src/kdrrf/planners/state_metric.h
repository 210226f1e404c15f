// The distance between system states that ExpandForest uses to find q_near and to choose among the
// sampled controls (Alg. 3, "Distance"). The paper leaves it open; ours is a weighted Euclidean
// distance over the tool's planar pose and the objects' positions:
//   d(a, b)^2 = |p_a - p_b|^2 + w_yaw^2 * angdiff(yaw_a, yaw_b)^2 + w_obj^2 * sum_i |o_a,i - o_b,i|^2
// with p the tool centre point (x, y), yaw its yaw and o_i object i's position. A product of
// metrics, so it is a metric and GNAT's exact nearest-neighbour search applies.
#pragma once

#include <cmath>

#include "kdrrf/model/geometry.h"
#include "kdrrf/world/state.h"

namespace kdrrf {

struct StateMetric {
  double yaw_weight = 0.05;   // m per rad: a quarter turn counts like 8 cm
  double object_weight = 1.0;

  // A state seen by the metric: tool pose and objects (the arm's joints do not enter).
  double distance(const Pose2& tcp_a, const State& a, const Pose2& tcp_b, const State& b) const {
    const double dyaw = wrapAngle(tcp_a.yaw - tcp_b.yaw);
    double s = sq(tcp_a.x - tcp_b.x) + sq(tcp_a.y - tcp_b.y) + sq(yaw_weight * dyaw);
    double objects = 0;
    for (int i = 0; i < a.numObjects(); ++i) {
      const Pose2 oa = a.object(i), ob = b.object(i);
      objects += sq(oa.x - ob.x) + sq(oa.y - ob.y);
    }
    return std::sqrt(s + sq(object_weight) * objects);
  }

 private:
  static double sq(double v) { return v * v; }
};

}  // namespace kdrrf
