#include "kdrrf/perception/perception_log.h"

#include <algorithm>
#include <cmath>

namespace kdrrf {
namespace {

// Linear interpolation between order statistics (the "type 7" quantile); 0 for no values.
double quantile(std::vector<double> x, double q) {
  if (x.empty()) return 0;
  std::sort(x.begin(), x.end());
  const double at = q * static_cast<double>(x.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(at));
  const size_t hi = std::min(lo + 1, x.size() - 1);
  return x[lo] + (at - static_cast<double>(lo)) * (x[hi] - x[lo]);
}

}  // namespace

double positionError(const ObjectSighting& s) { return std::hypot(s.observed.x - s.truth.x, s.observed.y - s.truth.y); }
double yawError(const ObjectSighting& s) { return std::abs(wrapAngle(s.observed.yaw - s.truth.yaw)); }

PerceptionStats summarize(const std::vector<PerceptionFrame>& frames) {
  PerceptionStats st;
  std::vector<double> mm, deg, ms;
  for (const PerceptionFrame& f : frames) {
    ++st.observations;
    ms.push_back(f.render_ms + f.detect_ms);
    for (const ObjectSighting& s : f.objects) {
      ++st.sightings;
      if (s.occluded) ++st.occluded;
      if (!s.detected) {
        if (s.occluded) ++st.missed_occluded;
        continue;
      }
      ++st.detected;
      mm.push_back(1000 * positionError(s));
      deg.push_back(yawError(s) * 180 / kPi);
    }
  }
  st.error_mm_median = quantile(mm, 0.5), st.error_mm_p90 = quantile(mm, 0.9);
  st.error_deg_median = quantile(deg, 0.5), st.error_deg_p90 = quantile(deg, 0.9);
  st.observe_ms_median = quantile(ms, 0.5);
  st.observe_ms_max = ms.empty() ? 0 : *std::max_element(ms.begin(), ms.end());
  return st;
}

}  // namespace kdrrf
