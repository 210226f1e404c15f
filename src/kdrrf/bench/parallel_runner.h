// Running a list of trials on a pool of threads, one trial per thread at a time, each trial's line
// appended to the results file as soon as it finishes. Setting the cancel flag (Ctrl-C) starts no
// further trial and cancels the ones in flight, whose lines are not written.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kdrrf/bench/results_file.h"
#include "kdrrf/bench/trial_runner.h"

namespace kdrrf::bench {

struct Progress {
  int done = 0, total = 0, successes = 0, errors = 0, running = 0;
  double elapsed_s = 0;
};

// After each finished trial (line written), from a worker thread, one call at a time.
using TrialDoneCallback = std::function<void(const Trial&, const nlohmann::json& line, const Progress&)>;

struct ParallelRunOptions {
  int jobs = 1;
  const std::atomic<bool>* cancel = nullptr;
  std::string runs_dir;  // non-empty: each trial's full run JSON is written there as <key>.json
  Provenance where;      // where.jobs is set from jobs
  TrialDoneCallback on_done;
  // About once a second, from the calling thread (for a live progress bar).
  std::function<void(const Progress&)> on_tick;
};

struct ParallelRunSummary {
  Progress progress;
  bool cancelled = false;
};

// Throws the first error of writing a line or a run file, after the other threads stopped.
ParallelRunSummary runTrialsInParallel(const std::vector<Trial>& trials, ResultsAppender& results,
                                       const ParallelRunOptions& options);

// The run file of a trial in runs_dir: the key with '/' replaced by '_', plus ".json".
std::string runFileName(const Trial& trial);

}  // namespace kdrrf::bench
