// The summary statistics of the paper's tables: mean +- standard deviation and the median of a
// sample. The standard deviation is the population one (divide by n, numpy's default), which is
// what gives the paper's "54.8 +- 0.0" for a single successful trial (Table II).
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

namespace kdrrf::bench {

struct Summary {
  int n = 0;
  double mean = 0, std = 0, median = 0, min = 0, max = 0;  // all NaN when n == 0
};

// NaN for an empty sample.
double mean(const std::vector<double>& x);
double populationStd(const std::vector<double>& x);
// The middle value; the mean of the two middle values when n is even.
double median(std::vector<double> x);
// Quantile q in [0, 1] by linear interpolation between order statistics (type 7); NaN when empty.
double quantile(std::vector<double> x, double q);
Summary summarize(const std::vector<double>& x);

// A two-sided confidence interval [lo, hi]; both NaN when it is undefined (no data).
struct Interval {
  double lo = std::numeric_limits<double>::quiet_NaN();
  double hi = std::numeric_limits<double>::quiet_NaN();
};

// Wilson score interval for a success rate of `successes` out of `trials` (95 % for the default
// z). Unlike the normal (Wald) interval it stays inside [0, 1] and is not degenerate at 0 or n
// successes, which the small trial counts of the benchmark hit often. trials == 0 gives a NaN
// interval; successes outside [0, trials] or trials < 0 throw std::invalid_argument.
Interval wilsonInterval(int successes, int trials, double z = 1.959963984540054);

// The statistic a bootstrap interval is taken of.
enum class Statistic { Mean, Median };

// Percentile bootstrap interval of `statistic` at confidence `level`: `resamples` resamples with
// replacement drawn from an Rng seeded with `seed` (the same seed gives the same interval on every
// standard library), and the (1-level)/2 and (1+level)/2 quantiles of their statistics, by linear
// interpolation between order statistics (Hyndman-Fan type 7, numpy's and R's default). It makes
// no normality assumption, for planning times that are skewed. Empty sample: NaN interval; a
// constant sample (one element included): [c, c]. Throws std::invalid_argument for resamples < 1,
// level outside (0, 1), or a NaN in the sample.
Interval bootstrapInterval(const std::vector<double>& sample, Statistic statistic, std::uint64_t seed,
                           int resamples = 2000, double level = 0.95);

// Result of a two-sided Mann-Whitney U test. u is U of the first sample (pairs a_i > b_j plus half
// the ties); z is its continuity-corrected normal score (positive when a tends to be larger; also
// filled in for the exact test; 0 when all values are equal); exact tells whether p is exact.
struct RankTest {
  double u = std::numeric_limits<double>::quiet_NaN();
  double z = std::numeric_limits<double>::quiet_NaN();
  double p = std::numeric_limits<double>::quiet_NaN();
  bool exact = false;
  int n1 = 0, n2 = 0;
};

// Two-sided Mann-Whitney U test of samples a and b (average ranks for ties), to compare planners
// without assuming normal run times. Without ties and with n1 + n2 <= 50 the p-value is exact,
// from the null distribution of U counted over all rank arrangements; otherwise it is the normal
// approximation with tie-corrected variance and a 0.5 continuity correction. Either sample empty:
// NaN u, z and p. All values equal: p = 1. Throws std::invalid_argument for a NaN value.
RankTest mannWhitneyU(const std::vector<double>& a, const std::vector<double>& b);

// Result of a two-sided Wilcoxon signed-rank test of paired samples. w_plus is the sum of the ranks
// of the positive differences a_i - b_i; z its continuity-corrected normal score (positive when a
// tends to be larger; also filled in for the exact test; 0 when every rank falls on one value); n
// the pairs that differ (zero differences are dropped, Wilcoxon's convention), zeros those that do
// not; exact tells whether p is exact.
struct SignedRankTest {
  double w_plus = std::numeric_limits<double>::quiet_NaN();
  double z = std::numeric_limits<double>::quiet_NaN();
  double p = std::numeric_limits<double>::quiet_NaN();
  bool exact = false;
  int n = 0, zeros = 0;
};

// Two-sided Wilcoxon signed-rank test of pairs (a_i, b_i), for two runs of the same trials (one
// build against another, one thread count against another), which a rank-sum test would treat as
// unrelated samples. |a_i - b_i| are ranked with average ranks for ties. Without tied |d| and with
// n <= 50 the p-value is exact, from the null distribution of W+ counted over all 2^n sign
// assignments; otherwise the normal approximation with tie-corrected variance and a 0.5 continuity
// correction. No pair that differs: NaN w_plus, z and p. Throws std::invalid_argument when the
// samples differ in length or hold a NaN.
SignedRankTest wilcoxonSignedRank(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace kdrrf::bench
