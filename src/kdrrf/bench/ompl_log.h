// Results as OMPL benchmark logs (OMPL's doc/markdown/benchmark.md, "The benchmark logfile
// format"), so that ompl_benchmark_statistics.py turns them into a database for Planner Arena.
// One experiment per (suite, task), one planner configuration per planner name and parameter set,
// one run per trial with the properties listed in docs/benchmark.md. That script reads one
// experiment per file, so each experiment is a file of its own.
#pragma once

#include <string>
#include <vector>

#include "kdrrf/bench/result_line.h"

namespace kdrrf::bench {

struct OmplExperiment {
  std::string name;  // "<suite>-<task>": one word, as the format wants
  std::vector<TrialRecord> records;
};

// The experiments of the records, in suite and task registry order.
std::vector<OmplExperiment> omplExperiments(const std::vector<TrialRecord>& records);
// The log file of one experiment.
std::string omplLog(const OmplExperiment& experiment);

// The run properties, "name TYPE", in the order of each run line's values.
const std::vector<std::string>& omplRunProperties();
// The values of the outcome enum, in the order of their codes.
const std::vector<std::string>& omplOutcomes();

}  // namespace kdrrf::bench
