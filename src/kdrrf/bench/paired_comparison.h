// Two results files of the same trials side by side (`kdrrf bench compare`): one build against
// another, one thread count against another, one day against another. Trials pair up by key
// (suite, task, planner row, seed). Per group it tells how many pairs took the same decisions, and
// for the pairs that reached the goal in both, how planning time changed: the median of the
// per-trial ratios with its bootstrap interval, the ratio of the sums, and a Wilcoxon signed-rank
// test; the ratio over the pairs that took the same decisions is the machine's own drift, the
// control for the rest. Why paired: the same scene and seed take the same decisions at every thread count, so a
// per-trial ratio isolates speed, where two medians of unpaired samples mix it with the scenes.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "kdrrf/bench/result_line.h"
#include "kdrrf/bench/statistics.h"

namespace kdrrf::bench {

// Whether two lines of one trial record the same run: the same outcome, actions, cycles, transits
// and final heuristic value (bit for bit). Planning time is not compared: it is wall time.
bool sameDecisions(const TrialRecord& before, const TrialRecord& after);

struct PairedGroup {
  std::string suite, task, label;
  int pairs = 0;           // trials in both files
  int same_decisions = 0;  // of them, the same run (sameDecisions)
  int success_before = 0, success_after = 0;
  // The pairs that reached the goal in both, in key order: planning time and actions.
  std::vector<double> time_before_s, time_after_s, actions_before, actions_after;
  // Over those pairs: the median of after / before with its bootstrap 95 % interval, the sum of
  // after over the sum of before, and the signed-rank test of after against before.
  double ratio_median = std::numeric_limits<double>::quiet_NaN();
  double ratio_total = std::numeric_limits<double>::quiet_NaN();
  // The median ratio over those of them that took the same decisions: the same work done twice,
  // so it measures the machine (another hour, another load) rather than the change.
  double ratio_same_median = std::numeric_limits<double>::quiet_NaN();
  Interval ratio_median_ci;
  SignedRankTest time_test;
};

struct PairedComparison {
  std::vector<PairedGroup> groups;  // in report order (report.h groupOrder)
  int only_before = 0, only_after = 0;  // trials in one file only
  // Per file: distinct code versions, machines ("cpu (host), J jobs x T threads") and the range of
  // finishing times.
  struct Provenance {
    std::vector<std::string> versions, machines;
    std::string first_finished, last_finished;
  } before, after;
};

// Throws std::runtime_error when no trial is in both.
PairedComparison compareRuns(const std::vector<TrialRecord>& before, const std::vector<TrialRecord>& after);

// Markdown: the table, then what each file holds; `before_name` and `after_name` label the files.
std::string pairedMarkdown(const PairedComparison& comparison, const std::string& before_name,
                           const std::string& after_name);

}  // namespace kdrrf::bench
