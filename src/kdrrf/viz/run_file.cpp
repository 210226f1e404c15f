#include "kdrrf/viz/run_file.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "kdrrf/model/scene_io.h"

namespace kdrrf::viz {
namespace {

using nlohmann::json;

// "a string", "an array of 3", ...: what a JSON value is, for error messages.
std::string describe(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::string: return "a string";
    case json::value_t::array: return fmt::format("an array of {}", j.size());
    case json::value_t::object: return "an object";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "a number";
    default: return "an unreadable value";
  }
}

// A JSON value with its place in the file ("trajectory[3].tcp"): every accessor checks the type
// and throws a RunFileError naming the file and the place.
class Field {
 public:
  Field(const json& value, std::string path, const std::string& source)
      : value_(value), path_(std::move(path)), source_(source) {}

  [[noreturn]] void fail(const std::string& reason) const {
    throw RunFileError(fmt::format("{}: field '{}': {}", source_, path_, reason));
  }

  bool has(const char* key) const { return value_.is_object() && value_.contains(key); }
  bool isNull() const { return value_.is_null(); }

  Field operator[](const char* key) const {
    if (!value_.is_object()) fail("expected an object, got " + describe(value_));
    const std::string path = path_.empty() ? key : path_ + "." + key;
    const auto it = value_.find(key);
    if (it == value_.end()) throw RunFileError(fmt::format("{}: field '{}': missing", source_, path));
    return Field(*it, path, source_);
  }

  bool isObject() const { return value_.is_object(); }
  // An object's members as `name=value`, each value a number, a boolean or a string.
  std::vector<std::string> assignments() const {
    std::vector<std::string> out;
    for (const auto& [name, v] : value_.items()) {
      if (v.is_string()) out.push_back(name + "=" + v.get<std::string>());
      else if (v.is_number() || v.is_boolean()) out.push_back(name + "=" + v.dump());
      else (*this)[name.c_str()].fail("expected a number, a boolean or a string, got " + describe(v));
    }
    return out;
  }

  // The elements of an array field.
  std::vector<Field> elements() const {
    if (!value_.is_array()) fail("expected an array, got " + describe(value_));
    std::vector<Field> out;
    out.reserve(value_.size());
    for (size_t i = 0; i < value_.size(); ++i) out.emplace_back(value_[i], fmt::format("{}[{}]", path_, i), source_);
    return out;
  }

  double number() const {
    if (!value_.is_number()) fail("expected a number, got " + describe(value_));
    return value_.get<double>();
  }
  // A number, or null for a value that was not finite when written (nlohmann writes NaN as null).
  double numberOrNaN() const { return value_.is_null() ? std::numeric_limits<double>::quiet_NaN() : number(); }
  int integer() const {
    if (!value_.is_number_integer()) fail("expected an integer, got " + describe(value_));
    const auto v = value_.get<std::int64_t>();
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) fail("integer out of range");
    return static_cast<int>(v);
  }
  std::uint64_t unsignedInteger() const {
    if (!value_.is_number_unsigned()) fail("expected a non-negative integer, got " + describe(value_));
    return value_.get<std::uint64_t>();
  }
  bool boolean() const {
    if (!value_.is_boolean()) fail("expected true or false, got " + describe(value_));
    return value_.get<bool>();
  }
  std::string string() const {
    if (!value_.is_string()) fail("expected a string, got " + describe(value_));
    return value_.get<std::string>();
  }
  // An array of exactly n finite numbers.
  template <size_t N>
  std::array<double, N> numbers() const {
    const std::string expected = fmt::format("expected {} numbers", N);
    if (!value_.is_array()) fail(fmt::format("{}, got {}", expected, describe(value_)));
    if (value_.size() != N) fail(fmt::format("{}, got {}", expected, describe(value_)));
    std::array<double, N> out{};
    for (size_t i = 0; i < N; ++i) {
      if (!value_[i].is_number()) fail(fmt::format("{}, element {} is {}", expected, i, describe(value_[i])));
      out[i] = value_[i].get<double>();
      if (!std::isfinite(out[i])) fail(fmt::format("{}, element {} is not finite", expected, i));
    }
    return out;
  }
  std::vector<int> integers() const {
    std::vector<int> out;
    for (const Field& e : elements()) out.push_back(e.integer());
    return out;
  }
  Pose2 pose() const {
    const auto p = numbers<3>();
    return {p[0], p[1], p[2]};
  }
  // One pose per scene object.
  std::vector<Pose2> poses(size_t expected_count) const {
    const std::vector<Field> items = elements();
    if (items.size() != expected_count)
      fail(fmt::format("expected {} poses [x, y, yaw] (one per scene object), got {}", expected_count, items.size()));
    std::vector<Pose2> out;
    for (const Field& e : items) out.push_back(e.pose());
    return out;
  }

