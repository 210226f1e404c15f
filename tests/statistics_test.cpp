// The inferential statistics of the bench layer: Wilson intervals for success rates, percentile
// bootstrap intervals, the Mann-Whitney U test and the Wilcoxon signed-rank test. Expected values come from textbook examples
// or are worked out by hand in the comments, never read back from the code under test.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "kdrrf/bench/statistics.h"
#include "kdrrf/model/random.h"

namespace kdrrf::bench {
namespace {

// ---------------------------------------------------------------------------------------------
// Wilson score interval: center (p + z^2/2n) / (1 + z^2/n), half-width
// z / (1 + z^2/n) sqrt(p(1-p)/n + z^2/4n^2), z = 1.95996, z^2 = 3.841459.

TEST(WilsonInterval, TextbookExample81Of263) {
  // p = 0.307985, z^2/n = 0.014606: center = (0.307985 + 0.007303) / 1.014606 = 0.310749;
  // p(1-p)/n = 0.00081038, z^2/4n^2 = 0.00001388, sqrt(0.00082426) = 0.028710,
  // half = 1.95996 * 0.028710 / 1.014606 = 0.055461 -> [0.255288, 0.366210] (Wikipedia's example).
  const Interval i = wilsonInterval(81, 263);
  EXPECT_NEAR(i.lo, 0.2553, 1e-4);
  EXPECT_NEAR(i.hi, 0.3662, 1e-4);
}

TEST(WilsonInterval, NoSuccessesStartsAtExactlyZero) {
  // k = 0: center = half = (z^2/2n) / (1 + z^2/n), so lo = 0 and hi = z^2/(n + z^2)
  // = 3.841459 / 13.841459 = 0.277533.
  const Interval i = wilsonInterval(0, 10);
  EXPECT_EQ(i.lo, 0.0);
  EXPECT_NEAR(i.hi, 0.2775, 1e-4);
}

TEST(WilsonInterval, AllSuccessesEndsAtExactlyOne) {
  // k = n mirrors k = 0: lo = 1 - z^2/(n + z^2) = 1 - 0.277533 = 0.722467 for n = 10, and
  // 1 - 3.841459 / 23.841459 = 0.838875 for n = 20.
  const Interval ten = wilsonInterval(10, 10);
  EXPECT_NEAR(ten.lo, 0.7225, 1e-4);
  EXPECT_EQ(ten.hi, 1.0);
  const Interval twenty = wilsonInterval(20, 20);
  EXPECT_NEAR(twenty.lo, 0.8389, 1e-4);
  EXPECT_EQ(twenty.hi, 1.0);
}

TEST(WilsonInterval, CustomZ) {
  // z = 1, k = 5, n = 10: center = (0.5 + 0.05) / 1.1 = 0.5, half = sqrt(0.025 + 0.0025) / 1.1
  // = 0.165831 / 1.1 = 0.150756.
  const Interval i = wilsonInterval(5, 10, 1.0);
  EXPECT_NEAR(i.lo, 0.5 - 0.150756, 1e-6);
  EXPECT_NEAR(i.hi, 0.5 + 0.150756, 1e-6);
}

TEST(WilsonInterval, NoTrialsIsNaN) {
  const Interval i = wilsonInterval(0, 0);
  EXPECT_TRUE(std::isnan(i.lo));
  EXPECT_TRUE(std::isnan(i.hi));
}

TEST(WilsonInterval, RejectsImpossibleCounts) {
  EXPECT_THROW(wilsonInterval(-1, 10), std::invalid_argument);
  EXPECT_THROW(wilsonInterval(11, 10), std::invalid_argument);
  EXPECT_THROW(wilsonInterval(1, 0), std::invalid_argument);
  EXPECT_THROW(wilsonInterval(0, -1), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Percentile bootstrap

const std::vector<double> kSkewed = {0.3, 1.2, 2.5, 2.7, 4.1, 9.8, 15.0, 22.4};

TEST(BootstrapInterval, SameSeedSameInterval) {
  for (Statistic s : {Statistic::Mean, Statistic::Median}) {
    const Interval a = bootstrapInterval(kSkewed, s, 42);
    const Interval b = bootstrapInterval(kSkewed, s, 42);
    EXPECT_EQ(a.lo, b.lo);
    EXPECT_EQ(a.hi, b.hi);
  }
}

TEST(BootstrapInterval, DifferentSeedDifferentInterval) {
  const Interval a = bootstrapInterval(kSkewed, Statistic::Mean, 1);
  const Interval b = bootstrapInterval(kSkewed, Statistic::Mean, 2);
  EXPECT_TRUE(a.lo != b.lo || a.hi != b.hi);
}

TEST(BootstrapInterval, MeanIntervalBracketsTheMeanInsideTheRange) {
  const double m = mean(kSkewed);  // 58.0 / 8 = 7.25
  const Interval i = bootstrapInterval(kSkewed, Statistic::Mean, 7);
  EXPECT_LT(i.lo, m);
  EXPECT_GT(i.hi, m);
  EXPECT_GE(i.lo, 0.3);
  EXPECT_LE(i.hi, 22.4);
}

TEST(BootstrapInterval, MedianIntervalBracketsTheMedianInsideTheRange) {
  std::vector<double> x;
  for (int k = 1; k <= 21; ++k) x.push_back(k);  // median 11
  const Interval i = bootstrapInterval(x, Statistic::Median, 7);
  EXPECT_LT(i.lo, 11.0);
  EXPECT_GT(i.hi, 11.0);
  EXPECT_GE(i.lo, 1.0);
  EXPECT_LE(i.hi, 21.0);
}

TEST(BootstrapInterval, TwoPointSampleHasAKnownBootstrapDistribution) {
  // A resample of {0, 1} has mean 0, 0.5, 1 with probabilities 1/4, 1/2, 1/4. The 2.5 % and
  // 97.5 % quantiles are therefore 0 and 1; the 30 % and 70 % ones (level 0.4) are both 0.5.
  // With 20000 resamples the type-7 order statistics around them (the ~500th and ~19500th; the
  // ~6000th and ~14000th) are off these values only with negligible probability.
  const Interval wide = bootstrapInterval({0.0, 1.0}, Statistic::Mean, 3, 20000, 0.95);
  EXPECT_EQ(wide.lo, 0.0);
  EXPECT_EQ(wide.hi, 1.0);
  const Interval narrow = bootstrapInterval({0.0, 1.0}, Statistic::Mean, 3, 20000, 0.4);
  EXPECT_EQ(narrow.lo, 0.5);
  EXPECT_EQ(narrow.hi, 0.5);
}

TEST(BootstrapInterval, LargeSampleMatchesTheNormalInterval) {
  // 400 roughly normal values (sum of 12 uniforms minus 6, then scaled): the bootstrap distribution
  // of the mean is close to normal with standard error s / sqrt(n), so the 95 % interval should be
  // near mean +- 1.96 s / sqrt(n).
  Rng rng(2024);
  std::vector<double> x;
  for (int i = 0; i < 400; ++i) {
    double v = -6;
    for (int k = 0; k < 12; ++k) v += uniform(rng, 0.0, 1.0);
    x.push_back(10 + 3 * v);
  }
  const double m = mean(x);
  const double half = 1.959964 * populationStd(x) / std::sqrt(400.0);
  const Interval i = bootstrapInterval(x, Statistic::Mean, 11);
  EXPECT_NEAR(m - i.lo, half, 0.15 * half);
  EXPECT_NEAR(i.hi - m, half, 0.15 * half);
  EXPECT_NEAR(i.hi - i.lo, 2 * half, 0.15 * 2 * half);
}

TEST(BootstrapInterval, ConstantAndSingleSamplesAreAPoint) {
  for (Statistic s : {Statistic::Mean, Statistic::Median}) {
    const Interval c = bootstrapInterval(std::vector<double>(17, 0.1), s, 5);
    EXPECT_EQ(c.lo, 0.1);
    EXPECT_EQ(c.hi, 0.1);
    const Interval one = bootstrapInterval({3.7}, s, 5);
    EXPECT_EQ(one.lo, 3.7);
    EXPECT_EQ(one.hi, 3.7);
  }
}

TEST(BootstrapInterval, EmptySampleIsNaN) {
  const Interval i = bootstrapInterval({}, Statistic::Median, 5);
  EXPECT_TRUE(std::isnan(i.lo));
  EXPECT_TRUE(std::isnan(i.hi));
}

TEST(BootstrapInterval, RejectsBadArguments) {
  EXPECT_THROW(bootstrapInterval(kSkewed, Statistic::Mean, 1, 0), std::invalid_argument);
  EXPECT_THROW(bootstrapInterval(kSkewed, Statistic::Mean, 1, 100, 0.0), std::invalid_argument);
  EXPECT_THROW(bootstrapInterval(kSkewed, Statistic::Mean, 1, 100, 1.0), std::invalid_argument);
  EXPECT_THROW(bootstrapInterval(kSkewed, Statistic::Mean, 1, 100, std::nan("")), std::invalid_argument);
  EXPECT_THROW(bootstrapInterval({1.0, std::nan("")}, Statistic::Mean, 1), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Mann-Whitney U

TEST(MannWhitneyU, CompletelySeparatedSamplesExact) {
  // No a exceeds any b: U_a = 0. Of the C(6, 3) = 20 equally likely rank sets of a only {1, 2, 3}
  // gives U = 0, so P(U <= 0) = 1/20 and p = 2/20 = 0.1.
  const RankTest t = mannWhitneyU({1, 2, 3}, {4, 5, 6});
  EXPECT_TRUE(t.exact);
  EXPECT_EQ(t.n1, 3);
  EXPECT_EQ(t.n2, 3);
  EXPECT_DOUBLE_EQ(t.u, 0.0);
  EXPECT_NEAR(t.p, 0.1, 1e-12);
}

TEST(MannWhitneyU, InterleavedSamplesExact) {
  // a = {1, 3, 5} beats b = {2, 4, 6} in the pairs (3,2), (5,2), (5,4): U_a = 3, rank sum 9.
  // The 20 rank sets of a by sum R (U = R - 6):
  //   6: 123 | 7: 124 | 8: 125 134 | 9: 126 135 234 | 10: 136 145 235 | 11: 146 236 245 |
  //   12: 156 246 345 | 13: 256 346 | 14: 356 | 15: 456
  // so the counts of U = 0..9 are 1 1 2 3 3 3 3 2 1 1; P(U <= 3) = 7/20, P(U >= 3) = 16/20,
  // p = 2 * 7/20 = 0.7.
  const RankTest t = mannWhitneyU({1, 3, 5}, {2, 4, 6});
  EXPECT_TRUE(t.exact);
  EXPECT_DOUBLE_EQ(t.u, 3.0);
  EXPECT_NEAR(t.p, 0.7, 1e-12);
}

TEST(MannWhitneyU, ExactMatchesTheCriticalValueTable) {
  // Standard tables give 23 as the two-sided 5 % critical value of U for n1 = n2 = 10. Enumerating
  // the C(20, 10) = 184756 rank sets independently: 3996 have U <= 23 and 4843 have U <= 24, so
  // p = 2 * 3996 / 184756 = 0.0432571 at U = 23 and 2 * 4843 / 184756 = 0.0524259 at U = 24.
  // a's ranks {1..7, 11, 19, 20} sum to 78 (U = 78 - 55 = 23); {1..7, 12, 19, 20} to 79 (U = 24).
  auto test = [](int eighth) {
    std::vector<double> a, b;
    for (int r = 1; r <= 20; ++r) {
      const bool inA = r <= 7 || r == eighth || r >= 19;
      (inA ? a : b).push_back(r * 1.5);
    }
    return mannWhitneyU(a, b);
  };
  const RankTest u23 = test(11);
  EXPECT_TRUE(u23.exact);
  EXPECT_DOUBLE_EQ(u23.u, 23.0);
  EXPECT_NEAR(u23.p, 2.0 * 3996 / 184756, 1e-12);
  EXPECT_LT(u23.p, 0.05);
  const RankTest u24 = test(12);
  EXPECT_DOUBLE_EQ(u24.u, 24.0);
  EXPECT_NEAR(u24.p, 2.0 * 4843 / 184756, 1e-12);
  EXPECT_GT(u24.p, 0.05);
}

TEST(MannWhitneyU, TiesUseTheCorrectedNormalApproximation) {
  // Pooled and sorted: 1a 2a 2a 2b 3a 3b 4b 4b 5a 6b, ranks 1, 3 3 3, 5.5 5.5, 7.5 7.5, 9, 10.
  // R_a = 1 + 3 + 3 + 5.5 + 9 = 21.5, U_a = 21.5 - 15 = 6.5 (pairwise: 0 + 0.5 + 0.5 + 1.5 + 4).
  // mu = 25/2 = 12.5; ties of sizes 3, 2, 2 give sum(t^3 - t) = 24 + 6 + 6 = 36, so
  // sigma^2 = 25/12 (11 - 36/90) = 25/12 * 10.6 = 22.083333, sigma = 4.6992907.
  // z = -(6 - 0.5) / 4.6992907 = -1.1703894, p = erfc(1.1703894 / sqrt 2) = 0.2418443.
  const RankTest t = mannWhitneyU({1, 2, 2, 3, 5}, {2, 3, 4, 4, 6});
  EXPECT_FALSE(t.exact);
  EXPECT_DOUBLE_EQ(t.u, 6.5);
  EXPECT_NEAR(t.z, -1.1703894, 1e-6);
  EXPECT_NEAR(t.p, 0.2418443, 1e-6);
}

TEST(MannWhitneyU, LargeSamplesUseTheNormalApproximation) {
  // a = {0, 2, .., 58}, b = {1, 3, .., 59}: a = 2k beats the k odd values below it, so
  // U_a = 0 + 1 + .. + 29 = 435; mu = 450, sigma^2 = 900/12 * 61 = 4575, sigma = 67.638746;
  // z = -(15 - 0.5) / 67.638746 = -0.2143742, p = erfc(0.2143742 / sqrt 2) = 0.8302553.
  std::vector<double> a, b;
  for (int k = 0; k < 30; ++k) {
    a.push_back(2 * k);
    b.push_back(2 * k + 1);
  }
  const RankTest t = mannWhitneyU(a, b);
  EXPECT_FALSE(t.exact);
  EXPECT_DOUBLE_EQ(t.u, 435.0);
  EXPECT_NEAR(t.z, -0.2143742, 1e-6);
  EXPECT_NEAR(t.p, 0.8302553, 1e-6);
}

TEST(MannWhitneyU, SwappingTheSamplesMirrorsU) {
  const std::vector<std::pair<std::vector<double>, std::vector<double>>> cases = {
      {{1, 3, 5}, {2, 4, 6}},              // exact
      {{1, 2, 2, 3, 5}, {2, 3, 4, 4, 6}},  // ties
      {{0.5, 7, 9, 12}, {1, 2, 3}},        // exact, unequal sizes
  };
  for (const auto& [a, b] : cases) {
    const RankTest ab = mannWhitneyU(a, b), ba = mannWhitneyU(b, a);
    EXPECT_DOUBLE_EQ(ba.u, static_cast<double>(a.size() * b.size()) - ab.u);
    EXPECT_NEAR(ba.p, ab.p, 1e-12);
    EXPECT_NEAR(ba.z, -ab.z, 1e-12);
    EXPECT_EQ(ba.exact, ab.exact);
    EXPECT_EQ(ba.n1, ab.n2);
  }
}

TEST(MannWhitneyU, AllEqualValuesGiveOne) {
  // Every pair is a tie: U_a = 2 * 3 / 2 = 3, and the tie-corrected variance is 0.
  const RankTest t = mannWhitneyU({2, 2}, {2, 2, 2});
  EXPECT_DOUBLE_EQ(t.u, 3.0);
  EXPECT_EQ(t.p, 1.0);
  EXPECT_FALSE(t.exact);
}

TEST(MannWhitneyU, EmptySampleIsNaN) {
  const RankTest t = mannWhitneyU({}, {1, 2});
  EXPECT_TRUE(std::isnan(t.p));
  EXPECT_EQ(t.n1, 0);
  EXPECT_EQ(t.n2, 2);
  EXPECT_TRUE(std::isnan(mannWhitneyU({1.0}, {}).p));
}

TEST(MannWhitneyU, RejectsNaN) {
  EXPECT_THROW(mannWhitneyU({1, std::nan("")}, {2, 3}), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Wilcoxon signed-rank test of paired samples.

TEST(WilcoxonSignedRank, HollanderWolfeDepressionExampleExact) {
  // Hollander & Wolfe (1973), p. 29: Hamilton depression scores at the first (x) and second (y)
  // visit of nine patients. The differences x - y, ordered by size: 0.01, -0.08, -0.147, 0.43,
  // 0.49, 0.59, 0.62, 0.952, 1.022: the negative ones take ranks 2 and 3, so W+ = 45 - 5 = 40. Of
  // the 2^9 = 512 sign assignments, 10 give W+ <= 5 (the subsets of 1..9 summing to at most 5), and
  // by symmetry 10 give W+ >= 40: p = 2 * 10 / 512.
  const std::vector<double> x = {1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
  const std::vector<double> y = {0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};
  const SignedRankTest t = wilcoxonSignedRank(x, y);
  EXPECT_DOUBLE_EQ(t.w_plus, 40.0);
  EXPECT_EQ(t.n, 9);
  EXPECT_EQ(t.zeros, 0);
  EXPECT_TRUE(t.exact);
  EXPECT_DOUBLE_EQ(t.p, 20.0 / 512.0);
  EXPECT_GT(t.z, 0);
}

TEST(WilcoxonSignedRank, SwappingThePairsMirrorsTheStatistic) {
  // Five pairs, every a larger: W+ = 1 + ... + 5 = 15, the one assignment of 32 at that end.
  const std::vector<double> a = {2, 4, 6, 8, 10}, b = {1, 2, 3, 4, 5};
  const SignedRankTest up = wilcoxonSignedRank(a, b), down = wilcoxonSignedRank(b, a);
  EXPECT_DOUBLE_EQ(up.w_plus, 15.0);
  EXPECT_DOUBLE_EQ(down.w_plus, 0.0);
  EXPECT_DOUBLE_EQ(up.p, 2.0 / 32.0);
  EXPECT_DOUBLE_EQ(down.p, up.p);
  EXPECT_DOUBLE_EQ(down.z, -up.z);
}

TEST(WilcoxonSignedRank, TiedDifferencesUseTheCorrectedNormalApproximation) {
  // Differences 1, 1, 1, 2, -2: |d| = 1 three times (average rank 2) and 2 twice (4.5). W+ = 10.5,
  // mean 5 * 6 / 4 = 7.5, variance 5 * 6 * 11 / 24 - ((27 - 3) + (8 - 2)) / 48 = 13.125, so
  // z = (3 - 0.5) / sqrt(13.125) = 0.690066 and p = erfc(z / sqrt 2) = 0.490153.
  const SignedRankTest t = wilcoxonSignedRank({1, 1, 1, 2, 0}, {0, 0, 0, 0, 2});
  EXPECT_DOUBLE_EQ(t.w_plus, 10.5);
  EXPECT_FALSE(t.exact);
  EXPECT_NEAR(t.z, 0.690066, 1e-6);
  EXPECT_NEAR(t.p, 0.490153, 1e-6);
}

TEST(WilcoxonSignedRank, EqualPairsAreDropped) {
  // Two equal pairs leave three that differ, all one way: p = 2 * 1 / 8.
  const SignedRankTest t = wilcoxonSignedRank({5, 5, 3, 4, 5}, {5, 5, 1, 1, 1});
  EXPECT_EQ(t.zeros, 2);
  EXPECT_EQ(t.n, 3);
  EXPECT_DOUBLE_EQ(t.w_plus, 6.0);
  EXPECT_DOUBLE_EQ(t.p, 0.25);
  const SignedRankTest none = wilcoxonSignedRank({1, 2}, {1, 2});
  EXPECT_EQ(none.n, 0);
  EXPECT_EQ(none.zeros, 2);
  EXPECT_TRUE(std::isnan(none.p));
  EXPECT_TRUE(std::isnan(wilcoxonSignedRank({}, {}).p));
}

TEST(WilcoxonSignedRank, RejectsUnpairedSamplesAndNaN) {
  EXPECT_THROW(wilcoxonSignedRank({1, 2, 3}, {1, 2}), std::invalid_argument);
  EXPECT_THROW(wilcoxonSignedRank({1, std::nan("")}, {2, 3}), std::invalid_argument);
}

}  // namespace
}  // namespace kdrrf::bench
