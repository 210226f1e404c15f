#include "kdrrf/bench/ompl_log.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>

#include "kdrrf/bench/suite.h"
#include "kdrrf/bench/version.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/task_registry.h"

namespace kdrrf::bench {
namespace {

size_t rank(const std::vector<std::string>& known, const std::string& name) {
  return static_cast<size_t>(std::find(known.begin(), known.end(), name) - known.begin());
}

// A value of a run line: the format's "num", "nan" or "inf".
std::string real(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);
}

// A property value without line breaks.
std::string oneLine(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

// "name = value" lines of a planner configuration: its parameters, in name order.
std::vector<std::string> commonProperties(const nlohmann::json& params) {
  std::vector<std::string> out;
  for (const auto& [name, value] : params.items()) {
    std::string v;
    if (value.is_string()) v = value.get<std::string>();
    else if (value.is_boolean()) v = value.get<bool>() ? "1" : "0";
    else v = value.dump();
    out.push_back(fmt::format("{} = {}", name, oneLine(v)));
  }
  return out;
}

std::string runLine(const TrialRecord& r) {
  const std::vector<std::string>& outcomes = omplOutcomes();
  const size_t outcome = rank(outcomes, r.outcome);
  const std::vector<std::string> values = {
      real(r.planning_time_s),
      r.success ? "1" : "0",
      outcome < outcomes.size() ? fmt::format("{}", outcome) : "",
      fmt::format("{}", r.num_actions),
      fmt::format("{}", r.num_transit_motions),
      fmt::format("{}", r.num_cycles),
      real(r.execution_time_s),
      real(r.wall_time_s),
      real(r.cpu_time_s),
      real(r.budget_s),
      real(r.rearrange_path_m),
      real(r.transit_path_m),
      real(r.transit_joint_rad),
      real(r.heuristic_start),
      real(r.heuristic_final),
      fmt::format("{}", r.trial),
      fmt::format("{}", r.scene_seed),
  };
  std::string line;
  for (const std::string& v : values) line += v + "; ";
  return line;
}

std::string setupText(const OmplExperiment& e) {
  const TrialRecord& first = e.records.front();
  std::set<std::string> scenes, perturbations;
  for (const TrialRecord& r : e.records) {
    scenes.insert(r.scene.dump());
    perturbations.insert(r.perturbation.dump());
  }
  std::string out = fmt::format("kdrrf benchmark: suite {}, task {}\n", first.suite, first.task);
  for (const std::string& s : scenes) out += "scene generator options: " + s + "\n";
  for (const std::string& p : perturbations) out += "executor perturbation: " + p + "\n";
  out += "time: planning time (s) of the closed loop, execution excluded; solved: the task goal holds at the end\n";
  out += "random seed: the first trial's scene seed; trial t uses scene seed (first + t)\n";
  return out;
}

}  // namespace

const std::vector<std::string>& omplRunProperties() {
  static const std::vector<std::string> p = {
      "time REAL",
      "solved BOOLEAN",
      "outcome ENUM",
      "num_actions INTEGER",
      "num_transit_motions INTEGER",
      "num_cycles INTEGER",
      "execution_time REAL",
      "wall_time REAL",
      "cpu_time REAL",
      "budget REAL",
      "rearrange_path_length REAL",
      "transit_path_length REAL",
      "transit_joint_length REAL",
      "heuristic_start REAL",
      "heuristic_final REAL",
      "trial INTEGER",
      "scene_seed INTEGER",
  };
  return p;
}

const std::vector<std::string>& omplOutcomes() {
  static const std::vector<std::string> o = {"goal", "budget", "open-loop-miss", "execution-failed", "cancelled",
                                             "error"};
  return o;
}

std::vector<OmplExperiment> omplExperiments(const std::vector<TrialRecord>& records) {
  using Key = std::tuple<size_t, std::string, size_t, std::string>;
  std::map<Key, std::vector<TrialRecord>> groups;
  for (const TrialRecord& r : records)
    groups[{rank(suiteNames(), r.suite), r.suite, rank(taskTypes(), r.task), r.task}].push_back(r);
  std::vector<OmplExperiment> out;
  for (auto& [key, members] : groups)
    out.push_back({fmt::format("{}-{}", std::get<1>(key), std::get<3>(key)), std::move(members)});
  return out;
}

std::string omplLog(const OmplExperiment& e) {
  if (e.records.empty()) throw std::invalid_argument("omplLog: experiment '" + e.name + "' has no runs");
  // Planner configurations: a planner name with one parameter set, in planner registry order.
  using ConfigKey = std::tuple<size_t, std::string, std::string>;
  std::map<ConfigKey, std::vector<const TrialRecord*>> configs;
  std::map<std::string, int> configs_per_planner;
  for (const TrialRecord& r : e.records) {
    auto [it, fresh] = configs.try_emplace({rank(plannerNames(), r.planner), r.planner, r.params.dump()});
    if (fresh) ++configs_per_planner[r.planner];
    it->second.push_back(&r);
  }

  double budget = 0, total_time = 0;
  std::uint64_t first_seed = e.records.front().scene_seed;
  std::string started = e.records.front().finished_at, host = e.records.front().host;
  std::set<std::string> cpus;
  size_t runs_per_planner = 0;
  for (const TrialRecord& r : e.records) {
    budget = std::max(budget, r.budget_s);
    if (std::isfinite(r.wall_time_s)) total_time += r.wall_time_s;
    first_seed = std::min(first_seed, r.scene_seed);
    started = std::min(started, r.finished_at);
    cpus.insert(r.cpu);
  }
  for (const auto& [key, runs] : configs) runs_per_planner = std::max(runs_per_planner, runs.size());
  if (!started.empty() && started.back() == 'Z') started.pop_back();  // OMPL writes ISO time without a zone

  // Preamble, in the grammar's order: version, experiment, hostname, date, setup, cpuinfo, seed,
  // time limit, memory limit, runs, total time, enums, planner count.
  std::string out = fmt::format("kdrrf version {}\n", kVersion);
  out += fmt::format("Experiment {}\n", e.name);
  out += fmt::format("Running on {}\n", host.empty() ? "unknown" : oneLine(host));
  out += fmt::format("Starting at {}\n", started);
  out += "<<<|\n" + setupText(e) + "|>>>\n";
  out += "<<<|\n";
  for (const std::string& cpu : cpus) out += cpu + "\n";
  out += "|>>>\n";
  out += fmt::format("{} is the random seed\n", first_seed);
  out += fmt::format("{} seconds per run\n", real(budget));
  out += "0 MB per run\n";  // no memory limit
  out += fmt::format("{} runs per planner\n", runs_per_planner);
  out += fmt::format("{} seconds spent to collect the data\n", real(total_time));
  out += "1 enum type\n";
  out += "outcome|" + fmt::format("{}", fmt::join(omplOutcomes(), "|")) + "\n";
  out += fmt::format("{} planners\n", configs.size());

  std::map<std::string, int> seen;
  for (const auto& [key, runs] : configs) {
    const std::string& planner = std::get<1>(key);
    // Several parameter sets of one planner get numbered names, so Planner Arena tells them apart.
    const int k = ++seen[planner];
    out += (configs_per_planner[planner] > 1 ? fmt::format("{}_{}", planner, k) : planner) + "\n";
    const std::vector<std::string> common = commonProperties(runs.front()->params);
    out += fmt::format("{} common properties\n", common.size());
    for (const std::string& c : common) out += c + "\n";
    out += fmt::format("{} properties for each run\n", omplRunProperties().size());
    for (const std::string& p : omplRunProperties()) out += p + "\n";
    out += fmt::format("{} runs\n", runs.size());
    for (const TrialRecord* r : runs) out += runLine(*r) + "\n";
    out += ".\n";
  }
  return out;
}

}  // namespace kdrrf::bench
