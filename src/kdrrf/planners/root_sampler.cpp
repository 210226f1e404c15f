#include "kdrrf/planners/root_sampler.h"

#include <cmath>

namespace kdrrf {

std::vector<double> objectSelectionProbabilities(const std::vector<Eigen::Vector3d>& grad,
                                                 ObjectSelection selection, const RootSamplingParams& params) {
  const int n = static_cast<int>(grad.size());
  std::vector<double> p(n, n > 0 ? 1.0 / n : 0.0);
  if (selection == ObjectSelection::Uniform || n == 0) return p;

  double z = 0;
  for (int i = 0; i < n; ++i) {
    const double g = grad[i].norm();
    p[i] = params.stretch == Stretch::Exp ? std::exp(g) : std::pow(g, params.stretch_power);
    z += p[i];
  }
  if (!(z > 0) || !std::isfinite(z)) return std::vector<double>(n, 1.0 / n);
  for (double& v : p) v /= z;
  return p;
}

int sampleIndex(const std::vector<double>& probabilities, Rng& rng) {
  const double u = uniform(rng, 0.0, 1.0);
  double cdf = 0;
  for (size_t i = 0; i < probabilities.size(); ++i) {
    cdf += probabilities[i];
    if (u < cdf) return static_cast<int>(i);
  }
  // Rounding can leave the CDF a hair below 1: the last index with mass takes the rest.
  for (size_t i = probabilities.size(); i-- > 0;)
    if (probabilities[i] > 0) return static_cast<int>(i);
  return 0;
}

Pose2 sampleToolPoseNear(const Pose2& object, const RootSamplingParams& params, Rng& rng) {
  const double r = uniform(rng, params.root_min_distance, params.root_max_distance);
  const double bearing = uniform(rng, -kPi, kPi);
  return {object.x + r * std::cos(bearing), object.y + r * std::sin(bearing), uniform(rng, -kPi, kPi)};
}

Pose2 sampleToolPoseBehind(const Pose2& object, const Eigen::Vector3d& gradient, const RootSamplingParams& params,
                           Rng& rng) {
  if (params.root_bearing != RootBearing::Behind || gradient.head<2>().norm() < 1e-12) return sampleToolPoseNear(object, params, rng);
  const double r = uniform(rng, params.root_min_distance, params.root_max_distance);
  const double uphill = std::atan2(gradient.y(), gradient.x());
  const double bearing = uphill + uniform(rng, -params.behind_spread, params.behind_spread);
  // At yaw pi/2 the fingers stand side by side along world x (scene_generator.h), so at yaw a they
  // stand along a - pi/2: in line with the push (along `bearing + pi`) when a = bearing + pi/2, so
  // that the leading finger meets the object's face. Across it, the object (5 cm) would pass
  // between the open fingers (8.4 cm apart).
  return {object.x + r * std::cos(bearing), object.y + r * std::sin(bearing), wrapAngle(bearing + kPi / 2)};
}

double nearestEquivalentYaw(double yaw, double current_yaw) {
  return std::abs(wrapAngle(yaw - current_yaw)) <= kPi / 2 ? yaw : wrapAngle(yaw + kPi);
}

}  // namespace kdrrf
