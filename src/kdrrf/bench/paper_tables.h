// The paper's reported results, as data, for the report to print beside ours.
#pragma once

#include <optional>
#include <string>

namespace kdrrf::bench {

struct MeanStd {
  double mean = 0, std = 0;
};

struct PaperFigures {
  int successes = 0, trials = 0;
  std::optional<MeanStd> time_s;   // over successful trials; none when nothing succeeded
  std::optional<MeanStd> actions;  // rearranging actions, over successful trials
};

// Table "I" (simulation) or "II" (real robot) of Ren et al., ICRA 2023, for a task type and a
// planner name of the registry; nullptr for anything the paper does not report (kdrrf-uniform).
const PaperFigures* paperFigures(const std::string& table, const std::string& task, const std::string& planner);

}  // namespace kdrrf::bench
