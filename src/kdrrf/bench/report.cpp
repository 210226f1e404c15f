#include "kdrrf/bench/report.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include <fmt/format.h>

#include "kdrrf/bench/paper_tables.h"
#include "kdrrf/bench/suite.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/task_registry.h"

namespace kdrrf::bench {
namespace {

size_t rank(const std::vector<std::string>& known, const std::string& name) {
  return static_cast<size_t>(std::find(known.begin(), known.end(), name) - known.begin());
}

// "sim, N = 36" or "real, N = 6, L = 3" from a generated scene, else from the generator options.
std::string sceneLabel(const TrialRecord& r) {
  const nlohmann::json& scene = r.scene;
  std::string out = scene.value("setup", "?");
  if (r.scene_objects > 0)
    return out + fmt::format(", N = {}", r.scene_objects) +
           (r.scene_classes > 1 ? fmt::format(", L = {}", r.scene_classes) : "");
  const int objects = scene.value("num_objects", 0);
  const int classes = scene.value("num_classes", 0);
  if (objects > 0) out += fmt::format(", N = {}", objects);
  if (classes > 0) out += fmt::format(", L = {}", classes);
  return out;
}

// The paper table a suite is compared with ("" for none).
std::string paperTableOf(const std::string& suite) {
  for (const std::string& name : suiteNames())
    if (name == suite) return findSuite(name).paper_table;
  return "";
}

std::string number(double v, int digits = 1) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : ""; }

std::string budget(const GroupSummary& g) {
  return g.budget_min_s == g.budget_max_s ? fmt::format("{:g}", g.budget_min_s)
                                          : fmt::format("{:g}–{:g}", g.budget_min_s, g.budget_max_s);
}

std::string successCell(const GroupSummary& g) {
  std::string out = fmt::format("{} / {}", g.successes, g.trials);
  if (g.errors > 0) out += fmt::format(" ({} error{})", g.errors, g.errors == 1 ? "" : "s");
  return out;
}

std::string paperMeanStd(const std::optional<MeanStd>& m) { return m ? meanStd(m->mean, m->std) : "--"; }

}  // namespace

std::string meanStd(double mean, double std) {
  if (!std::isfinite(mean)) return "--";
  return fmt::format("{:.1f} ± {:.1f}", mean, std);
}

std::vector<GroupSummary> summarizeGroups(const std::vector<TrialRecord>& records) {
  using Key = std::tuple<size_t, std::string, size_t, std::string, size_t, std::string>;
  std::map<Key, std::vector<const TrialRecord*>> groups;
  for (const TrialRecord& r : records)
    groups[{rank(suiteNames(), r.suite), r.suite, rank(taskTypes(), r.task), r.task, rank(plannerNames(), r.planner),
            r.planner}]
        .push_back(&r);
  std::vector<GroupSummary> out;
  for (const auto& [key, members] : groups) {
    GroupSummary g;
    g.suite = std::get<1>(key);
    g.task = std::get<3>(key);
    g.planner = std::get<5>(key);
    g.trials = static_cast<int>(members.size());
    g.scene = sceneLabel(*members.front());
    g.budget_min_s = g.budget_max_s = members.front()->budget_s;
    std::vector<double> times, actions;
    for (const TrialRecord* r : members) {
      g.budget_min_s = std::min(g.budget_min_s, r->budget_s);
      g.budget_max_s = std::max(g.budget_max_s, r->budget_s);
      if (r->scene_objects > 0 && g.scene.find("N =") == std::string::npos) g.scene = sceneLabel(*r);
      if (r->outcome == kErrorOutcome) ++g.errors;
      if (std::isfinite(r->wall_time_s) && std::isfinite(r->cpu_time_s)) {
        g.wall_s += r->wall_time_s;
        g.cpu_s += r->cpu_time_s;
      }
      if (!r->success) continue;
      ++g.successes;
      times.push_back(r->planning_time_s);
      actions.push_back(r->num_actions);
    }
    g.time_s = summarize(times);
    g.actions = summarize(actions);
    out.push_back(std::move(g));
  }
  return out;
}

