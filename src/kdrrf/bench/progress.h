// What `kdrrf bench run` shows while it runs: a progress bar on a terminal, plain lines otherwise.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "kdrrf/bench/parallel_runner.h"

namespace kdrrf::bench {

// "1h 02m", "3m 20s", "45s".
std::string formatDuration(double seconds);
// The estimated time left: the pool has finished a trial every elapsed / done seconds so far;
// "--" before the first trial finishes.
std::string eta(const Progress& p);
// "[#########-----------]  12/48  ok 10  err 0  running 2  12m 30s  ETA 37m 10s"
std::string progressBar(const Progress& p, int width = 24);
// "[12/48] sim/grasping/kdrrf/seed-12: goal, 23.1 s, 14 actions"
std::string progressLine(const nlohmann::json& line, const Progress& p);

}  // namespace kdrrf::bench