 private:
  const json& value_;
  std::string path_;
  const std::string& source_;
};

RunFrame::Phase readPhase(const Field& f) {
  const std::string s = f.string();
  if (s == "start") return RunFrame::Phase::Start;
  if (s == "transit") return RunFrame::Phase::Transit;
  if (s == "rearrange") return RunFrame::Phase::Rearrange;
  f.fail(fmt::format("expected \"start\", \"transit\" or \"rearrange\", got \"{}\"", s));
}

// The snapshot's arrays must agree: one parent and one tree per node, indices that name nodes.
ForestSnapshot readForest(const Field& f) {
  ForestSnapshot s;
  for (const Field& xy : f["node_xy"].elements()) {
    const auto p = xy.numbers<2>();
    s.node_xy.emplace_back(p[0], p[1]);
  }
  const int n = static_cast<int>(s.node_xy.size());
  const auto indices = [&](const char* key, int lo, int hi, bool one_per_node) {
    const Field field = f[key];
    std::vector<int> v = field.integers();
    if (one_per_node && static_cast<int>(v.size()) != n)
      field.fail(fmt::format("expected {} entries (one per node of node_xy), got {}", n, v.size()));
    for (size_t i = 0; i < v.size(); ++i)
      if (v[i] < lo || v[i] > hi)
        field.fail(fmt::format("element {} is {}, expected a value in [{}, {}]", i, v[i], lo, hi));
    return v;
  };
  s.parent = indices("parent", -1, n - 1, true);
  s.tree = indices("tree", 0, std::numeric_limits<int>::max(), true);
  s.chosen_branch = indices("chosen_branch", 0, n - 1, false);
  return s;
}

RunCycle readCycle(const Field& f) {
  RunCycle c;
  c.cycle = f["cycle"].integer();
  c.planning_time_s = f["planning_time_s"].number();
  c.planned = f["planned"].boolean();
  c.reason = f["reason"].string();
  c.tree = f["tree"].integer();
  c.num_controls = f["num_controls"].integer();
  c.transit = f["transit"].boolean();
  c.heuristic_start = f["heuristic_start"].numberOrNaN();
  c.heuristic_observed = f["heuristic_observed"].numberOrNaN();
  if (f.has("forest_snapshot")) c.forest = readForest(f["forest_snapshot"]);
  // What was executed (the pictures do without it): the count with the controls it counts.
  if (f.has("transit_path"))
    for (const Field& w : f["transit_path"].elements()) c.transit_path.push_back(w.numbers<panda::kDof>());
  if (f.has("controls"))
    for (const Field& u : f["controls"].elements()) c.controls.push_back(u.numbers<3>());
  c.has_execution = f.has("executed_controls");
  if (c.has_execution) {
    const Field executed = f["executed_controls"];
    c.executed_controls = executed.integer();
    if (c.executed_controls < 0 || c.executed_controls > static_cast<int>(c.controls.size()))
      executed.fail(fmt::format("expected 0 to {} (the cycle's controls), got {}", c.controls.size(), c.executed_controls));
  }
  if (f.has("control_duration")) {
    const Field d = f["control_duration"];
    c.control_duration = d.number();
    if (!(c.control_duration >= 0)) d.fail("expected a duration of 0 s or more");
  }
  if (f.has("root_robot") && !f["root_robot"].isNull()) c.root_robot = f["root_robot"].numbers<panda::kDof>();
  return c;
}

RunFrame readFrame(const Field& f, size_t num_objects) {
  RunFrame r;
  r.time = f["t"].number();
  r.phase = readPhase(f["phase"]);
  r.cycle = f["cycle"].integer();
  r.action = f["action"].integer();
  r.robot = f["robot"].numbers<panda::kDof>();
  r.tcp = f["tcp"].numbers<4>();
  r.objects = f["objects"].poses(num_objects);
  if (f.has("objects_3d")) {
    const Field full = f["objects_3d"];
    const std::vector<Field> items = full.elements();
    if (items.size() != num_objects)
      full.fail(fmt::format("expected {} poses [x, y, z, qw, qx, qy, qz] (one per scene object), got {}", num_objects,
                            items.size()));
    for (const Field& e : items) r.objects_3d.push_back(e.numbers<7>());
  }
  return r;
}

