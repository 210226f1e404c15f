#include "kdrrf/bench/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "kdrrf/model/random.h"

namespace kdrrf::bench {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Sample sizes up to which a tie-free Mann-Whitney test gets its exact p-value. The counts of rank
// arrangements stay below C(50, 25) ~ 1.3e14, exact in 64-bit integers.
constexpr int kExactMaxTotal = 50;

void requireNoNaN(const std::vector<double>& x, const char* what) {
  for (double v : x)
    if (std::isnan(v)) throw std::invalid_argument(std::string(what) + ": NaN in the sample");
}

// Quantile q of sorted values by linear interpolation between order statistics (type 7):
// h = (n-1) q, x[floor h] + (h - floor h) (x[floor h + 1] - x[floor h]).
double quantileSorted(const std::vector<double>& sorted, double q) {
  const double h = static_cast<double>(sorted.size() - 1) * q;
  const size_t i = static_cast<size_t>(std::floor(h));
  if (i + 1 >= sorted.size()) return sorted.back();
  return sorted[i] + (h - static_cast<double>(i)) * (sorted[i + 1] - sorted[i]);
}

// counts[u] = the number of the C(n1+n2, n1) arrangements of n1 a's and n2 b's in which U_a = u
// (the number of (a, b) pairs with the a above the b). Positions are filled from the bottom; an a
// placed at position t above j earlier a's adds its t - j earlier b's to U.
std::vector<std::uint64_t> exactUCounts(int n1, int n2) {
  const int maxU = n1 * n2;
  std::vector<std::vector<std::uint64_t>> ways(n1 + 1, std::vector<std::uint64_t>(maxU + 1, 0));
  ways[0][0] = 1;
  for (int t = 0; t < n1 + n2; ++t)
    for (int j = std::min(t, n1 - 1); j >= 0; --j) {  // descending: row j is still position t's
      const int add = t - j;
      if (add > n2) continue;
      for (int u = 0; u + add <= maxU; ++u) ways[j + 1][u + add] += ways[j][u];
    }
  return ways[n1];
}

// counts[w]: the sign assignments of ranks 1..n whose positive ranks sum to w (w = 0 .. n(n+1)/2).
// They sum to 2^n <= 2^50 (n <= kExactMaxTotal): no overflow.
std::vector<std::uint64_t> exactSignedRankCounts(int n) {
  std::vector<std::uint64_t> counts(static_cast<size_t>(n * (n + 1) / 2 + 1), 0);
  counts[0] = 1;
  int reach = 0;
  for (int rank = 1; rank <= n; ++rank) {
    reach += rank;
    for (int w = reach; w >= rank; --w) counts[static_cast<size_t>(w)] += counts[static_cast<size_t>(w - rank)];
  }
  return counts;
}

// Twice the smaller tail of an integer statistic's null distribution at its observed value
// (counts[k]: the equally likely arrangements where it is k), at most 1.
double exactTwoSidedP(const std::vector<std::uint64_t>& counts, double statistic) {
  const int s = static_cast<int>(std::lround(statistic));
  std::uint64_t below = 0, above = 0, all = 0;  // #(<= s), #(>= s), all arrangements
  for (int k = 0; k < static_cast<int>(counts.size()); ++k) {
    all += counts[static_cast<size_t>(k)];
    if (k <= s) below += counts[static_cast<size_t>(k)];
    if (k >= s) above += counts[static_cast<size_t>(k)];
  }
  return std::min(1.0, 2.0 * static_cast<double>(std::min(below, above)) / static_cast<double>(all));
}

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

double quantile(std::vector<double> x, double q) {
  if (x.empty()) return kNaN;
  std::sort(x.begin(), x.end());
  return quantileSorted(x, q);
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

Interval wilsonInterval(int successes, int trials, double z) {
  if (trials < 0 || successes < 0 || successes > trials)
    throw std::invalid_argument("wilsonInterval: need 0 <= successes <= trials");
  if (trials == 0) return {};
  // Center (p + z^2/2n) / (1 + z^2/n), half-width z / (1 + z^2/n) sqrt(p(1-p)/n + z^2/4n^2).
  const double n = trials, p = successes / n, z2 = z * z;
  const double denom = 1 + z2 / n;
  const double center = (p + z2 / (2 * n)) / denom;
  const double half = z / denom * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  Interval r{center - half, center + half};
  // The ends are exactly 0 at no success and exactly 1 at all successes; rounding would miss them.
  if (successes == 0) r.lo = 0;
  if (successes == trials) r.hi = 1;
  return r;
}

Interval bootstrapInterval(const std::vector<double>& sample, Statistic statistic, std::uint64_t seed,
                           int resamples, double level) {
  if (resamples < 1) throw std::invalid_argument("bootstrapInterval: resamples must be >= 1");
  if (!(level > 0 && level < 1)) throw std::invalid_argument("bootstrapInterval: level must be in (0, 1)");
  requireNoNaN(sample, "bootstrapInterval");
  if (sample.empty()) return {};
  // Every resample of a constant sample has statistic c; say so exactly rather than up to the
  // rounding of a sum.
  const auto [mn, mx] = std::minmax_element(sample.begin(), sample.end());
  if (*mn == *mx) return {*mn, *mn};

  Rng rng(seed);
  const int n = static_cast<int>(sample.size());
  std::vector<double> resample(sample.size()), stats;
  stats.reserve(static_cast<size_t>(resamples));
  for (int r = 0; r < resamples; ++r) {
    for (double& v : resample) v = sample[static_cast<size_t>(uniformIndex(rng, n))];
    stats.push_back(statistic == Statistic::Mean ? mean(resample) : median(resample));
  }
  std::sort(stats.begin(), stats.end());
  const double tail = (1 - level) / 2;
  return {quantileSorted(stats, tail), quantileSorted(stats, 1 - tail)};
}

RankTest mannWhitneyU(const std::vector<double>& a, const std::vector<double>& b) {
  requireNoNaN(a, "mannWhitneyU");
  requireNoNaN(b, "mannWhitneyU");
  RankTest r;
  r.n1 = static_cast<int>(a.size());
  r.n2 = static_cast<int>(b.size());
  if (a.empty() || b.empty()) return r;

  // Pool the values (tagged with their sample), sort, and give each run of ties its average rank.
  std::vector<std::pair<double, bool>> pooled;  // (value, from a)
  pooled.reserve(a.size() + b.size());
  for (double v : a) pooled.emplace_back(v, true);
  for (double v : b) pooled.emplace_back(v, false);
  std::sort(pooled.begin(), pooled.end());
  const size_t total = pooled.size();
  double rankSumA = 0, tieTerm = 0;  // tieTerm = sum over tie runs of t^3 - t
  for (size_t i = 0; i < total;) {
    size_t j = i;
    while (j < total && pooled[j].first == pooled[i].first) ++j;
    const double rank = 0.5 * static_cast<double>(i + 1 + j);  // ranks i+1 .. j, averaged
    for (size_t k = i; k < j; ++k)
      if (pooled[k].second) rankSumA += rank;
    const double t = static_cast<double>(j - i);
    tieTerm += t * t * t - t;
    i = j;
  }
  const double n1 = r.n1, n2 = r.n2, n = n1 + n2;
  r.u = rankSumA - n1 * (n1 + 1) / 2;

  // Normal score: mean n1 n2 / 2, variance n1 n2 / 12 ((n + 1) - sum(t^3 - t) / (n (n - 1))), and
  // |U - mean| shrunk by 0.5 towards 0 (not past it) for the continuity.
  const double mu = n1 * n2 / 2;
  const double var = n1 * n2 / 12 * ((n + 1) - (n > 1 ? tieTerm / (n * (n - 1)) : 0));
  const double sigma = var > 0 ? std::sqrt(var) : 0;
  if (sigma > 0) {
    const double d = std::max(0.0, std::abs(r.u - mu) - 0.5);
    r.z = (r.u < mu ? -d : d) / sigma;
  } else {
    r.z = 0;
  }

  if (tieTerm == 0 && r.n1 + r.n2 <= kExactMaxTotal) {
    // No ties: U is an integer and every one of the C(n, n1) arrangements is equally likely.
    r.p = exactTwoSidedP(exactUCounts(r.n1, r.n2), r.u);
    r.exact = true;
  } else if (sigma > 0) {
    r.p = std::erfc(std::abs(r.z) / std::sqrt(2.0));  // 2 (1 - Phi(|z|))
  } else {
    r.p = 1;  // all values equal: nothing tells the samples apart
  }
  return r;
}

SignedRankTest wilcoxonSignedRank(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size())
    throw std::invalid_argument(fmt::format("wilcoxonSignedRank: {} values against {}: the samples must pair up",
                                            a.size(), b.size()));
  requireNoNaN(a, "wilcoxonSignedRank");
  requireNoNaN(b, "wilcoxonSignedRank");
  SignedRankTest r;
  std::vector<std::pair<double, bool>> d;  // (|a - b|, a > b), the pairs that differ
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i] == b[i]) {
      ++r.zeros;
      continue;
    }
    d.emplace_back(std::abs(a[i] - b[i]), a[i] > b[i]);
  }
  r.n = static_cast<int>(d.size());
  if (d.empty()) return r;

  std::sort(d.begin(), d.end());
  double w_plus = 0, tie_term = 0;  // tie_term = sum over runs of tied |d| of t^3 - t
  for (size_t i = 0; i < d.size();) {
    size_t j = i;
    while (j < d.size() && d[j].first == d[i].first) ++j;
    const double rank = 0.5 * static_cast<double>(i + 1 + j);
    for (size_t k = i; k < j; ++k)
      if (d[k].second) w_plus += rank;
    const double t = static_cast<double>(j - i);
    tie_term += t * t * t - t;
    i = j;
  }
  r.w_plus = w_plus;
  const double n = r.n;
  const double mu = n * (n + 1) / 4;
  const double var = n * (n + 1) * (2 * n + 1) / 24 - tie_term / 48;
  const double sigma = var > 0 ? std::sqrt(var) : 0;
  if (sigma > 0) {
    const double dev = std::max(0.0, std::abs(w_plus - mu) - 0.5);
    r.z = (w_plus < mu ? -dev : dev) / sigma;
  } else {
    r.z = 0;
  }

  if (tie_term == 0 && r.n <= kExactMaxTotal) {
    // No tied |d|: every one of the 2^n sign assignments of the ranks is equally likely.
    r.p = exactTwoSidedP(exactSignedRankCounts(r.n), w_plus);
    r.exact = true;
  } else if (sigma > 0) {
    r.p = std::erfc(std::abs(r.z) / std::sqrt(2.0));
  } else {
    r.p = 1;
  }
  return r;
}


}  // namespace kdrrf::bench
