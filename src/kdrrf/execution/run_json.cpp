#include "kdrrf/execution/run_json.h"

#include <cmath>

#include "kdrrf/version.h"

namespace kdrrf {

using nlohmann::json;

json toJson(const State& q) {
  json objects = json::array();
  for (int i = 0; i < q.numObjects(); ++i) {
    const Pose2 p = q.object(i);
    objects.push_back({p.x, p.y, p.yaw});
  }
  return {{"robot", q.robot()}, {"objects", objects}};
}

json toJson(const PhaseTimes& p) {
  return {{"transit", p.transit_s}, {"ik", p.ik_s},   {"rollout", p.rollout_s},
          {"nearest", p.nearest_s}, {"rest", p.rest_s()}, {"total", p.total_s}};
}

json toJson(const RolloutTally& r) {
  return {{"count", r.rollouts}, {"frozen_objects", r.frozen_objects}, {"freeze_redos", r.freeze_redos}};
}

json toJson(const PerceptionStats& s) {
  return {{"observations", s.observations},
          {"sightings", s.sightings},
          {"detected", s.detected},
          {"detection_rate", s.detectionRate()},
          {"occluded", s.occluded},
          {"occlusion_rate", s.occlusionRate()},
          {"missed", s.sightings - s.detected},
          {"missed_occluded", s.missed_occluded},
          {"error_mm", {{"median", s.error_mm_median}, {"p90", s.error_mm_p90}}},
          {"error_deg", {{"median", s.error_deg_median}, {"p90", s.error_deg_p90}}},
          {"observe_ms", {{"median", s.observe_ms_median}, {"max", s.observe_ms_max}}}};
}

json toJson(const PerceptionRun& p) {
  json frames = json::array();
  for (const PerceptionFrame& f : p.frames) {
    json detected = json::array(), stale = json::array(), occluded = json::array(), observed = json::array(),
         truth = json::array(), margin = json::array(), predicted = json::array();
    for (size_t i = 0; i < f.objects.size(); ++i) {
      const ObjectSighting& s = f.objects[i];
      detected.push_back(s.detected);
      if (s.stale) stale.push_back(i);
      if (s.predicted) predicted.push_back(i);
      if (s.occluded) occluded.push_back(i);
      observed.push_back({s.observed.x, s.observed.y, s.observed.yaw});
      truth.push_back({s.truth.x, s.truth.y, s.truth.yaw});
      margin.push_back(s.margin);
    }
    frames.push_back({{"cycle", f.cycle},
                      {"t", f.time},
                      {"robot", f.robot},
                      {"detected", detected},
                      {"stale", stale},
                      {"predicted", predicted},
                      {"occluded", occluded},
                      {"observed", observed},
                      {"true", truth},
                      {"margin", margin},
                      {"render_ms", f.render_ms},
                      {"detect_ms", f.detect_ms}});
  }
  const CameraSpec& c = p.camera;
  return {{"mode", p.mode},
          {"camera",
           {{"position", c.position}, {"look_at", c.look_at}, {"fovy", c.fovy_deg}, {"width", c.width},
            {"height", c.height}, {"focal_px", c.focalPx()}}},
          {"stats", toJson(summarize(p.frames))},
          {"object_sizes", p.object_sizes},
          {"observations", frames}};
}

json toJson(const CycleRecord& c) {
  json controls = json::array();
  for (const Twist2& v : c.controls) controls.push_back({v.vx, v.vy, v.omega});
  json stats = {{"forest_size", c.stats.forest_size},
                {"tree_sizes", c.stats.tree_sizes},
                {"expansions", c.stats.expansions},
                {"failed_expansions", c.stats.failed_expansions},
                {"rollouts", c.stats.rollouts},
                {"frozen_objects", c.stats.frozen_objects},
                {"freeze_redos", c.stats.freeze_redos},
                {"root_attempts", c.stats.root_attempts},
                {"roots_rejected_ik", c.stats.roots_rejected_ik},
                {"roots_rejected_collision", c.stats.roots_rejected_collision},
                {"roots_rejected_path", c.stats.roots_rejected_path},
                {"transits_unexecutable", c.stats.transits_unexecutable},
                {"root_respawns", c.stats.root_respawns},
                {"heuristic_best", c.stats.heuristic_best},
                {"forest_bytes", c.stats.forest_bytes},
                {"max_contacts", c.stats.max_contacts},
                {"max_constraint_rows", c.stats.max_constraint_rows},
                {"timed_out", c.stats.timed_out},
                {"phases_s", toJson(c.stats.phases)}};
  json out = {{"cycle", c.cycle},
              {"planning_time_s", c.planning_time_s},
              {"planned", c.planned},
              {"reason", c.reason},
              {"tree", c.tree},
              {"num_controls", c.num_controls},
              {"executed_controls", c.executed_controls},
              {"refused", c.aborted},
              {"transit", c.transit},
              {"heuristic_start", c.stats.heuristic_start},
              {"heuristic_predicted", c.heuristic_predicted},
              {"heuristic_observed", c.heuristic_observed},
              {"controls", controls},
              {"control_duration", c.control_duration},
              {"transit_path", c.transit_path},
              {"root_robot", c.root_robot ? json(*c.root_robot) : json(nullptr)},
              {"progress_per_action", c.progressPerAction()},
              {"reflex", c.reflex},
              {"model_gap", c.gap ? json{{"object_mm", c.gap->object_mm},
                                         {"object", c.gap->object},
                                         {"yaw_rad", c.gap->yaw_rad},
                                         {"tool_mm", c.gap->tool_mm},
                                         {"tool_yaw_rad", c.gap->tool_yaw_rad}}
                                  : json(nullptr)},
              {"forest", stats}};
  // An arm move (look-again, return, leave-contact) that found no path: why the arm stayed.
  if (!c.transit && !c.transit_stopped.empty()) out["no_path"] = c.transit_stopped;
  if (c.transit) {
    const ExecutionReport& t = c.transit_report;
    out["transit_motion"] = {{"duration_s", t.duration_s},
                             {"tool_path_m", t.tool_path_m},
                             {"tool_straight_m", t.tool_straight_m},
                             {"lift_m", c.transit_lift_m},
                             {"max_displacement_m", t.max_displacement_m},
                             {"robot_object_contact_steps", t.robot_object_contacts},
                             {"stopped", c.transit_stopped}};
    if (!t.displacing_steps.empty()) {
      json steps = json::array();
      for (const ExecutionReport::ContactStep& k : t.displacing_steps) {
        json contacts = json::array();
        for (const ObjectContact& o : k.contacts)
          contacts.push_back({{"with", o.with},
                              {"depth_mm", 1000 * o.depth_m},
                              {"normal_n", o.normal_force_n},
                              {"friction_n", o.friction_force_n},
                              {"normal", o.normal}});
        steps.push_back({{"t_s", k.t_s},
                         {"tool_speed_mps", k.tool_speed_mps},
                         {"tool_velocity_mps", k.tool_velocity_mps},
                         {"object_speed_mps", k.object_speed_mps},
                         {"contacts", contacts}});
      }
      out["transit_motion"]["displaced_object"] = t.displaced_object;
      out["transit_motion"]["displacing_steps"] = steps;
    }
  }
  if (!c.stats.node_xy.empty()) {
    out["forest_snapshot"] = {{"node_xy", c.stats.node_xy},
                              {"parent", c.stats.node_parent},
                              {"tree", c.stats.node_tree},
                              {"chosen_branch", c.stats.chosen_branch}};
  }
  return out;
}

json toJson(const RunResult& r) {
  json cycles = json::array();
  for (const CycleRecord& c : r.cycles) cycles.push_back(toJson(c));
  json frames = json::array();
  for (const TrajectoryFrame& f : r.trajectory) {
    json objects = json::array();
    for (const Pose2& p : f.objects) objects.push_back({p.x, p.y, p.yaw});
    json frame = {{"t", f.time},
                  {"phase", toString(f.phase)},
                  {"cycle", f.cycle},
                  {"action", f.action},
                  {"robot", f.robot},
                  {"tcp", {f.tcp[0], f.tcp[1], f.tcp[2], f.tcp[3]}},
                  {"objects", objects}};
    if (!f.objects_3d.empty()) frame["objects_3d"] = f.objects_3d;
    frames.push_back(std::move(frame));
  }
  json out = {{"format", "kdrrf-run/1"},
              {"kdrrf_version", kVersion},
          {"success", r.success},
          {"outcome", toString(r.outcome)},
          {"message", r.message},
          {"planner", r.planner},
          {"task", r.task},
          {"scene", r.scene},
          {"scene_yaml", r.scene_yaml},
          {"seed", r.seed},
          {"params", r.params},
          {"smooth", r.smooth},
          {"budget_s", r.budget_s},
          {"success_true", r.success_true ? json(*r.success_true) : json(nullptr)},
          {"planning_time_s", r.planning_time_s},
          {"longest_poll_gap_s", r.longest_poll_gap_s},
          {"executor_wall_s", r.executor_wall_s},
          {"execution_time_s", r.execution_time_s},
          {"num_actions", r.num_actions},
          {"num_transit_motions", r.num_transit_motions},
          {"num_refused_controls", r.num_refused_controls},
          {"executor", r.executor},
          {"reflex_stops", r.reflex_stops},
          {"num_cycles", r.cycles.size()},
          {"ee_path_length_m", {{"transit", r.transit_path_length_m}, {"rearrange", r.rearrange_path_length_m}}},
          {"transit_joint_length_rad", r.transit_joint_length_rad},
          {"max_transit_displacement_m", r.max_transit_displacement_m},
          {"transit_tolerance_m", std::isfinite(r.transit_tolerance_m) ? json(r.transit_tolerance_m) : json(nullptr)},
          {"num_transits_over_tolerance", r.num_transits_over_tolerance},
          {"execution_time_split_s", {{"transit", r.transit_time_s}, {"rearrange", r.rearrange_time_s}}},
          {"transit_straight_m", r.transit_straight_m},
          {"transit_lift_total_m", r.transit_lift_total_m},
          {"transit_path_ratio", r.transitPathRatio()},
          {"phases_s", toJson(r.phases)},
          {"rollouts", toJson(r.rollouts)},
          {"heuristic_start", r.heuristic_start},
          {"heuristic_final", r.heuristic_final},
          {"object_travel_m", r.object_travel_m},
          {"least_object_travel_m", std::isfinite(r.least_object_travel_m) ? json(r.least_object_travel_m) : json(nullptr)},
          {"final_state", toJson(r.final_state)},
          {"cycles", cycles},
          {"trajectory", frames}};
  if (!r.param_sources.empty()) out["param_sources"] = r.param_sources;
  if (r.perception) out["perception"] = toJson(*r.perception);
  return out;
}

}  // namespace kdrrf
