#include "kdrrf/bench/paired_comparison.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

#include "kdrrf/bench/report.h"

namespace kdrrf::bench {
namespace {

PairedComparison::Provenance provenanceOf(const std::vector<const TrialRecord*>& records) {
  PairedComparison::Provenance p;
  for (const TrialRecord* r : records) {
    addDistinct(p.versions, r->version);
    addDistinct(p.machines, machineLabel(*r));
    if (r->finished_at.empty()) continue;
    if (p.first_finished.empty() || r->finished_at < p.first_finished) p.first_finished = r->finished_at;
    if (r->finished_at > p.last_finished) p.last_finished = r->finished_at;
  }
  return p;
}

std::string number(double v, int digits) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "--"; }

std::string describe(const PairedComparison::Provenance& p) {
  const std::string when = p.first_finished.empty() ? "" : fmt::format("; finished {} to {}", p.first_finished, p.last_finished);
  return fmt::format("kdrrf {}; {}{}", fmt::join(p.versions, ", "), fmt::join(p.machines, "; "), when);
}

}  // namespace

bool sameDecisions(const TrialRecord& before, const TrialRecord& after) {
  return before.outcome == after.outcome && before.num_actions == after.num_actions &&
         before.num_cycles == after.num_cycles && before.num_transit_motions == after.num_transit_motions &&
         before.heuristic_final == after.heuristic_final;
}

PairedComparison compareRuns(const std::vector<TrialRecord>& before, const std::vector<TrialRecord>& after) {
  std::map<std::string, const TrialRecord*> earlier;
  for (const TrialRecord& r : before) earlier[r.key] = &r;
  std::map<GroupOrder, std::vector<std::pair<const TrialRecord*, const TrialRecord*>>> groups;
  std::vector<const TrialRecord*> paired_before, paired_after;
  PairedComparison out;
  for (const TrialRecord& r : after) {
    const auto it = earlier.find(r.key);
    if (it == earlier.end()) {
      ++out.only_after;
      continue;
    }
    groups[groupOrder(r)].emplace_back(it->second, &r);
    paired_before.push_back(it->second);
    paired_after.push_back(&r);
  }
  if (groups.empty()) throw std::runtime_error("no trial is in both results files (trials pair up by key)");
  out.only_before = static_cast<int>(before.size() - paired_before.size());
  out.before = provenanceOf(paired_before);
  out.after = provenanceOf(paired_after);

  for (auto& [order, pairs] : groups) {
    std::sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) { return a.second->key < b.second->key; });
    PairedGroup g;
    g.suite = std::get<1>(order);
    g.task = std::get<3>(order);
    g.label = std::get<5>(order);
    g.pairs = static_cast<int>(pairs.size());
    std::vector<double> ratios, same_ratios;
    for (const auto& [b, a] : pairs) {
      const bool same = sameDecisions(*b, *a);
      if (same) ++g.same_decisions;
      g.success_before += b->success_true ? 1 : 0;
      g.success_after += a->success_true ? 1 : 0;
      if (!b->success_true || !a->success_true) continue;
      g.time_before_s.push_back(b->planning_time_s);
      g.time_after_s.push_back(a->planning_time_s);
      g.actions_before.push_back(b->num_actions);
      g.actions_after.push_back(a->num_actions);
      if (!(b->planning_time_s > 0)) continue;
      ratios.push_back(a->planning_time_s / b->planning_time_s);
      if (same) same_ratios.push_back(ratios.back());
    }
    if (!same_ratios.empty()) g.ratio_same_median = median(same_ratios);
    if (!ratios.empty()) {
      g.ratio_median = median(ratios);
      g.ratio_median_ci = bootstrapInterval(ratios, Statistic::Median, bootstrapSeed(g.suite, g.task, g.label + "/compare"));
    }
    double sum_before = 0, sum_after = 0;
    for (size_t i = 0; i < g.time_before_s.size(); ++i) {
      sum_before += g.time_before_s[i];
      sum_after += g.time_after_s[i];
    }
    if (sum_before > 0) g.ratio_total = sum_after / sum_before;
    g.time_test = wilcoxonSignedRank(g.time_after_s, g.time_before_s);
    out.groups.push_back(std::move(g));
  }
  return out;
}

std::string pairedMarkdown(const PairedComparison& c, const std::string& before_name, const std::string& after_name) {
  std::string out = fmt::format("### {} (before) against {} (after)\n\n", before_name, after_name);
  out +=
      "| Suite | Task | Planner | Pairs | Same decisions | Success before → after | Median time before / after (s) "
      "| Time ratio after / before, median [95 %] | Ratio of the sums | Time ratio, same decisions only | p (time) "
      "| Median actions before / after |\n"
      "|---|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
  for (const PairedGroup& g : c.groups) {
    const bool any = !g.time_before_s.empty();
    const std::string ci = std::isfinite(g.ratio_median_ci.lo)
                               ? fmt::format(" [{:.2f}, {:.2f}]", g.ratio_median_ci.lo, g.ratio_median_ci.hi)
                               : "";
    out += fmt::format("| {} | {} | {} | {} | {} | {} → {} | {} / {} | {}{} | {} | {} | {} | {} / {} |\n", g.suite,
                       g.task, g.label, g.pairs, g.same_decisions, g.success_before, g.success_after,
                       any ? number(median(g.time_before_s), 1) : "--", any ? number(median(g.time_after_s), 1) : "--",
                       number(g.ratio_median, 2), ci, number(g.ratio_total, 2), number(g.ratio_same_median, 2),
                       pValue(g.time_test.p),
                       any ? number(median(g.actions_before), 1) : "--", any ? number(median(g.actions_after), 1) : "--");
  }
  out += fmt::format(
      "\nPairs: trials (suite, task, planner row, scene seed) in both files; {} only in the first, {} only in the "
      "second. Same decisions: the same outcome, actions, cycles, transits and final heuristic value. Success: true "
      "successes (the executor's true state). Times, ratios and the test are over the pairs that reached the goal in "
      "both: the median of the per-trial ratios with its bootstrap 95 % interval (percentile, 2000 resamples, "
      "seeded per row), the sum of the second's planning times over the sum of the first's, the median ratio over the "
      "pairs that took the same decisions (the same work twice: the machine's drift between the runs, the control "
      "for the others), and a two-sided Wilcoxon signed-rank test of the paired times (exact without ties, else the "
      "normal approximation). A ratio below 1: the second is faster. Planning time is wall time: compare runs made on "
      "one machine under the same load.\n\n",
      c.only_before, c.only_after);
  out += fmt::format("Before ({}): {}.\n\nAfter ({}): {}.\n", before_name, describe(c.before), after_name,
                     describe(c.after));
  return out;
}

}  // namespace kdrrf::bench
