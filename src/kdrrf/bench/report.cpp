#include "kdrrf/bench/report.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include <fmt/format.h>

#include "kdrrf/bench/paper_tables.h"
#include "kdrrf/bench/suite.h"
#include "kdrrf/model/random.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/task_registry.h"

namespace kdrrf::bench {
namespace {

size_t rank(const std::vector<std::string>& known, const std::string& name) {
  return static_cast<size_t>(std::find(known.begin(), known.end(), name) - known.begin());
}

// A row's place: the suite's own order of planners and variants, then the registry's.
size_t labelRank(const std::string& suite, const std::string& label) {
  for (const std::string& name : suiteNames())
    if (name == suite) {
      const std::vector<std::string>& order = findSuite(name).planners;
      const size_t r = rank(order, label);
      if (r < order.size()) return r;
    }
  return 1000 + rank(plannerNames(), label);
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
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

// "[lo, hi]" or "" when undefined.
std::string interval(const Interval& i, int digits = 1) {
  if (!std::isfinite(i.lo) || !std::isfinite(i.hi)) return "";
  return fmt::format("[{:.{}f}, {:.{}f}]", i.lo, digits, i.hi, digits);
}

// "12.4 [10.1, 15.0]" or "--".
std::string withInterval(double v, const Interval& i) {
  if (!std::isfinite(v)) return "--";
  const std::string ci = interval(i);
  return ci.empty() ? number(v) : number(v) + " " + ci;
}

std::string successCell(const GroupSummary& g) {
  std::string out = fmt::format("{} / {}", g.successes, g.trials);
  if (std::isfinite(g.success_ci.lo))
    out += fmt::format(" ({:.0f}–{:.0f} %)", 100 * g.success_ci.lo, 100 * g.success_ci.hi);
  if (g.errors > 0) out += fmt::format(" ({} error{})", g.errors, g.errors == 1 ? "" : "s");
  return out;
}

std::string paperMeanStd(const std::optional<MeanStd>& m) { return m ? meanStd(m->mean, m->std) : "--"; }

}  // namespace

std::string meanStd(double mean, double std) {
  if (!std::isfinite(mean)) return "--";
  return fmt::format("{:.1f} ± {:.1f}", mean, std);
}

std::uint64_t bootstrapSeed(const std::string& suite, const std::string& task, const std::string& label) {
  return fnv1a(suite + "/" + task + "/" + label);
}

GroupOrder groupOrder(const TrialRecord& r) {
  return {rank(suiteNames(), r.suite), r.suite, rank(taskTypes(), r.task), r.task, labelRank(r.suite, r.label()),
          r.label()};
}

void addDistinct(std::vector<std::string>& list, const std::string& value) {
  if (!value.empty() && std::find(list.begin(), list.end(), value) == list.end()) list.push_back(value);
}

std::string pValue(double p) {
  if (!std::isfinite(p)) return "--";
  return p < 0.001 ? "< 0.001" : fmt::format("{:.3f}", p);
}

std::string machineLabel(const TrialRecord& r) {
  return fmt::format("{} ({}), {} job{} x {} thread{}", r.cpu, r.host, r.jobs, r.jobs == 1 ? "" : "s", r.threads,
                     r.threads == 1 ? "" : "s");
}

namespace {

// A group's summary before its trials are added: its names, its first trial's ranges and label,
// and NaN for the worst cases no trial has shown yet.
GroupSummary startGroup(const GroupOrder& key, const std::vector<const TrialRecord*>& members) {
  GroupSummary g;
  g.suite = std::get<1>(key);
  g.task = std::get<3>(key);
  g.planner = std::get<5>(key);
  g.base_planner = members.front()->planner;
  g.trials = static_cast<int>(members.size());
  g.scene = sceneLabel(*members.front());
  g.budget_min_s = g.budget_max_s = members.front()->budget_s;
  g.seed_min = g.seed_max = members.front()->scene_seed;
  g.first_finished = g.last_finished = members.front()->finished_at;
  g.max_transit_displacement_m = std::numeric_limits<double>::quiet_NaN();
  g.max_overrun_s = std::numeric_limits<double>::quiet_NaN();
  return g;
}

// Widens the budget, seed and date ranges and lists the machine and version: the provenance.
void widenProvenance(GroupSummary& g, const TrialRecord& r) {
  g.budget_min_s = std::min(g.budget_min_s, r.budget_s);
  g.budget_max_s = std::max(g.budget_max_s, r.budget_s);
  g.seed_min = std::min(g.seed_min, r.scene_seed);
  g.seed_max = std::max(g.seed_max, r.scene_seed);
  g.first_finished = std::min(g.first_finished, r.finished_at);
  g.last_finished = std::max(g.last_finished, r.finished_at);
  addDistinct(g.machines, machineLabel(r));
  addDistinct(g.versions, r.version);
}

// Adds what the execution and phase tables sum or pool over every trial, successful or not.
void addExecutionTotals(GroupSummary& g, const TrialRecord& r) {
  g.refused_controls += r.num_refused_controls;
  g.reflex_stops += r.reflex_stops;
  g.gap_object_mm.insert(g.gap_object_mm.end(), r.gap_object_mm.begin(), r.gap_object_mm.end());
  g.gap_yaw_rad.insert(g.gap_yaw_rad.end(), r.gap_yaw_rad.begin(), r.gap_yaw_rad.end());
  g.gap_tool_mm.insert(g.gap_tool_mm.end(), r.gap_tool_mm.begin(), r.gap_tool_mm.end());
  g.phases += r.phases;
  g.rollouts += r.rollouts;
}

// Adds a camera trial's perception counts, and its pose errors where it detected anything.
void addPerception(GroupSummary::Perception& p, const TrialRecord& r) {
  const PerceptionStats& st = *r.perception;
  ++p.trials;
  p.goals_seen += r.success, p.goals_true += r.success && r.success_true;
  p.observations += st.observations, p.sightings += st.sightings, p.detected += st.detected;
  p.occluded += st.occluded, p.missed_occluded += st.missed_occluded;
  if (st.detected > 0) {
    p.error_mm_median.push_back(st.error_mm_median), p.error_mm_p90.push_back(st.error_mm_p90);
    p.error_deg_median.push_back(st.error_deg_median), p.error_deg_p90.push_back(st.error_deg_p90);
  }
  p.observe_ms_median.push_back(st.observe_ms_median);
  p.observe_ms_max = std::max(p.observe_ms_max, st.observe_ms_max);
}

// Raises the largest budget overrun and transit displacement to the trial's (they stay NaN while
// no trial has one).
void updateWorstCases(GroupSummary& g, const TrialRecord& r) {
  if (r.outcome == "budget")
    g.max_overrun_s = std::isfinite(g.max_overrun_s) ? std::max(g.max_overrun_s, r.planning_time_s - r.budget_s)
                                                     : r.planning_time_s - r.budget_s;
  if (std::isfinite(r.max_transit_displacement_m))
    g.max_transit_displacement_m = std::isfinite(g.max_transit_displacement_m)
                                       ? std::max(g.max_transit_displacement_m, r.max_transit_displacement_m)
                                       : r.max_transit_displacement_m;
}

// Adds a successful trial's cycles, actions, progress, object travel and transit figures, each
// from the lines that recorded it.
void addMotion(GroupSummary::Motion& m, const TrialRecord& r) {
  m.cycles += r.num_cycles, m.actions += r.num_actions, m.transits += r.num_transit_motions;
  m.progress += r.heuristic_start - r.heuristic_final;
  if (std::isfinite(r.object_travel_m)) {
    ++m.travel_trials;
    m.travel_actions += r.num_actions;
    m.object_travel_m += r.object_travel_m;
  }
  if (std::isfinite(r.least_object_travel_m)) {
    ++m.least_travel_trials;
    m.least_travel_m += r.least_object_travel_m;
  }
  if (std::isfinite(r.transit_time_s) && std::isfinite(r.transit_straight_m)) {
    ++m.trials;
    m.over_tolerance += r.num_transits_over_tolerance;
    m.transit_path_m += r.transit_path_m;
    m.transit_bound_m += r.transit_straight_m + 2 * r.transit_lift_total_m;
    m.transit_time_s += r.transit_time_s;
    m.execution_time_s += r.execution_time_s;
  }
}

// The statistics of the successful trials' planning times, actions and executed times, with
// their intervals; the time and action samples are kept for the rank tests between rows.
void finishStatistics(GroupSummary& g, std::vector<double> times, std::vector<double> actions,
                      const std::vector<double>& executed) {
  g.motion.execution_s = summarize(executed);
  g.time_s = summarize(times);
  g.actions = summarize(actions);
  g.success_ci = wilsonInterval(g.successes, g.trials);
  const std::uint64_t seed = bootstrapSeed(g.suite, g.task, g.planner);
  g.time_mean_ci = bootstrapInterval(times, Statistic::Mean, deriveSeed(seed, 0));
  g.time_median_ci = bootstrapInterval(times, Statistic::Median, deriveSeed(seed, 1));
  g.actions_mean_ci = bootstrapInterval(actions, Statistic::Mean, deriveSeed(seed, 2));
  g.actions_median_ci = bootstrapInterval(actions, Statistic::Median, deriveSeed(seed, 3));
  g.success_times_s = std::move(times);
  g.success_actions = std::move(actions);
}

// One group's summary from its trials, in the order they were read.
GroupSummary summarizeGroup(const GroupOrder& key, const std::vector<const TrialRecord*>& members) {
  GroupSummary g = startGroup(key, members);
  std::vector<double> times, actions, executed;
  for (const TrialRecord* r : members) {
    widenProvenance(g, *r);
    addExecutionTotals(g, *r);
    if (r->perception) addPerception(g.perception, *r);
    updateWorstCases(g, *r);
    if (r->scene_objects > 0 && g.scene.find("N =") == std::string::npos) g.scene = sceneLabel(*r);
    if (r->outcome == kErrorOutcome) ++g.errors;
    if (std::isfinite(r->wall_time_s) && std::isfinite(r->cpu_time_s)) {
      g.wall_s += r->wall_time_s;
      g.cpu_s += r->cpu_time_s;
    }
    if (!r->success_true) continue;  // judged on the true state where the executor knew it
    ++g.successes;
    times.push_back(r->planning_time_s);
    actions.push_back(r->num_actions);
    executed.push_back(r->execution_time_s);
    addMotion(g.motion, *r);
  }
  finishStatistics(g, std::move(times), std::move(actions), executed);
  return g;
}

}  // namespace

std::vector<GroupSummary> summarizeGroups(const std::vector<TrialRecord>& records) {
  std::map<GroupOrder, std::vector<const TrialRecord*>> groups;
  for (const TrialRecord& r : records) groups[groupOrder(r)].push_back(&r);
  std::vector<GroupSummary> out;
  for (const auto& [key, members] : groups) out.push_back(summarizeGroup(key, members));
  return out;
}

namespace {

// Trials, seeds, budgets, machines, code versions and dates of one suite's groups.
std::string provenance(const std::vector<const GroupSummary*>& groups) {
  int trials = 0;
  std::uint64_t seed_min = groups.front()->seed_min, seed_max = groups.front()->seed_max;
  double budget_min = groups.front()->budget_min_s, budget_max = groups.front()->budget_max_s;
  std::vector<std::string> machines, versions;
  std::string first = groups.front()->first_finished, last = groups.front()->last_finished;
  int per_min = groups.front()->trials, per_max = per_min;
  for (const GroupSummary* g : groups) {
    trials += g->trials;
    per_min = std::min(per_min, g->trials), per_max = std::max(per_max, g->trials);
    seed_min = std::min(seed_min, g->seed_min), seed_max = std::max(seed_max, g->seed_max);
    budget_min = std::min(budget_min, g->budget_min_s), budget_max = std::max(budget_max, g->budget_max_s);
    for (const std::string& m : g->machines) addDistinct(machines, m);
    for (const std::string& v : g->versions) addDistinct(versions, v);
    first = std::min(first, g->first_finished), last = std::max(last, g->last_finished);
  }
  const std::string per = per_min == per_max ? fmt::format("{}", per_min) : fmt::format("{}–{}", per_min, per_max);
  return fmt::format(
      "Trials: {} in all, {} per cell; scene seeds {}–{} (the same scenes for every planner); budgets {:g}–{:g} s of "
      "planning; machine: {}; kdrrf {}; finished {} to {}.",
      trials, per, seed_min, seed_max, budget_min, budget_max, machines.empty() ? "unknown" : fmt::format("{}", fmt::join(machines, "; ")),
      versions.empty() ? "version unknown" : fmt::format("{}", fmt::join(versions, ", ")), first, last);
}

const GroupSummary* findGroup(const std::vector<const GroupSummary*>& groups, const std::string& task,
                              const std::string& label) {
  for (const GroupSummary* g : groups)
    if (g->task == task && g->planner == label) return g;
  return nullptr;
}

// The pairs of planners the paper compares (and ours against theirs), where both were run.
std::string rankTests(const std::vector<const GroupSummary*>& groups) {
  static const std::vector<std::pair<std::string, std::string>> pairs = {
      {"kdrrf", "dhrrt"}, {"kdrrf", "kdrrf-uniform"}, {"kdrrf-guided", "dhrrt-guided"}, {"kdrrf-guided", "kdrrf"}};
  std::string rows;
  for (const std::string& task : taskTypes())
    for (const auto& [a, b] : pairs) {
      const GroupSummary* ga = findGroup(groups, task, a);
      const GroupSummary* gb = findGroup(groups, task, b);
      if (!ga || !gb) continue;
      const RankTest time = mannWhitneyU(ga->success_times_s, gb->success_times_s);
      const RankTest actions = mannWhitneyU(ga->success_actions, gb->success_actions);
      rows += fmt::format("| {} | {} vs {} | {} / {} | {} / {} | {} | {} / {} | {} |\n", task, a, b, ga->successes,
                          gb->successes, number(ga->time_s.median), number(gb->time_s.median), pValue(time.p),
                          number(ga->actions.median), number(gb->actions.median), pValue(actions.p));
    }
  if (rows.empty()) return "";
  return "| Task | Comparison | Successes | Median time (s) | p (time) | Median actions | p (actions) |\n"
         "|---|---|--:|--:|--:|--:|--:|\n" +
         rows +
         "\nTwo-sided Mann–Whitney U tests over the successful trials (exact without ties, else the normal "
         "approximation with tie correction).\n\n";
}

std::string executionTable(const std::vector<const GroupSummary*>& groups) {
  std::string out =
      "| Task | Planner | Refused controls | Largest transit displacement (mm) | Largest budget overrun (ms) |\n"
      "|---|---|--:|--:|--:|\n";
  for (const GroupSummary* g : groups)
    out += fmt::format("| {} | {} | {} | {} | {} |\n", g->task, g->planner, g->refused_controls,
                       std::isfinite(g->max_transit_displacement_m) ? number(1000 * g->max_transit_displacement_m) : "--",
                       std::isfinite(g->max_overrun_s) ? number(1000 * g->max_overrun_s, 0) : "--");
  return out + "\nRefused controls: summed over the trials (the executor refused a control that would leave Q_valid "
               "and the loop replanned). Transit displacement: the largest displacement of any object over one "
               "transit, over all trials. Budget overrun: planning time past the budget, over the trials the budget "
               "ended (`--`: none).\n\n";
}

std::string ratio(double a, double b, int digits = 2) { return b > 0 ? number(a / b, digits) : "--"; }

// Where executed time and actions go, over the successful trials.
std::string motionTable(const std::vector<const GroupSummary*>& groups) {
  std::string out =
      "| Task | Planner | Median executed time (s) | Transit share of executed time | Transit path ratio | "
      "Transits over tolerance | Cycles per run | Actions per cycle | Cycles with a transit | Progress per action | "
      "Object travel per run (m) | Least travel per run (m) | Object travel per action (mm) |\n"
      "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
  for (const GroupSummary* g : groups) {
    const GroupSummary::Motion& m = g->motion;
    const bool recorded = m.trials > 0;
    out += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", g->task, g->planner,
                       number(m.execution_s.median), recorded ? ratio(m.transit_time_s, m.execution_time_s) : "--",
                       recorded ? ratio(m.transit_path_m, m.transit_bound_m) : "--",
                       recorded ? fmt::format("{} / {}", m.over_tolerance, m.transits) : "--",
                       ratio(m.cycles, g->successes, 1), ratio(m.actions, m.cycles), ratio(m.transits, m.cycles),
                       m.actions > 0 ? fmt::format("{:.4f}", m.progress / m.actions) : "--",
                       ratio(m.object_travel_m, m.travel_trials), ratio(m.least_travel_m, m.least_travel_trials),
                       ratio(1000 * m.object_travel_m, m.travel_actions, 1));
  }
  return out + "\nOver the successful trials. Transit path ratio: the tool centre point's path in transit over the "
               "straight lines between each transit's ends plus twice its lift (1 is the natural lift, move across, "
               "descend). Transits over tolerance: transits that moved an object more than the executor's tolerance "
               "(2 mm; they stop there and the loop replans), of all transits. Progress per action: the heuristic's "
               "decrease over the run per executed action, in the task heuristic's units. Object travel: the objects' "
               "planar displacement from the first observation to the last, summed over the objects; least travel: the "
               "task's lower bound on it (each object's distance to its goal rectangle in sorting with goals, the "
               "target's to the goal disc in relocating; `--` where the task has none).\n\n";
}

// The model gap: the planner's predicted state after each executed rearranging
// segment against the executor's true one, over every trial.
std::string modelGapTable(const std::vector<const GroupSummary*>& groups) {
  bool any = false;
  for (const GroupSummary* g : groups) any = any || !g->gap_object_mm.empty();
  if (!any) return "";
  const auto spread = [](const std::vector<double>& x, double scale) {
    if (x.empty()) return std::string("--");
    std::vector<double> s;
    for (double v : x) s.push_back(scale * v);
    return fmt::format("{} / {} / {}", number(median(s)), number(quantile(s, 0.9)), number(quantile(s, 1.0)));
  };
  std::string out =
      "| Task | Planner | Segments | Object position error (mm) | Object yaw error (deg) | Tool position error (mm) | "
      "Reflex stops |\n|---|---|--:|--:|--:|--:|--:|\n";
  for (const GroupSummary* g : groups)
    out += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", g->task, g->planner, g->gap_object_mm.size(),
                       spread(g->gap_object_mm, 1), spread(g->gap_yaw_rad, 180 / kPi), spread(g->gap_tool_mm, 1),
                       g->reflex_stops);
  return out + "\nModel gap: median / p90 / max over every executed rearranging segment of every trial: the largest "
               "object position and yaw error and the tool's planar position error between the planner's prediction "
               "after the segment's last executed control and the executor's true state then. Rows ending in @full "
               "ran on the full-physics executor. Reflex stops: motions the collision reflex stopped, summed.\n\n";
}

// Perception by camera: detection, occlusion, pose error and cost per task and row.
std::string perceptionTable(const std::vector<const GroupSummary*>& groups) {
  bool any = false;
  for (const GroupSummary* g : groups) any = any || g->perception.trials > 0;
  if (!any) return "";
  const auto medianOf = [](const std::vector<double>& x, int digits) {
    return x.empty() ? std::string("--") : number(median(x), digits);
  };
  const auto percent = [](int k, int n) { return n > 0 ? fmt::format("{:.1f} %", 100.0 * k / n) : std::string("--"); };
  std::string out =
      "| Task | Planner | Trials | Goals seen / true | Observations | Detected | Occluded by the arm | "
      "Misses the arm explains | Position error (mm) | Yaw error (deg) | Observation (ms) |\n"
      "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
  for (const GroupSummary* g : groups) {
    const GroupSummary::Perception& p = g->perception;
    if (p.trials == 0) continue;
    out += fmt::format("| {} | {} | {} | {} / {} | {} | {} | {} | {} | {} / {} | {} / {} | {} / {} |\n", g->task,
                       g->planner, p.trials, p.goals_seen, p.goals_true, p.observations, percent(p.detected, p.sightings), percent(p.occluded, p.sightings),
                       percent(p.missed_occluded, p.sightings - p.detected), medianOf(p.error_mm_median, 2),
                       medianOf(p.error_mm_p90, 2), medianOf(p.error_deg_median, 3), medianOf(p.error_deg_p90, 3),
                       medianOf(p.observe_ms_median, 0), number(p.observe_ms_max, 0));
  }
  return out + "\nPerception by camera (rows ending in @camera...): Goals seen / true: the trials that ended on the goal "
               "as observed, and of them those whose true state meets it. Detected and Occluded are shares of all sightings "
               "(objects x observations); Misses the arm explains: of the missed sightings, those whose tag the arm "
               "hid (ray casts). Errors of the detected objects against the true pose: the median over the trials of "
               "each trial's median / of its 90th percentile. Observation: render and detect, the median over the "
               "trials of each trial's median / the largest.\n\n";
}

std::string signedNumber(double v) { return std::isfinite(v) ? fmt::format("{:+.1f}", v) : "--"; }

// Each variant against the suite's full configuration (its first planner), task by task.
std::string ablationTable(const Suite& suite, const std::vector<const GroupSummary*>& groups) {
  const std::string& full = suite.planners.front();
  std::string out =
      "| Task | Switched off | Success (full → off) | Median time (s, full → off) | Δ time | p (time) | Median "
      "actions (full → off) | Δ actions | p (actions) |\n|---|---|--:|--:|--:|--:|--:|--:|--:|\n";
  for (const std::string& task : taskTypes()) {
    const GroupSummary* f = findGroup(groups, task, full);
    if (!f) continue;
    for (const SuiteVariant& v : suite.variants) {
      const GroupSummary* g = findGroup(groups, task, v.name);
      if (!g) {
        out += fmt::format("| {} | {} | same configuration as {} on this task, not run | | | | | | |\n", task,
                           v.ingredient, full);
        continue;
      }
      const RankTest time = mannWhitneyU(f->success_times_s, g->success_times_s);
      const RankTest actions = mannWhitneyU(f->success_actions, g->success_actions);
      out += fmt::format("| {} | {} | {} / {} → {} / {} | {} → {} | {} | {} | {} → {} | {} | {} |\n", task, v.ingredient,
                         f->successes, f->trials, g->successes, g->trials, number(f->time_s.median),
                         number(g->time_s.median), signedNumber(g->time_s.median - f->time_s.median), pValue(time.p),
                         number(f->actions.median), number(g->actions.median),
                         signedNumber(g->actions.median - f->actions.median), pValue(actions.p));
    }
  }
  return out + fmt::format(
                   "\nEvery row against {} on the same scenes and seeds; Δ is the variant's median minus the full "
                   "configuration's, over the successful trials; p from a two-sided Mann–Whitney U test.\n\n",
                   full);
}

}  // namespace

