// The run results as JSON (documented in docs/run-format.md).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "kdrrf/execution/closed_loop.h"

namespace kdrrf {

nlohmann::json toJson(const RunResult& r);
nlohmann::json toJson(const State& q);
// One element of the run's "cycles" (what a progress callback is given).
nlohmann::json toJson(const CycleRecord& c);
// {transit, ik, rollout, nearest, rest, total} in seconds.
nlohmann::json toJson(const PhaseTimes& p);
// A run's or a trial's "rollouts": {count, frozen_objects, freeze_redos}.
nlohmann::json toJson(const RolloutTally& r);
// The run's "perception" block (--perception camera) and its figures.
nlohmann::json toJson(const PerceptionRun& p);
nlohmann::json toJson(const PerceptionStats& s);

}  // namespace kdrrf