RunPerception readPerception(const Field& f, size_t num_objects) {
  RunPerception p;
  const Field camera = f["camera"];
  p.camera.position = camera["position"].numbers<3>();
  p.camera.look_at = camera["look_at"].numbers<3>();
  p.camera.fovy_deg = camera["fovy"].number();
  p.camera.width = camera["width"].integer();
  p.camera.height = camera["height"].integer();
  for (const auto& [field, v] : {std::pair{camera["width"], p.camera.width}, std::pair{camera["height"], p.camera.height}})
    if (v < kMinCameraPixels || v > kMaxCameraPixels)
      field.fail(fmt::format("expected {} to {} pixels, got {}", kMinCameraPixels, kMaxCameraPixels, v));
  if (!(p.camera.fovy_deg > 1 && p.camera.fovy_deg < 170)) camera["fovy"].fail("expected 1 to 170 degrees");
  const Field sizes = f["object_sizes"];
  for (const Field& s : sizes.elements()) {
    p.object_sizes.push_back(s.numbers<3>());
    for (double v : p.object_sizes.back())
      if (!(v > 0)) s.fail("expected positive sizes");
  }
  if (p.object_sizes.size() != num_objects)
    sizes.fail(fmt::format("expected {} sizes (one per scene object), got {}", num_objects, p.object_sizes.size()));
  for (const Field& o : f["observations"].elements()) {
    RunObservation r;
    r.cycle = o["cycle"].integer();
    r.time = o["t"].number();
    r.robot = o["robot"].numbers<panda::kDof>();
    const Field detected = o["detected"];
    for (const Field& d : detected.elements()) r.detected.push_back(d.boolean());
    if (r.detected.size() != num_objects)
      detected.fail(fmt::format("expected {} entries (one per scene object), got {}", num_objects, r.detected.size()));
    r.observed = o["observed"].poses(num_objects);
    r.truth = o["true"].poses(num_objects);
    p.observations.push_back(std::move(r));
  }
  return p;
}

// The scene comes first: the object count it gives is checked in every state of the file.
Scene readScene(const Field& f) {
  try {
    return parseScene(f.string(), "scene_yaml");
  } catch (const SceneError& e) {
    const std::string where = e.line() > 0 ? fmt::format("line {}: ", e.line()) : "";
    const std::string field = e.field().empty() ? "" : e.field() + ": ";
    f.fail(fmt::format("not a valid scene: {}{}{}", where, field, e.reason()));
  }
}

}  // namespace

RunFile parseRunFile(const std::string& json_text, const std::string& source_name) {
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::exception& e) {
    // parse_error, and out_of_range for a number beyond a double (1e999; found by fuzz_run_file).
    throw RunFileError(fmt::format("{}: not valid JSON: {}", source_name, e.what()));
  }
  const Field root(doc, "", source_name);
  if (!doc.is_object()) throw RunFileError(fmt::format("{}: expected a JSON object, got {}", source_name, describe(doc)));
  const Field format = root["format"];
  if (format.string() != "kdrrf-run/1")
    format.fail(fmt::format("expected \"kdrrf-run/1\", got \"{}\"", format.string()));

  RunFile r;
  r.source = source_name;
  r.scene = readScene(root["scene_yaml"]);
  const size_t n = r.scene.objects.size();
  r.success = root["success"].boolean();
  r.outcome = root["outcome"].string();
  r.planner = root["planner"].string();
  r.task = root["task"].string();
  r.scene_name = root["scene"].string();
  r.seed = root["seed"].unsignedInteger();
  r.budget_s = root["budget_s"].number();
  r.planning_time_s = root["planning_time_s"].number();
  r.execution_time_s = root["execution_time_s"].number();
  r.num_actions = root["num_actions"].integer();
  r.num_transit_motions = root["num_transit_motions"].integer();
  if (root.has("executor")) {
    const Field e = root["executor"];
    r.executor = e.string();
    if (r.executor != "simple" && r.executor != "full")
      e.fail(fmt::format("expected \"simple\" or \"full\", got \"{}\"", r.executor));
  }
  if (root.has("reflex_stops")) r.reflex_stops = root["reflex_stops"].integer();
  r.transit_path_m = root["ee_path_length_m"]["transit"].number();
  r.rearrange_path_m = root["ee_path_length_m"]["rearrange"].number();
  r.heuristic_start = root["heuristic_start"].numberOrNaN();
  r.heuristic_final = root["heuristic_final"].numberOrNaN();
  r.final_objects = root["final_state"]["objects"].poses(n);
  for (const Field& c : root["cycles"].elements()) r.cycles.push_back(readCycle(c));
  for (const Field& f : root["trajectory"].elements()) r.trajectory.push_back(readFrame(f, n));
  if (root.has("perception")) r.perception = readPerception(root["perception"], n);
  if (root.has("params")) {
    const Field params = root["params"];
    if (!params.isObject()) params.fail("expected an object of parameter values");
    r.params = params.assignments();
  }
  return r;
}

RunFile readRunFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RunFileError(path + ": cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw RunFileError(path + ": cannot read the file");
  return parseRunFile(text.str(), path);
}

}  // namespace kdrrf::viz
