#include "kdrrf/bench/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace kdrrf::bench {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

double mean(const std::vector<double>& x) {
  if (x.empty()) return kNaN;
  double sum = 0;
  for (double v : x) sum += v;
  return sum / static_cast<double>(x.size());
}

double populationStd(const std::vector<double>& x) {
  if (x.empty()) return kNaN;
  // Two passes: the mean first, then the squared deviations (no cancellation for large means).
  const double m = mean(x);
  double ss = 0;
  for (double v : x) ss += (v - m) * (v - m);
  return std::sqrt(ss / static_cast<double>(x.size()));
}

double median(std::vector<double> x) {
  if (x.empty()) return kNaN;
  std::sort(x.begin(), x.end());
  const size_t n = x.size();
  return n % 2 == 1 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

Summary summarize(const std::vector<double>& x) {
  Summary s;
  s.n = static_cast<int>(x.size());
  s.mean = mean(x);
  s.std = populationStd(x);
  s.median = median(x);
  s.min = x.empty() ? kNaN : *std::min_element(x.begin(), x.end());
  s.max = x.empty() ? kNaN : *std::max_element(x.begin(), x.end());
  return s;
}

}  // namespace kdrrf::bench
