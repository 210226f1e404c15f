// The benchmark's tables in the paper's layout (Table I / II): per task and planner the success
// rate k / n, planning time and number of rearranging actions as mean +- std over the successful
// trials, the median planning time, and the paper's figures beside ours.
#pragma once

#include <string>
#include <vector>

#include "kdrrf/bench/result_line.h"
#include "kdrrf/bench/statistics.h"

namespace kdrrf::bench {

struct GroupSummary {
  std::string suite, task, planner;
  int trials = 0, successes = 0, errors = 0;
  Summary time_s, actions;  // over the successful trials
  double budget_min_s = 0, budget_max_s = 0;
  std::string scene;        // "sim, N = 36", "real, N = 6, L = 3", ...
  double wall_s = 0, cpu_s = 0;  // summed over the trials: their ratio shows an oversubscribed machine
};

// One group per (suite, task, planner), in suite, task registry and planner registry order.
std::vector<GroupSummary> summarizeGroups(const std::vector<TrialRecord>& records);

// Markdown: one table per suite, with a heading and a note on the statistics.
std::string markdownReport(const std::vector<GroupSummary>& groups);
// CSV with a header row: plain numbers (empty when undefined), one row per group.
std::string csvReport(const std::vector<GroupSummary>& groups);

// "20.2 ± 18.9", or "--" when undefined.
std::string meanStd(double mean, double std);

}  // namespace kdrrf::bench
