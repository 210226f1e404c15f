// Running one trial: generate its scene, build its own World, planner and simulated executor
// (nothing is shared with other trials, so trials can run on any threads), run the closed loop
// single-threaded and describe the result as a results line.
#pragma once

#include <atomic>
#include <optional>

#include <nlohmann/json.hpp>

#include "kdrrf/bench/result_line.h"
#include "kdrrf/bench/trial.h"

namespace kdrrf::bench {

struct TrialRunOptions {
  const std::atomic<bool>* cancel = nullptr;  // stops the trial's planning; the trial is then dropped
  bool keep_run = false;                      // also return the full run JSON (execution/run_json.h)
  Provenance where;
};

struct TrialRun {
  bool cancelled = false;            // no line: the trial did not finish
  nlohmann::json line;               // resultLine() or, when the trial threw, errorLine()
  std::optional<nlohmann::json> run;  // with keep_run, when the closed loop ran
};

TrialRun runTrial(const Trial& trial, const TrialRunOptions& options);

}  // namespace kdrrf::bench
