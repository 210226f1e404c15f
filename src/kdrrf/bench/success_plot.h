// Success rate against planning-time budget, as an SVG picture: for each task one panel, for each
// planner one line giving the fraction of its trials that succeeded within t seconds of planning,
// t from 0 to the budget. (A trial that succeeded after T seconds would also have succeeded with any
// budget of at least T, since planning never looks at the budget; so the curve is what a benchmark
// with budget t would report.)
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "kdrrf/bench/result_line.h"

namespace kdrrf::bench {

// The corners of the step function t -> (successes with planning time <= t) / trials, from
// (0, f(0)) to (until, f(until)); every trial of `group` counts in the denominator.
std::vector<std::pair<double, double>> successCurve(const std::vector<TrialRecord>& group, double until);

// The whole picture: panels per (suite, task) in a grid of two columns, axes with ticks and
// labels, one coloured line per planner and a legend.
std::string successPlotSvg(const std::vector<TrialRecord>& records);

}  // namespace kdrrf::bench
