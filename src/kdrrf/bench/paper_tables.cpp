#include "kdrrf/bench/paper_tables.h"

#include <map>
#include <tuple>

namespace kdrrf::bench {
namespace {

using Key = std::tuple<std::string, std::string, std::string>;  // table, task, planner

PaperFigures figures(int successes, int trials, std::optional<MeanStd> time, std::optional<MeanStd> actions) {
  return {successes, trials, time, actions};
}

const std::map<Key, PaperFigures>& table() {
  static const std::map<Key, PaperFigures> t = {
      // Table I, "Experiment results of the 4 tasks in simulation" (100 trials per task).
      {{"I", "grasping", "dhrrt"}, figures(84, 100, MeanStd{43.1, 39.9}, MeanStd{40.1, 33.4})},
      {{"I", "grasping", "kdrrf"}, figures(96, 100, MeanStd{20.2, 18.9}, MeanStd{11.2, 9.7})},
      {{"I", "relocating", "dhrrt"}, figures(88, 100, MeanStd{32.3, 39.0}, MeanStd{37.1, 36.5})},
      {{"I", "relocating", "kdrrf"}, figures(95, 100, MeanStd{23.5, 19.4}, MeanStd{16.1, 9.5})},
      {{"I", "sorting", "dhrrt"}, figures(62, 100, MeanStd{111.4, 76.0}, MeanStd{227.7, 108.2})},
      {{"I", "sorting", "kdrrf"}, figures(99, 100, MeanStd{31.1, 14.3}, MeanStd{54.9, 14.8})},
      {{"I", "sorting-goals", "dhrrt"}, figures(19, 100, MeanStd{215.3, 52.4}, MeanStd{311.5, 76.0})},
      {{"I", "sorting-goals", "kdrrf"}, figures(100, 100, MeanStd{48.9, 10.9}, MeanStd{54.9, 8.5})},
      // Table II, "Experiment results of the 4 tasks in the real world" (10 trials per task);
      // dhRRT never succeeded at sorting with goals, so it has no time or action figures ("--").
      {{"II", "grasping", "dhrrt"}, figures(7, 10, MeanStd{14.8, 3.5}, MeanStd{83.9, 20.9})},
      {{"II", "grasping", "kdrrf"}, figures(9, 10, MeanStd{25.8, 13.4}, MeanStd{40.6, 19.9})},
      {{"II", "relocating", "dhrrt"}, figures(10, 10, MeanStd{25.3, 11.5}, MeanStd{105.8, 37.2})},
      {{"II", "relocating", "kdrrf"}, figures(7, 10, MeanStd{29.4, 14.5}, MeanStd{49.6, 11.5})},
      {{"II", "sorting", "dhrrt"}, figures(1, 10, MeanStd{54.8, 0.0}, MeanStd{63.0, 0.0})},
      {{"II", "sorting", "kdrrf"}, figures(7, 10, MeanStd{30.7, 10.4}, MeanStd{34.3, 11.2})},
      {{"II", "sorting-goals", "dhrrt"}, figures(0, 10, std::nullopt, std::nullopt)},
      {{"II", "sorting-goals", "kdrrf"}, figures(9, 10, MeanStd{103.8, 49.0}, MeanStd{46.1, 11.2})},
  };
  return t;
}

}  // namespace

const PaperFigures* paperFigures(const std::string& table_name, const std::string& task, const std::string& planner) {
  const auto it = table().find({table_name, task, planner});
  return it == table().end() ? nullptr : &it->second;
}

}  // namespace kdrrf::bench
