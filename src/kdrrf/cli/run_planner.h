// What `kdrrf plan` and `kdrrf demo` share: the planner options on the command line and one
// closed-loop run with a progress line.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "kdrrf/execution/closed_loop.h"
#include "kdrrf/execution/simulated_executor.h"

namespace kdrrf::cli {

struct PlanOptions {
  std::string planner = "kdrrf";
  std::uint64_t seed = 1;
  double budget = 180;
  std::vector<std::string> params;  // name=value
  ExecutorPerturbation perturbation;
  std::string executor = "simple";  // simple | full (execution/simulated_run.h)
  std::string perception = "gaussian";  // execution/simulated_run.h
  bool smooth = false;                  // --executor full follows smoothed trajectories
  int threads = 1;
  const std::atomic<bool>* cancel = nullptr;
};

void addPlanOptions(CLI::App& cmd, PlanOptions& opts);
// Builds the planner and a simulated executor for the scene and runs the closed loop. With
// `progress`, prints a live line (cycle, forest size, heuristic, elapsed) to stderr.
RunResult runPlanner(const Scene& scene, const PlanOptions& opts, bool progress);

}  // namespace kdrrf::cli