std::string markdownReport(const std::vector<GroupSummary>& groups) {
  std::string out;
  for (size_t i = 0; i < groups.size();) {
    const std::string suite = groups[i].suite;
    double wall = 0, cpu = 0;
    const std::string table = paperTableOf(suite);
    const std::string title = table.empty() ? "" : findSuite(suite).title;
    out += fmt::format("### Suite {}{}\n\n", suite, title.empty() ? "" : ": " + title);
    out += "| Task | Planner | Scene | Budget (s) | Success | Time (s) | Num. actions | Median time (s) |";
    if (!table.empty()) out += " Paper success | Paper time (s) | Paper num. actions |";
    out += "\n|---|---|---|--:|--:|--:|--:|--:|";
    if (!table.empty()) out += "--:|--:|--:|";
    out += "\n";
    for (; i < groups.size() && groups[i].suite == suite; ++i) {
      const GroupSummary& g = groups[i];
      wall += g.wall_s, cpu += g.cpu_s;
      out += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |", g.task, g.planner, g.scene, budget(g),
                         successCell(g), meanStd(g.time_s.mean, g.time_s.std), meanStd(g.actions.mean, g.actions.std),
                         std::isfinite(g.time_s.median) ? number(g.time_s.median) : "--");
      if (!table.empty()) {
        const PaperFigures* p = paperFigures(table, g.task, g.planner);
        if (p)
          out += fmt::format(" {} / {} | {} | {} |", p->successes, p->trials, paperMeanStd(p->time_s),
                             paperMeanStd(p->actions));
        else
          out += " | | |";
      }
      out += "\n";
    }
    out += "\nTime and Num. actions: mean ± standard deviation (population) over the successful trials; the "
           "median time is over the successful trials too; `--`: no successful trial.";
    if (!table.empty())
      out += fmt::format(" Paper: Ren et al., ICRA 2023, Table {} (dhRRT and kdRRF only).", table);
    if (suite == "quick")
      out += " The quick suite uses far smaller scenes and budgets than the paper: its figures are not comparable.";
    if (wall > 0) {
      const double share = 100 * cpu / wall;
      out += fmt::format(" Planning time is wall time; each trial's thread got {:.0f} % of a core on average", share);
      out += share < 90 ? " (the machine was oversubscribed: times are inflated)." : ".";
    }
    out += "\n\n";
  }
  return out;
}

std::string csvReport(const std::vector<GroupSummary>& groups) {
  std::string out =
      "suite,task,planner,scene,trials,successes,errors,success_rate,budget_min_s,budget_max_s,time_mean_s,"
      "time_std_s,time_median_s,actions_mean,actions_std,actions_median,paper_table,paper_successes,paper_trials,"
      "paper_time_mean_s,paper_time_std_s,paper_actions_mean,paper_actions_std\n";
  for (const GroupSummary& g : groups) {
    const std::string table = paperTableOf(g.suite);
    const PaperFigures* p = table.empty() ? nullptr : paperFigures(table, g.task, g.planner);
    const auto opt = [](const std::optional<MeanStd>& m, bool std) {
      return m ? number(std ? m->std : m->mean) : std::string();
    };
    out += fmt::format("{},{},{},\"{}\",{},{},{},{},{:g},{:g},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", g.suite, g.task,
                       g.planner, g.scene, g.trials, g.successes, g.errors,
                       number(g.trials > 0 ? static_cast<double>(g.successes) / g.trials : NAN, 4), g.budget_min_s,
                       g.budget_max_s, number(g.time_s.mean, 3), number(g.time_s.std, 3), number(g.time_s.median, 3),
                       number(g.actions.mean, 3), number(g.actions.std, 3), number(g.actions.median, 3),
                       p ? table : "", p ? fmt::format("{}", p->successes) : "",
                       p ? fmt::format("{}", p->trials) : "", p ? opt(p->time_s, false) : "",
                       p ? opt(p->time_s, true) : "", p ? opt(p->actions, false) : "", p ? opt(p->actions, true) : "");
  }
  return out;
}

}  // namespace kdrrf::bench
