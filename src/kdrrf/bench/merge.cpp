#include "kdrrf/bench/merge.h"

#include <algorithm>
#include <map>
#include <tuple>

#include <fmt/format.h>

#include "kdrrf/bench/result_line.h"
#include "kdrrf/bench/suite.h"
#include "kdrrf/bench/trial.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/task_registry.h"

namespace kdrrf::bench {
namespace {

// Position of `name` in `known`, unknown names after all known ones.
size_t rank(const std::vector<std::string>& known, const std::string& name) {
  return static_cast<size_t>(std::find(known.begin(), known.end(), name) - known.begin());
}

auto sortKey(const TrialRecord& r) {
  return std::make_tuple(rank(suiteNames(), r.suite), r.suite, rank(taskTypes(), r.task), r.task,
                         rank(plannerNames(), r.planner), r.planner, r.trial, r.scene_seed);
}

}  // namespace

bool lineBefore(const nlohmann::json& a, const nlohmann::json& b) {
  return sortKey(parseRecord(a)) < sortKey(parseRecord(b));
}

std::vector<nlohmann::json> mergeLines(const std::vector<NamedLines>& inputs) {
  struct Entry {
    nlohmann::json line;
    TrialRecord record;
    std::string from;
  };
  std::vector<Entry> entries;
  std::map<std::string, size_t> by_key;
  for (const NamedLines& input : inputs) {
    for (size_t i = 0; i < input.lines.size(); ++i) {
      const nlohmann::json& line = input.lines[i];
      TrialRecord record;
      try {
        record = parseRecord(line);
      } catch (const RecordError& e) {
        throw RecordError(fmt::format("{}: line {}: {}", input.name, i + 1, e.what()));
      }
      // One trial: suite, task, row label and scene seed. The label, not the line's key, tells a
      // camera trial from a Gaussian one: builds before 2026-12-17 keyed both alike.
      const auto [it, fresh] = by_key.emplace(trialKey(record.suite, record.task, record.label(), record.scene_seed),
                                              entries.size());
      if (!fresh) {
        const Entry& seen = entries[it->second];
        if (seen.line != line)
          throw MergeConflict(fmt::format("trial {} is in {} and in {} with different contents{}", record.key,
                                          seen.from, input.name,
                                          seen.record.config != record.config ? " (different settings)" : ""));
        continue;
      }
      entries.push_back({line, std::move(record), input.name});
    }
  }
  std::stable_sort(entries.begin(), entries.end(),
                   [](const Entry& a, const Entry& b) { return sortKey(a.record) < sortKey(b.record); });
  std::vector<nlohmann::json> out;
  out.reserve(entries.size());
  for (Entry& e : entries) out.push_back(std::move(e.line));
  return out;
}

}  // namespace kdrrf::bench
