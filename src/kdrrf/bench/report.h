// The benchmark's tables in the paper's layout (Table I / II): per task and planner the success
// rate k / n with its Wilson 95 % interval, planning time and number of rearranging actions as
// mean +- std and median over the successful trials, each with a seeded bootstrap 95 % interval,
// and the paper's figures beside ours. Then what the trials were (counts, seeds, budgets, machine,
// code version), a two-sided Mann-Whitney test of each planner pair the paper compares, the
// execution figures (refused controls, transit displacement), and for a suite with variants the
// ablation table: what switching each ingredient off changes.
#pragma once

#include <string>
#include <tuple>
#include <vector>

#include "kdrrf/bench/result_line.h"
#include "kdrrf/bench/statistics.h"

namespace kdrrf::bench {

struct GroupSummary {
  std::string suite, task, planner;  // planner: the row's label (a variant's name, else the planner's)
  std::string base_planner;          // the registered planner
  int trials = 0, successes = 0, errors = 0;
  Interval success_ci;               // Wilson 95 %
  Summary time_s, actions;           // over the successful trials
  Interval time_mean_ci, time_median_ci, actions_mean_ci, actions_median_ci;  // bootstrap 95 %
  std::vector<double> success_times_s, success_actions;                       // the samples themselves
  std::uint64_t seed_min = 0, seed_max = 0;
  int refused_controls = 0;            // summed over the trials
  int reflex_stops = 0;                // summed over the trials (full executor)
  // The model gap of every executed rearranging segment of every trial, pooled.
  std::vector<double> gap_object_mm, gap_yaw_rad, gap_tool_mm;
  double max_transit_displacement_m = 0;  // over the trials that recorded it (NaN: none did)
  double budget_min_s = 0, budget_max_s = 0;
  std::string scene;        // "sim, N = 36", "real, N = 6, L = 3", ...
  double wall_s = 0, cpu_s = 0;  // summed over the trials: their ratio shows an oversubscribed machine
  std::vector<std::string> machines, versions;  // distinct "cpu (host), J jobs" and code versions
  std::string first_finished, last_finished;
  PhaseTimes phases;  // summed over the trials
  RolloutTally rollouts;  // summed over the trials
  // The largest planning time past the budget among the trials the budget ended (NaN: none did).
  double max_overrun_s = 0;
  // Perception by camera, over the trials whose lines carry it: counts summed, and
  // each trial's own median and 90th percentile of the pose error and its observation cost.
  struct Perception {
    int trials = 0, observations = 0, sightings = 0, detected = 0, occluded = 0, missed_occluded = 0;
    int goals_seen = 0, goals_true = 0;  // trials that ended on a goal seen, and of them those true
    std::vector<double> error_mm_median, error_mm_p90, error_deg_median, error_deg_p90, observe_ms_median;
    double observe_ms_max = 0;
  } perception;
  // Where executed time and actions go, over the successful trials. The transit sums
  // come from lines that recorded them (motion_trials of them).
  struct Motion {
    int trials = 0;                  // successful trials that recorded the transit figures
    int transits = 0, over_tolerance = 0;
    double transit_path_m = 0, transit_bound_m = 0;  // tool path, and straight lines + 2 x lift
    double transit_time_s = 0, execution_time_s = 0;
    int cycles = 0, actions = 0;
    double progress = 0;             // heuristic decrease, summed
    // The objects' travel and the task's least travel (Task::leastObjectTravel), summed over the
    // successful trials that recorded them, with the actions of those trials.
    int travel_trials = 0, travel_actions = 0, least_travel_trials = 0;
    double object_travel_m = 0, least_travel_m = 0;
    Summary execution_s;             // executed (robot) time per successful trial
  } motion;
};

// The seed of a group's bootstrap resampler: a function of (suite, task, label) only, so that a
// report is the same every time it is made.
std::uint64_t bootstrapSeed(const std::string& suite, const std::string& task, const std::string& label);

// A trial's group and the group's place in a report: suite, task and row (the label), each in its
// registry's order (a suite's own planners and variants first), names breaking ties.
using GroupOrder = std::tuple<size_t, std::string, size_t, std::string, size_t, std::string>;
GroupOrder groupOrder(const TrialRecord& r);
// Where a trial ran: "cpu (host), J jobs x T threads".
std::string machineLabel(const TrialRecord& r);
// Appends `value` to `list` unless it is empty or there already.
void addDistinct(std::vector<std::string>& list, const std::string& value);
// A test's p-value as the tables give it: "< 0.001", "0.042", or "--" when undefined.
std::string pValue(double p);

// One group per (suite, task, planner), in suite, task registry and planner registry order.
std::vector<GroupSummary> summarizeGroups(const std::vector<TrialRecord>& records);

// Markdown: one table per suite, with a heading and a note on the statistics.
std::string markdownReport(const std::vector<GroupSummary>& groups);
// Markdown: per suite, task and planner, the share of planning time in each phase (transit
// queries, IK, rollouts, nearest neighbours, the rest) and the planning time they add up to.
std::string phaseReport(const std::vector<GroupSummary>& groups);
// CSV with a header row: plain numbers (empty when undefined), one row per group.
std::string csvReport(const std::vector<GroupSummary>& groups);

// "20.2 ± 18.9", or "--" when undefined.
std::string meanStd(double mean, double std);

}  // namespace kdrrf::bench
