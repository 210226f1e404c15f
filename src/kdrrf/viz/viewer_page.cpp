#include "kdrrf/viz/viewer_page.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>

#include "kdrrf/tasks/task_registry.h"
#include "kdrrf/viz/base64.h"
#include "kdrrf/viz/camera_picture.h"
#include "kdrrf/viz/viewer_bundle.h"
#include "kdrrf/world/world.h"

namespace kdrrf::viz {
namespace {

using nlohmann::json;

// Numbers are written rounded to what a picture can show: 10 µm and 10 µrad for the trajectory,
// 0.1 mm for forest nodes, 1 µm for the model's geometry. That keeps pages of long runs small.
constexpr double kStateStep = 1e-5;
constexpr double kForestStep = 1e-4;
constexpr double kModelStep = 1e-6;

// NaN and infinities stay as they are (nlohmann writes them as null).
double rounded(double v, double step) { return std::isfinite(v) ? std::round(v / step) * step : v; }

template <typename Range>
json roundedArray(const Range& values, double step) {
  json out = json::array();
  for (const auto v : values) out.push_back(rounded(static_cast<double>(v), step));
  return out;
}

json modelVector(const mjtNum* v, int n) { return roundedArray(std::vector<mjtNum>(v, v + n), kModelStep); }

const char* geomTypeName(int type) {
  switch (type) {
    case mjGEOM_PLANE: return "plane";
    case mjGEOM_HFIELD: return "hfield";
    case mjGEOM_SPHERE: return "sphere";
    case mjGEOM_CAPSULE: return "capsule";
    case mjGEOM_ELLIPSOID: return "ellipsoid";
    case mjGEOM_CYLINDER: return "cylinder";
    case mjGEOM_BOX: return "box";
    case mjGEOM_MESH: return "mesh";
    default: return "other";
  }
}

// The arm from the compiled model: every body under (and including) "robot_base", parents before
// children as MuJoCo orders them, with its offset in its parent (pos, quat as w x y z), its hinge
// (axis and anchor in the body frame, the joint's index in a frame's robot angles, its reference
// angle) and its geoms (type, MuJoCo's size, pose in the body, colour). The script composes, per
// body, parent x T(pos, quat) x R(axis, q - ref) about the anchor: what mj_kinematics computes.
json robotData(const World& world) {
  const mjModel* m = world.model();
  const int base = mj_name2id(m, mjOBJ_BODY, "robot_base");
  if (base < 0) throw std::logic_error("the scene model has no body \"robot_base\"");
  std::vector<int> local(m->nbody, -1);  // model body id -> index in the list written
  json bodies = json::array();
  for (int b = base; b < m->nbody; ++b) {
    if (b != base && (m->body_parentid[b] < 0 || local[m->body_parentid[b]] < 0)) continue;
    local[b] = static_cast<int>(bodies.size());
    const char* name = mj_id2name(m, mjOBJ_BODY, b);
    json body = {{"name", name ? name : fmt::format("body{}", b)},
                 {"parent", b == base ? -1 : local[m->body_parentid[b]]},
                 {"pos", modelVector(m->body_pos + 3 * b, 3)},
                 {"quat", modelVector(m->body_quat + 4 * b, 4)},
                 {"joint", -1}};
    for (int k = 0; k < m->body_jntnum[b]; ++k) {
      const int jnt = m->body_jntadr[b] + k;
      if (m->jnt_type[jnt] != mjJNT_HINGE) continue;
      for (int j = 0; j < panda::kDof; ++j) {
        if (world.robotQpos(j) != m->jnt_qposadr[jnt]) continue;
        body["joint"] = j;
        body["axis"] = modelVector(m->jnt_axis + 3 * jnt, 3);
        body["anchor"] = modelVector(m->jnt_pos + 3 * jnt, 3);
        body["ref"] = m->qpos0[m->jnt_qposadr[jnt]];
      }
    }
    bodies.push_back(std::move(body));
  }
  json geoms = json::array();
  for (int g = 0; g < m->ngeom; ++g) {
    const int b = m->geom_bodyid[g];
    if (local[b] < 0) continue;
    geoms.push_back({{"body", local[b]},
                     {"type", geomTypeName(m->geom_type[g])},
                     {"size", modelVector(m->geom_size + 3 * g, 3)},
                     {"pos", modelVector(m->geom_pos + 3 * g, 3)},
                     {"quat", modelVector(m->geom_quat + 4 * g, 4)},
                     {"rgba", roundedArray(std::vector<float>(m->geom_rgba + 4 * g, m->geom_rgba + 4 * g + 4), 1e-3)}});
  }
  json out = {{"bodies", bodies}, {"geoms", geoms}};
  const int tcp = world.tcpSite();
  if (tcp >= 0 && local[m->site_bodyid[tcp]] >= 0)
    out["tcp"] = {{"body", local[m->site_bodyid[tcp]]}, {"pos", modelVector(m->site_pos + 3 * tcp, 3)}};
  return out;
}

// The table, the arm's base, obstacles, objects and goals, as the scene gives them.
void sceneData(const RunFile& run, json& out) {
  const Scene& s = run.scene;
  out["table"] = {{"center", {s.table.center_x, s.table.center_y}}, {"size", {s.table.size_x, s.table.size_y}}};
  out["robot_base"] = {s.robot.base.x, s.robot.base.y, s.robot.base.yaw};
  json obstacles = json::array();
  for (const ObstacleSpec& o : s.obstacles)
    obstacles.push_back({{"id", o.id}, {"size", {o.size_x, o.size_y, o.size_z}}, {"pose", {o.pose.x, o.pose.y, o.pose.yaw}}});
  out["obstacles"] = obstacles;
  json objects = json::array();
  for (const ObjectSpec& o : s.objects)
    objects.push_back({{"id", o.id}, {"size", {o.size_x, o.size_y, o.size_z}}, {"class", o.class_id}, {"target", o.target}});
  out["objects"] = objects;
  json regions = json::array();
  for (const GoalRegion& g : s.goal_regions)
    regions.push_back({{"class", g.class_id}, {"center", {g.center_x, g.center_y}}, {"size", {g.size_x, g.size_y}}});
  out["goal_regions"] = regions;
  // The relocating goal, with the task's default radius when the scene leaves it out.
  out["goal_circle"] = nullptr;
  if (s.task.type == "relocating") {
    try {
      const std::map<std::string, double> p = resolveTaskParams(s.task);
      out["goal_circle"] = {{"center", {p.at("goal_x"), p.at("goal_y")}}, {"radius", p.at("goal_radius")}};
    } catch (const std::invalid_argument& e) {
      throw RunFileError(fmt::format("{}: field 'scene_yaml': {}", run.source, e.what()));
    }
  }
}

// Frames column by column (one array per field, the robot angles, tool poses and object poses
// flattened frame after frame): a fraction of the size of an array of frame objects.
json framesData(const RunFile& run) {
  json t = json::array(), phase = json::array(), cycle = json::array(), action = json::array();
  json robot = json::array(), tcp = json::array(), objects = json::array();
  for (const RunFrame& f : run.trajectory) {
    t.push_back(rounded(f.time, kStateStep));
    phase.push_back(static_cast<int>(f.phase));
    cycle.push_back(f.cycle);
    action.push_back(f.action);
    for (double q : f.robot) robot.push_back(rounded(q, kStateStep));
    for (double v : f.tcp) tcp.push_back(rounded(v, kStateStep));
    for (const Pose2& p : f.objects) {
      objects.push_back(rounded(p.x, kStateStep));
      objects.push_back(rounded(p.y, kStateStep));
      objects.push_back(rounded(p.yaw, kStateStep));
    }
  }
  return {{"num_joints", panda::kDof}, {"t", t},         {"phase", phase},          {"cycle", cycle},
          {"action", action},          {"robot", robot}, {"tcp", tcp},              {"objects", objects},
          {"heuristic", frameHeuristics(run)}};
}

json cyclesData(const RunFile& run) {
  json cycles = json::array();
  for (const RunCycle& c : run.cycles) {
    json out = {{"cycle", c.cycle},
                {"planned", c.planned},
                {"reason", c.reason},
                {"tree", c.tree},
                {"num_controls", c.num_controls},
                {"transit", c.transit},
                {"heuristic_start", c.heuristic_start},
                {"heuristic_observed", c.heuristic_observed},
                {"forest", nullptr}};
    if (c.forest) {
      json xy = json::array();
      for (const Eigen::Vector2d& p : c.forest->node_xy) {
        xy.push_back(rounded(p.x(), kForestStep));
        xy.push_back(rounded(p.y(), kForestStep));
      }
      out["forest"] = {{"xy", xy}, {"parent", c.forest->parent}, {"tree", c.forest->tree}, {"chosen", c.forest->chosen_branch}};
    }
    cycles.push_back(std::move(out));
  }
  return cycles;
}

// The camera's pictures, one per observation in time order: {"width", "height", "views": [{"cycle",
// "t", "detected", "of", "png" (base64)}]}.
json cameraData(const RunFile& run, const ViewerOptions& options) {
  if (!run.perception)
    throw RunFileError(run.source + ": --camera: the run was not perceived by camera (no 'perception' block; plan it "
                                    "with --perception camera)");
  if (options.camera_width < 16) throw std::invalid_argument(fmt::format("--camera-width {}: at least 16 px", options.camera_width));
  const double scale = std::min(1.0, static_cast<double>(options.camera_width) / run.perception->camera.width);
  json views = json::array();
  int width = 0, height = 0;
  for (const RunObservation& o : run.perception->observations) {
    const CameraPicture picture = renderCameraPicture(run, o.cycle, scale);
    width = picture.width, height = picture.height;
    int detected = 0;
    for (const bool d : o.detected) detected += d ? 1 : 0;
    views.push_back({{"cycle", o.cycle},
                     {"t", rounded(o.time, kStateStep)},
                     {"detected", detected},
                     {"of", o.detected.size()},
                     {"png", base64Encode(picture.png)}});
  }
  return {{"width", width}, {"height", height}, {"views", views}};
}

// Text for an HTML element or attribute.
std::string escapeHtml(std::string_view s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

std::vector<double> frameHeuristics(const RunFile& run) {
  std::map<int, const RunCycle*> by_number;
  for (const RunCycle& c : run.cycles) by_number[c.cycle] = &c;
  const std::vector<RunFrame>& frames = run.trajectory;
  std::vector<double> h(frames.size(), run.heuristic_start);
  for (size_t k = 0; k < frames.size(); ++k) {
    const auto it = by_number.find(frames[k].cycle);
    if (it == by_number.end()) continue;
    const RunCycle& c = *it->second;
    const bool last_of_cycle = k + 1 == frames.size() || frames[k + 1].cycle != frames[k].cycle;
    const bool executed_here = c.planned && frames[k].phase != RunFrame::Phase::Start;
    h[k] = last_of_cycle && executed_here ? c.heuristic_observed : c.heuristic_start;
  }
  return h;
}

json viewerData(const RunFile& run, const ViewerOptions& options) {
  const World world(run.scene);
  json out = {{"format", "kdrrf-viewer/1"},
              {"run",
               {{"source", run.source},
                {"scene", run.scene_name.empty() ? run.scene.name : run.scene_name},
                {"planner", run.planner},
                {"task", run.task.empty() ? run.scene.task.type : run.task},
                {"seed", std::to_string(run.seed)},  // a string: JavaScript numbers hold 53 bits
                {"success", run.success},
                {"outcome", run.outcome},
                {"num_actions", run.num_actions},
                {"num_transit_motions", run.num_transit_motions},
                {"num_cycles", run.cycles.size()},
                {"budget_s", run.budget_s},
                {"planning_time_s", run.planning_time_s},
                {"execution_time_s", run.execution_time_s},
                {"heuristic_start", run.heuristic_start},
                {"heuristic_final", run.heuristic_final}}},
              {"phases", {"start", "transit", "rearrange"}}};
  sceneData(run, out);
  out["robot"] = robotData(world);
  out["frames"] = framesData(run);
  out["cycles"] = cyclesData(run);
  out["camera"] = options.camera ? cameraData(run, options) : json(nullptr);
  return out;
}

std::string viewerPage(const RunFile& run, const ViewerOptions& options) {
  // In a <script> element the text ends at the first "</script": JSON has '<' only inside strings,
  // where \u003c reads the same.
  std::string data;
  for (const char c : viewerData(run, options).dump()) {
    if (c == '<') {
      data += "\\u003c";
    } else {
      data += c;
    }
  }
  const std::string title = escapeHtml((run.scene_name.empty() ? run.scene.name : run.scene_name) + " \u2014 kdrrf replay");
  std::string page;
  page += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  page += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  page += "<link rel=\"icon\" href=\"data:,\">\n";  // no favicon request
  page += fmt::format("<title>{}</title>\n</head>\n<body>\n", title);
  page += "<noscript>This replay needs JavaScript and WebGL.</noscript>\n";
  page += "<script type=\"application/json\" id=\"kdrrf-data\">" + data + "</script>\n";
  page += "<script>";
  page += viewerBundle();
  page += "</script>\n</body>\n</html>\n";
  return page;
}

}  // namespace kdrrf::viz