std::string markdownReport(const std::vector<GroupSummary>& groups) {
  std::string out;
  for (size_t i = 0; i < groups.size();) {
    const std::string suite = groups[i].suite;
    double wall = 0, cpu = 0;
    const std::string table = paperTableOf(suite);
    const bool known = std::find(suiteNames().begin(), suiteNames().end(), suite) != suiteNames().end();
    const std::string title = known ? findSuite(suite).title : "";
    out += fmt::format("### Suite {}{}\n\n", suite, title.empty() ? "" : ": " + title);
    out += "| Task | Planner | Scene | Budget (s) | Success | Time (s) | Median time (s) | Num. actions | Median actions |";
    if (!table.empty()) out += " Paper success | Paper time (s) | Paper num. actions |";
    out += "\n|---|---|---|--:|--:|--:|--:|--:|--:|";
    if (!table.empty()) out += "--:|--:|--:|";
    out += "\n";
    std::vector<const GroupSummary*> members;
    for (; i < groups.size() && groups[i].suite == suite; ++i) {
      const GroupSummary& g = groups[i];
      members.push_back(&g);
      wall += g.wall_s, cpu += g.cpu_s;
      out += fmt::format("| {} | {} | {} | {} | {} | {} {} | {} | {} {} | {} |", g.task, g.planner, g.scene, budget(g),
                         successCell(g), meanStd(g.time_s.mean, g.time_s.std), interval(g.time_mean_ci),
                         withInterval(g.time_s.median, g.time_median_ci), meanStd(g.actions.mean, g.actions.std),
                         interval(g.actions_mean_ci), withInterval(g.actions.median, g.actions_median_ci));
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
    out += "\nSuccess: k / n with its Wilson 95 % interval. Time and Num. actions: mean ± standard deviation "
           "(population) over the successful trials, then the bootstrap 95 % interval of the mean; medians over the "
           "successful trials with their bootstrap 95 % interval (percentile, 2000 resamples, seeded per row); `--`: "
           "no successful trial.";
    if (!table.empty())
      out += fmt::format(" Paper: Ren et al., ICRA 2023, Table {} (dhRRT and kdRRF only).", table);
    if (suite == "quick")
      out += " The quick suite uses far smaller scenes and budgets than the paper: its figures are not comparable.";
    if (wall > 0) {
      const double share = 100 * cpu / wall;
      out += fmt::format(" Planning time is wall time; each trial's thread got {:.0f} % of a core on average", share);
      out += share < 90 ? " (the machine was oversubscribed: times are inflated)." : ".";
    }
    out += "\n\n" + provenance(members) + "\n\n";
    out += rankTests(members);
    out += executionTable(members);
    out += motionTable(members);
    out += modelGapTable(members);
    out += perceptionTable(members);
    if (known && !findSuite(suite).variants.empty()) out += ablationTable(findSuite(suite), members);
  }
  return out;
}

std::string phaseReport(const std::vector<GroupSummary>& groups) {
  std::string out;
  for (size_t i = 0; i < groups.size();) {
    const std::string suite = groups[i].suite;
    out += fmt::format("### Planning time by phase, suite {}\n\n", suite);
    out += "| Task | Planner | Transit | IK | Rollouts | Nearest | Rest | Planning, all trials (s) | Rollouts (µs each) "
           "| Frozen objects a rollout | Redone |\n"
           "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
    for (; i < groups.size() && groups[i].suite == suite; ++i) {
      const GroupSummary& g = groups[i];
      const PhaseTimes& p = g.phases;
      const auto share = [&p](double v) { return p.total_s > 0 ? fmt::format("{:.1f} %", 100 * v / p.total_s) : "--"; };
      const RolloutTally& r = g.rollouts;
      const auto per = [&r](double v, const char* format) {
        return r.rollouts > 0 ? fmt::format(fmt::runtime(format), v / static_cast<double>(r.rollouts)) : "--";
      };
      out += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {:.1f} | {} ({}) | {} | {} |\n", g.task, g.planner,
                         share(p.transit_s), share(p.ik_s), share(p.rollout_s), share(p.nearest_s), share(p.rest_s()),
                         p.total_s, r.rollouts, per(1e6 * p.rollout_s, "{:.0f}"),
                         per(static_cast<double>(r.frozen_objects), "{:.1f}"),
                         per(100.0 * static_cast<double>(r.freeze_redos), "{:.2f} %"));
    }
    out += "\nShares of the planners' own wall time (ForestPlanner::plan), summed over every trial; lines written "
           "before phases were recorded count as zero. Rollouts: Gamma's calls, the rollout phase's time per call, "
           "the objects the active set froze in an average call, and the share of calls redone because a frozen "
           "object was reached.\n\n";
  }
  return out;
}

