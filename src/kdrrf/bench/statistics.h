// The summary statistics of the paper's tables: mean +- standard deviation and the median of a
// sample. The standard deviation is the population one (divide by n, numpy's default), which is
// what gives the paper's "54.8 +- 0.0" for a single successful trial (Table II).
#pragma once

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
Summary summarize(const std::vector<double>& x);

}  // namespace kdrrf::bench
