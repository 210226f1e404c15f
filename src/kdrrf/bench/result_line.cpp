#include "kdrrf/bench/result_line.h"

#include <cmath>
#include <limits>
#include <set>

#include <fmt/format.h>

#include "kdrrf/bench/host_info.h"
#include "kdrrf/bench/version.h"
#include "kdrrf/execution/run_json.h"

namespace kdrrf::bench {

using nlohmann::json;

namespace {

// The fields every line has, whatever the outcome.
json lineHead(const Trial& trial, const TrialCost& cost, const Provenance& where) {
  return {{"format", kLineFormat},
          {"key", trial.key()},
          {"config", trial.fingerprint()},
          {"suite", trial.suite},
          {"task", trial.task},
          {"planner", trial.planner},
          {"variant", trial.variant},
          {"trial", trial.index},
          {"scene_seed", trial.scene_seed},
          {"planner_seed", trial.plannerSeed()},
          {"executor_seed", trial.executorSeed()},
          {"scene", toJson(trial.scene)},
          {"budget_s", trial.budget_s},
          {"params", trial.params.toJson()},
          {"perturbation", toJson(trial.perturbation)},
          {"executor", toString(trial.executor)},
          {"smooth", trial.smooth},
          {"wall_time_s", cost.wall_time_s},
          {"cpu_time_s", cost.cpu_time_s},
          {"host", where.host},
          {"cpu", where.cpu},
          {"jobs", where.jobs},
          {"threads", where.threads},
          {"finished_at", utcTimestamp()},
          {"kdrrf_version", kVersion},
          {"kdrrf_commit", gitCommit()}};
}

}  // namespace

json resultLine(const Trial& trial, const Scene& scene, const RunResult& run, const TrialCost& cost,
                const Provenance& where) {
  json line = lineHead(trial, cost, where);
  line["scene_name"] = run.scene;
  line["scene_objects"] = scene.objects.size();
  // Classes matter to the sorting tasks only; elsewhere every object is in class 0.
  std::set<int> classes;
  for (const ObjectSpec& o : scene.objects) classes.insert(o.class_id);
  line["scene_classes"] = trial.task.rfind("sorting", 0) == 0 ? classes.size() : 0;
  line["success"] = run.success;
  line["success_true"] = run.success_true ? json(*run.success_true) : json(nullptr);
  line["outcome"] = toString(run.outcome);
  line["message"] = run.message;
  line["planning_time_s"] = run.planning_time_s;
  line["execution_time_s"] = run.execution_time_s;
  line["num_actions"] = run.num_actions;
  line["num_transit_motions"] = run.num_transit_motions;
  line["num_refused_controls"] = run.num_refused_controls;
  line["reflex_stops"] = run.reflex_stops;
  // The model gap of each executed rearranging segment, in cycle order.
  json gap_object = json::array(), gap_yaw = json::array(), gap_tool = json::array();
  for (const CycleRecord& c : run.cycles)
    if (c.gap) gap_object.push_back(c.gap->object_mm), gap_yaw.push_back(c.gap->yaw_rad), gap_tool.push_back(c.gap->tool_mm);
  line["model_gap"] = {{"object_mm", gap_object}, {"yaw_rad", gap_yaw}, {"tool_mm", gap_tool}};
  line["max_transit_displacement_m"] = run.max_transit_displacement_m;
  line["num_transits_over_tolerance"] = run.num_transits_over_tolerance;
  line["transit_time_s"] = run.transit_time_s;
  line["transit_straight_m"] = run.transit_straight_m;
  line["transit_lift_total_m"] = run.transit_lift_total_m;
  line["phases_s"] = toJson(run.phases);
  line["rollouts"] = toJson(run.rollouts);
  // --perception camera: the run's perception figures (docs/benchmark.md).
  if (run.perception) {
    line["perception"] = toJson(summarize(run.perception->frames));
    line["perception_mode"] = run.perception->mode;
  }
  line["num_cycles"] = run.cycles.size();
  line["ee_path_length_m"] = {{"transit", run.transit_path_length_m}, {"rearrange", run.rearrange_path_length_m}};
  line["transit_joint_length_rad"] = run.transit_joint_length_rad;
  line["heuristic_start"] = run.heuristic_start;
  line["heuristic_final"] = run.heuristic_final;
  line["object_travel_m"] = run.object_travel_m;
  line["least_object_travel_m"] = std::isfinite(run.least_object_travel_m) ? json(run.least_object_travel_m) : json(nullptr);
  return line;
}

json errorLine(const Trial& trial, const std::string& message, const TrialCost& cost, const Provenance& where) {
  json line = lineHead(trial, cost, where);
  line["scene_name"] = "";
  line["scene_objects"] = 0;
  line["scene_classes"] = 0;
  line["success"] = false;
  line["outcome"] = kErrorOutcome;
  line["message"] = message;
  line["planning_time_s"] = 0.0;
  line["execution_time_s"] = 0.0;
  line["num_actions"] = 0;
  line["num_transit_motions"] = 0;
  line["num_refused_controls"] = 0;
  line["max_transit_displacement_m"] = nullptr;
  line["num_transits_over_tolerance"] = 0;
  line["transit_time_s"] = 0.0;
  line["transit_straight_m"] = 0.0;
  line["transit_lift_total_m"] = 0.0;
  line["phases_s"] = toJson(PhaseTimes{});
  line["rollouts"] = toJson(RolloutTally{});
  line["num_cycles"] = 0;
  line["ee_path_length_m"] = {{"transit", 0.0}, {"rearrange", 0.0}};
  line["transit_joint_length_rad"] = 0.0;
  line["heuristic_start"] = nullptr;
  line["heuristic_final"] = nullptr;
  line["object_travel_m"] = nullptr;
  line["least_object_travel_m"] = nullptr;
  return line;
}

namespace {

const json& field(const json& j, const char* name) {
  if (!j.is_object()) throw RecordError("a results line is not a JSON object");
  const auto it = j.find(name);
  if (it == j.end()) throw RecordError(fmt::format("missing field '{}'", name));
  return *it;
}

std::string text(const json& j, const char* name) {
  const json& v = field(j, name);
  if (!v.is_string()) throw RecordError(fmt::format("field '{}' is not a string", name));
  return v.get<std::string>();
}

double number(const json& j, const char* name) {
  const json& v = field(j, name);
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();  // not measured (an error line)
  if (!v.is_number()) throw RecordError(fmt::format("field '{}' is not a number", name));
  return v.get<double>();
}

template <typename Int>
Int integer(const json& j, const char* name) {
  const json& v = field(j, name);
  if (!v.is_number_integer()) throw RecordError(fmt::format("field '{}' is not an integer", name));
  return v.get<Int>();
}

// A line of another format would be misread field by field: refuse it first.
void checkFormat(const json& line) {
  const std::string format = text(line, "format");
  if (format != kLineFormat)
    throw RecordError(fmt::format("format '{}' is not '{}'", format, kLineFormat));
}

// Which trial the line is of, and its outcome and message.
void parseIdentity(const json& line, TrialRecord& r) {
  r.key = text(line, "key");
  r.config = text(line, "config");
  r.suite = text(line, "suite");
  r.task = text(line, "task");
  r.planner = text(line, "planner");
  r.variant = line.contains("variant") ? text(line, "variant") : "";
  r.outcome = text(line, "outcome");
  r.message = text(line, "message");
  r.trial = integer<int>(line, "trial");
  r.scene_seed = integer<std::uint64_t>(line, "scene_seed");
}

// Whether the trial reached its goal, as observed and on the true state.
void parseSuccess(const json& line, TrialRecord& r) {
  const json& success = field(line, "success");
  if (!success.is_boolean()) throw RecordError("field 'success' is not true/false");
  r.success = success.get<bool>();
  // The goal on the true state, where the executor knew it; lines without it count the observed.
  r.success_true = r.success;
  if (line.contains("success_true") && line["success_true"].is_boolean())
    r.success_true = line["success_true"].get<bool>();
}

// The budget, the times the trial took and its counts of actions, motions and cycles.
void parseTimesAndCounts(const json& line, TrialRecord& r) {
  r.budget_s = number(line, "budget_s");
  r.planning_time_s = number(line, "planning_time_s");
  r.execution_time_s = number(line, "execution_time_s");
  r.wall_time_s = number(line, "wall_time_s");
  r.cpu_time_s = line.contains("cpu_time_s") ? number(line, "cpu_time_s") : std::numeric_limits<double>::quiet_NaN();
  r.num_actions = integer<int>(line, "num_actions");
  r.num_transit_motions = integer<int>(line, "num_transit_motions");
  r.num_cycles = integer<int>(line, "num_cycles");
  r.num_refused_controls = line.contains("num_refused_controls") ? integer<int>(line, "num_refused_controls") : 0;
}

// Which executor ran the plan, and how often its collision reflex stopped a motion.
void parseExecutor(const json& line, TrialRecord& r) {
  r.executor = line.contains("executor") ? text(line, "executor") : "simple";
  if (r.executor != "simple" && r.executor != "full")
    throw RecordError("field 'executor' is \"" + r.executor + "\", expected \"simple\" or \"full\"");
  r.reflex_stops = line.contains("reflex_stops") ? integer<int>(line, "reflex_stops") : 0;
  if (line.contains("smooth")) {
    if (!line["smooth"].is_boolean()) throw RecordError("field 'smooth' is not true/false");
    r.smooth = line["smooth"].get<bool>();
  }
}

// The model gap of each executed rearranging segment: three arrays of numbers.
void parseModelGap(const json& line, TrialRecord& r) {
  const json& g = field(line, "model_gap");
  const auto values = [&g](const char* name) {
    const json& a = field(g, name);
    if (!a.is_array()) throw RecordError(fmt::format("field 'model_gap.{}' is not an array", name));
    std::vector<double> out;
    for (const json& v : a) {
      if (!v.is_number()) throw RecordError(fmt::format("field 'model_gap.{}' holds a non-number", name));
      out.push_back(v.get<double>());
    }
    return out;
  };
  r.gap_object_mm = values("object_mm"), r.gap_yaw_rad = values("yaw_rad"), r.gap_tool_mm = values("tool_mm");
}

// The camera perception's counts and figures, and the perception mode, checked for consistency.
void parsePerception(const json& line, TrialRecord& r) {
  const json& p = field(line, "perception");
  if (!p.is_object()) throw RecordError("field 'perception' is not an object");
  const auto count = [&p](const char* name) {
    const json& v = field(p, name);
    if (!v.is_number_integer() || v.get<long long>() < 0)
      throw RecordError(fmt::format("field 'perception.{}' is not a count", name));
    return v.get<int>();
  };
  const auto figure = [&p](const char* group, const char* name) {
    const json& g = field(p, group);
    if (!g.is_object() || !g.contains(name) || !g[name].is_number())
      throw RecordError(fmt::format("field 'perception.{}.{}' is missing or not a number", group, name));
    return g[name].get<double>();
  };
  PerceptionStats st;
  st.observations = count("observations"), st.sightings = count("sightings"), st.detected = count("detected");
  st.occluded = count("occluded"), st.missed_occluded = count("missed_occluded");
  if (st.detected > st.sightings || st.occluded > st.sightings)
    throw RecordError("field 'perception': more detections or occlusions than sightings");
  st.error_mm_median = figure("error_mm", "median"), st.error_mm_p90 = figure("error_mm", "p90");
  st.error_deg_median = figure("error_deg", "median"), st.error_deg_p90 = figure("error_deg", "p90");
  st.observe_ms_median = figure("observe_ms", "median"), st.observe_ms_max = figure("observe_ms", "max");
  r.perception = st;
  r.perception_mode = line.contains("perception_mode") ? text(line, "perception_mode") : "camera";
  if (r.perception_mode.rfind("camera", 0) != 0)
    throw RecordError(fmt::format("field 'perception_mode': expected a camera mode, got '{}'", r.perception_mode));
}

// A number that lines written before it was recorded lack: NaN there.
double optionalNumber(const json& line, const char* name) {
  return line.contains(name) ? number(line, name) : std::numeric_limits<double>::quiet_NaN();
}

// The transits' displacement of objects, their time, and the straight lines and lifts that bound them.
void parseTransitFigures(const json& line, TrialRecord& r) {
  r.max_transit_displacement_m = line.contains("max_transit_displacement_m")
                                     ? number(line, "max_transit_displacement_m")
                                     : std::numeric_limits<double>::quiet_NaN();
  r.num_transits_over_tolerance =
      line.contains("num_transits_over_tolerance") ? integer<int>(line, "num_transits_over_tolerance") : 0;
  r.transit_time_s = optionalNumber(line, "transit_time_s");
  r.transit_straight_m = optionalNumber(line, "transit_straight_m");
  r.transit_lift_total_m = optionalNumber(line, "transit_lift_total_m");
}

// The generated scene's numbers of objects and classes (0 where unknown).
void parseSceneSize(const json& line, TrialRecord& r) {
  r.scene_objects = line.contains("scene_objects") ? integer<int>(line, "scene_objects") : 0;
  r.scene_classes = line.contains("scene_classes") ? integer<int>(line, "scene_classes") : 0;
}

// The tool's and the objects' paths, and the heuristic at the start and the end of the run.
void parsePathFigures(const json& line, TrialRecord& r) {
  const json& ee = field(line, "ee_path_length_m");
  r.transit_path_m = number(ee, "transit");
  r.rearrange_path_m = number(ee, "rearrange");
  r.transit_joint_rad = number(line, "transit_joint_length_rad");
  r.heuristic_start = number(line, "heuristic_start");
  r.heuristic_final = number(line, "heuristic_final");
  r.object_travel_m = optionalNumber(line, "object_travel_m");
  r.least_object_travel_m = optionalNumber(line, "least_object_travel_m");
}

// The scene's physics options that make a row of their own; their defaults where absent.
void parseScenePhysics(TrialRecord& r) {
  if (r.scene.is_object() && r.scene.contains("friction_cone")) {
    const json& cone = r.scene["friction_cone"];
    const auto parsed = cone.is_string() ? parseFrictionCone(cone.get<std::string>()) : std::nullopt;
    if (!parsed)
      throw RecordError("field 'scene.friction_cone' is " + cone.dump() + ", expected \"pyramidal\" or \"elliptic\"");
    r.physics.friction_cone = *parsed;
  }
  if (r.scene.is_object() && r.scene.contains("robot_friction")) {
    const json& mu = r.scene["robot_friction"];
    if (!mu.is_number() || !(mu.get<double>() >= 0))
      throw RecordError("field 'scene.robot_friction' is " + mu.dump() + ", expected a friction coefficient >= 0");
    r.physics.robot_friction = mu.get<double>();
  }
}

// What the trial was run with: the planner's parameters, the scene and the perturbation.
void parseSettings(const json& line, TrialRecord& r) {
  r.params = field(line, "params");
  r.scene = field(line, "scene");
  parseScenePhysics(r);
  r.perturbation = field(line, "perturbation");
}

// Where and when the trial ran.
void parseHostAndDate(const json& line, TrialRecord& r) {
  r.host = text(line, "host");
  r.cpu = text(line, "cpu");
  r.finished_at = text(line, "finished_at");
}

// The planning time by phase.
void parsePhases(const json& line, TrialRecord& r) {
  const json& p = field(line, "phases_s");
  r.phases.transit_s = number(p, "transit");
  r.phases.ik_s = number(p, "ik");
  r.phases.rollout_s = number(p, "rollout");
  r.phases.nearest_s = number(p, "nearest");
  r.phases.total_s = number(p, "total");
}

// Gamma's rollouts in the trial's planning (absent in lines written before they were recorded).
void parseRollouts(const json& line, TrialRecord& r) {
  const json& p = field(line, "rollouts");
  r.rollouts.rollouts = integer<long>(p, "count");
  r.rollouts.frozen_objects = integer<long>(p, "frozen_objects");
  r.rollouts.freeze_redos = integer<long>(p, "freeze_redos");
}

// The code version that ran the trial, and the parallel jobs and threads it ran with.
void parseVersionAndConcurrency(const json& line, TrialRecord& r) {
  r.version = line.contains("kdrrf_version") ? text(line, "kdrrf_version") : "";
  if (line.contains("kdrrf_commit")) r.version += " (" + text(line, "kdrrf_commit") + ")";
  r.jobs = line.contains("jobs") ? integer<int>(line, "jobs") : 1;
  r.threads = line.contains("threads") ? integer<int>(line, "threads") : 1;
}

}  // namespace

TrialRecord parseRecord(const json& line) {
  TrialRecord r;
  checkFormat(line);
  parseIdentity(line, r);
  parseSuccess(line, r);
  parseTimesAndCounts(line, r);
  parseExecutor(line, r);
  if (line.contains("model_gap")) parseModelGap(line, r);
  if (line.contains("perception")) parsePerception(line, r);
  parseTransitFigures(line, r);
  parseSceneSize(line, r);
  parsePathFigures(line, r);
  parseSettings(line, r);
  parseHostAndDate(line, r);
  if (line.contains("phases_s")) parsePhases(line, r);
  if (line.contains("rollouts")) parseRollouts(line, r);
  parseVersionAndConcurrency(line, r);
  return r;
}

}  // namespace kdrrf::bench