std::string csvReport(const std::vector<GroupSummary>& groups) {
  std::string out =
      "suite,task,planner,scene,trials,successes,errors,success_rate,budget_min_s,budget_max_s,time_mean_s,"
      "time_std_s,time_median_s,actions_mean,actions_std,actions_median,paper_table,paper_successes,paper_trials,"
      "paper_time_mean_s,paper_time_std_s,paper_actions_mean,paper_actions_std,success_ci_lo,success_ci_hi,"
      "time_mean_ci_lo_s,time_mean_ci_hi_s,time_median_ci_lo_s,time_median_ci_hi_s,actions_mean_ci_lo,"
      "actions_mean_ci_hi,actions_median_ci_lo,actions_median_ci_hi,refused_controls,max_transit_displacement_m\n";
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
    out.pop_back();  // the row goes on with the intervals and the execution figures
    const auto ends = [](const Interval& i, int digits) { return number(i.lo, digits) + "," + number(i.hi, digits); };
    out += fmt::format(",{},{},{},{},{},{},{}\n", ends(g.success_ci, 4), ends(g.time_mean_ci, 3),
                       ends(g.time_median_ci, 3), ends(g.actions_mean_ci, 3), ends(g.actions_median_ci, 3),
                       g.refused_controls, number(g.max_transit_displacement_m, 4));
  }
  return out;
}

}  // namespace kdrrf::bench
