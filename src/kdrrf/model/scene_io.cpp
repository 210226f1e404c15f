#include "kdrrf/model/scene_io.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>
#include <vector>

#include <fmt/format.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include "kdrrf/model/atomic_file.h"
#include "kdrrf/model/scene_validation.h"

namespace kdrrf {
namespace {

std::string errorMessage(const std::string& source, int line, const std::string& field, const std::string& reason) {
  std::string message = source;
  if (line > 0) message += fmt::format(":{}", line);
  message += ": ";
  if (!field.empty()) message += field + ": ";
  return message + reason;
}

// ---------------------------------------------------------------------------------------------
// Reading

// A YAML node and where it sits: its field path in the format ("objects[3].pose") and the 1-based
// line to report. A field's line is its key's, because yaml-cpp marks an empty value on the line
// after its key.
struct Located {
  YAML::Node node;
  std::string path;
  int line = 0;
};

using Entries = std::map<std::string, Located, std::less<>>;

std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

// How a node looks, for "expected a number, got ..." messages.
std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Sequence: return fmt::format("a list of {}", n.size());
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Scalar:
      return n.Tag() == "?" ? fmt::format("'{}'", n.Scalar()) : fmt::format("the string \"{}\"", n.Scalar());
    default: return "nothing";
  }
}

// YAML's spellings of infinity and not-a-number, which std::from_chars does not know.
std::optional<double> yamlSpecialFloat(std::string_view s) {
  for (std::string_view inf : {".inf", ".Inf", ".INF"}) {
    if (s == inf || (s.size() == inf.size() + 1 && s[0] == '+' && s.substr(1) == inf)) return HUGE_VAL;
    if (s.size() == inf.size() + 1 && s[0] == '-' && s.substr(1) == inf) return -HUGE_VAL;
  }
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return std::nan("");
  return std::nullopt;
}

// The line of a field path, or of the nearest enclosing field that has one, else `root_line`.
int lineOfField(const std::map<std::string, int>& lines, int root_line, std::string path) {
  while (!path.empty()) {
    if (const auto it = lines.find(path); it != lines.end()) return it->second;
    const size_t cut = path.find_last_of(".[");
    path.resize(cut == std::string::npos ? 0 : cut);
  }
  return root_line;
}

// Reads one YAML document into a Scene, throwing SceneError at the first value of the wrong shape,
// and remembers the line of every field it reads, so that the checks that run on the finished
// Scene (findSceneProblem) can point at the line too.
class SceneReader {
 public:
  explicit SceneReader(std::string source) : source_(std::move(source)) {}

  Scene read(const YAML::Node& document);

  // Hands the lines read so far to `out` (what parseScene's SceneLines keeps).
  void moveLines(std::map<std::string, int>& out, int& root_line) {
    out = std::move(lines_);
    root_line = root_line_;
  }

  // The line of a field path, or of the nearest enclosing field the file spells out (an omitted
  // optional field takes its default and has no line of its own).
  int lineOf(std::string path) const { return lineOfField(lines_, root_line_, std::move(path)); }

 private:
  [[noreturn]] void fail(const Located& at, const std::string& reason) const {
    throw SceneError(source_, at.line, at.path, reason);
  }

  Located locate(const YAML::Node& node, std::string path, int line) {
    lines_[path] = line;
    return {node, std::move(path), line};
  }

  // The entries of a map, checked for duplicate keys and, unless `known` is empty (any key
  // allowed), for keys the format does not define there.
  Entries entries(const Located& map, std::initializer_list<std::string_view> known) {
    if (!map.node.IsMap()) fail(map, "expected a map, got " + describe(map.node));
    Entries result;
    for (const auto& entry : map.node) {
      const YAML::Node& key = entry.first;
      const int line = key.Mark().line + 1;
      if (!key.IsScalar()) fail({key, map.path, line}, "expected a key name, got " + describe(key));
      const std::string path = join(map.path, key.Scalar());
      if (known.size() > 0 && std::find(known.begin(), known.end(), key.Scalar()) == known.end()) {
        std::string allowed;
        for (std::string_view k : known) allowed += (allowed.empty() ? "" : ", ") + std::string(k);
        fail({key, path, line}, fmt::format("unknown key (allowed here: {})", allowed));
      }
      if (result.contains(key.Scalar())) fail({key, path, line}, "duplicate key");
      result.emplace(key.Scalar(), locate(entry.second, path, line));
    }
    return result;
  }

  static std::optional<Located> get(const Entries& fields, std::string_view key) {
    const auto it = fields.find(key);
    if (it == fields.end()) return std::nullopt;
    return it->second;
  }

  Located require(const Located& map, const Entries& fields, std::string_view key) const {
    if (auto found = get(fields, key)) return *found;
    fail({map.node, join(map.path, std::string(key)), map.line}, "missing required field");
  }

  std::vector<Located> list(const Located& at) {
    if (!at.node.IsSequence()) fail(at, "expected a list (write [] for none), got " + describe(at.node));
    std::vector<Located> items;
    for (const YAML::Node& item : at.node) {
      const int line = item.Mark().is_null() ? at.line : item.Mark().line + 1;
      items.push_back(locate(item, fmt::format("{}[{}]", at.path, items.size()), line));
    }
    return items;
  }

  // Numbers must be plain scalars: a quoted "0.2" is a string, and the format says so.
  double number(const Located& at) const {
    const YAML::Node& n = at.node;
    if (!n.IsScalar() || n.Tag() != "?") fail(at, "expected a number, got " + describe(n));
    const std::string& s = n.Scalar();
    if (const auto special = yamlSpecialFloat(s)) return *special;
    std::string_view digits = s;
    if (digits.starts_with('+')) digits.remove_prefix(1);  // from_chars takes no leading '+'
    double v = 0;
    const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
    if (error == std::errc::result_out_of_range) fail(at, fmt::format("'{}' is out of the range of a double", s));
    if (error != std::errc() || end != digits.data() + digits.size() || digits.empty())
      fail(at, "expected a number, got " + describe(n));
    return v;
  }

  int integer(const Located& at) const {
    const YAML::Node& n = at.node;
    if (!n.IsScalar() || n.Tag() != "?") fail(at, "expected a whole number, got " + describe(n));
    const std::string& s = n.Scalar();
    int v = 0;
    const auto [end, error] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (error != std::errc() || end != s.data() + s.size()) fail(at, "expected a whole number, got " + describe(n));
    return v;
  }

  // YAML 1.2's booleans only: yaml-cpp would also take yes/no/on/off, which YAML 1.2 reads as strings.
  bool boolean(const Located& at) const {
    const YAML::Node& n = at.node;
    if (n.IsScalar() && n.Tag() == "?") {
      const std::string& s = n.Scalar();
      if (s == "true" || s == "True" || s == "TRUE") return true;
      if (s == "false" || s == "False" || s == "FALSE") return false;
    }
    fail(at, "expected true or false, got " + describe(n));
  }

  std::string text(const Located& at) const {
    if (!at.node.IsScalar()) fail(at, "expected a string, got " + describe(at.node));
    return at.node.Scalar();
  }

  // A list of exactly N numbers; `shape` names them for the message, e.g. "[x, y, yaw]".
  template <size_t N>
  std::array<double, N> numbers(const Located& at, std::string_view shape) {
    if (!at.node.IsSequence() || at.node.size() != N)
      fail(at, fmt::format("expected a list of {} numbers {}, got {}", N, shape, describe(at.node)));
    std::array<double, N> values;
    const std::vector<Located> items = list(at);
    for (size_t k = 0; k < N; ++k) values[k] = number(items[k]);
    return values;
  }

  Pose2 pose(const Located& at) {
    const auto [x, y, yaw] = numbers<3>(at, "[x, y, yaw]");
    return {x, y, yaw};
  }

  TableSpec table(const Located& at);
  RobotSpec robot(const Located& at);
  PhysicsSpec physics(const Located& at);
  ObjectSpec object(const Located& at);
  ObstacleSpec obstacle(const Located& at);
  GoalRegion goalRegion(const Located& at);
  TaskSpec task(const Located& at);
  CameraSpec camera(const Located& at);

  std::string source_;
  int root_line_ = 1;
  std::map<std::string, int> lines_;
};

Scene SceneReader::read(const YAML::Node& document) {
  root_line_ = std::max(1, document.Mark().line + 1);
  const Located root{document, "", root_line_};
  if (!document.IsMap())
    fail(root, "expected a map of scene keys (name, table, robot, objects, task, ...), got " + describe(document));
  const Entries top = entries(root, {"name", "table", "robot", "physics", "objects", "obstacles", "goal_regions", "task", "camera"});

  Scene s;
  s.name = text(require(root, top, "name"));
  s.table = table(require(root, top, "table"));
  s.robot = robot(require(root, top, "robot"));
  if (const auto p = get(top, "physics")) s.physics = physics(*p);
  for (const Located& item : list(require(root, top, "objects"))) s.objects.push_back(object(item));
  if (const auto obstacles = get(top, "obstacles"))
    for (const Located& item : list(*obstacles)) s.obstacles.push_back(obstacle(item));
  if (const auto regions = get(top, "goal_regions"))
    for (const Located& item : list(*regions)) s.goal_regions.push_back(goalRegion(item));
  s.task = task(require(root, top, "task"));
  if (const auto c = get(top, "camera")) s.camera = camera(*c);
  return s;
}

TableSpec SceneReader::table(const Located& at) {
  const Entries f = entries(at, {"center", "size"});
  TableSpec t;
  const auto [cx, cy] = numbers<2>(require(at, f, "center"), "[x, y]");
  const auto [sx, sy] = numbers<2>(require(at, f, "size"), "[sx, sy]");
  t.center_x = cx, t.center_y = cy, t.size_x = sx, t.size_y = sy;
  return t;
}

RobotSpec SceneReader::robot(const Located& at) {
  const Entries f = entries(at, {"base", "initial_joints", "start_tool", "push_height"});
  RobotSpec r;
  r.base = pose(require(at, f, "base"));
  if (const auto q = get(f, "initial_joints")) r.initial_joints = numbers<panda::kDof>(*q, "(joint angles, rad)");
  if (const auto t = get(f, "start_tool")) r.start_tool = pose(*t);
  if (const auto h = get(f, "push_height")) r.push_height = number(*h);
  return r;
}

PhysicsSpec SceneReader::physics(const Located& at) {
  const Entries f = entries(at, {"timestep", "contact_friction", "robot_friction", "friction_cone"});
  PhysicsSpec p;
  if (const auto v = get(f, "timestep")) p.timestep = number(*v);
  if (const auto v = get(f, "contact_friction")) p.contact_friction = number(*v);
  if (const auto v = get(f, "robot_friction")) p.robot_friction = number(*v);
  if (const auto v = get(f, "friction_cone")) {
    const std::string name = text(*v);
    const auto cone = parseFrictionCone(name);
    if (!cone) fail(*v, fmt::format("'{}' is not a friction cone (expected pyramidal or elliptic)", name));
    p.friction_cone = *cone;
  }
  return p;
}

ObjectSpec SceneReader::object(const Located& at) {
  const Entries f = entries(at, {"id", "pose", "size", "mass", "friction", "class", "target"});
  ObjectSpec o;
  o.id = text(require(at, f, "id"));
  o.pose = pose(require(at, f, "pose"));
  if (const auto v = get(f, "size")) {
    const auto [sx, sy, sz] = numbers<3>(*v, "[sx, sy, sz]");
    o.size_x = sx, o.size_y = sy, o.size_z = sz;
  }
  if (const auto v = get(f, "mass")) o.mass = number(*v);
  if (const auto v = get(f, "friction")) o.friction = number(*v);
  if (const auto v = get(f, "class")) o.class_id = integer(*v);
  if (const auto v = get(f, "target")) o.target = boolean(*v);
  return o;
}

ObstacleSpec SceneReader::obstacle(const Located& at) {
  const Entries f = entries(at, {"id", "pose", "size"});
  ObstacleSpec o;
  o.id = text(require(at, f, "id"));
  o.pose = pose(require(at, f, "pose"));
  const auto [sx, sy, sz] = numbers<3>(require(at, f, "size"), "[sx, sy, sz]");
  o.size_x = sx, o.size_y = sy, o.size_z = sz;
  return o;
}

GoalRegion SceneReader::goalRegion(const Located& at) {
  const Entries f = entries(at, {"class", "center", "size"});
  GoalRegion g;
  g.class_id = integer(require(at, f, "class"));
  const auto [cx, cy] = numbers<2>(require(at, f, "center"), "[x, y]");
  const auto [sx, sy] = numbers<2>(require(at, f, "size"), "[sx, sy]");
  g.center_x = cx, g.center_y = cy, g.size_x = sx, g.size_y = sy;
  return g;
}

// Every key but `type` is a numeric parameter; which ones a task needs is the tasks layer's business.
TaskSpec SceneReader::task(const Located& at) {
  const Entries f = entries(at, {});
  TaskSpec t;
  t.type = text(require(at, f, "type"));
  for (const auto& [key, value] : f) {
    if (key == "type") continue;
    // One way to name the target keeps files unambiguous: the object's own flag.
    if (key == "target") fail(value, "the target is marked on its object ('target: true' under objects), not here");
    t.params[key] = number(value);
  }
  return t;
}

// position and look_at are required (a camera somewhere else than the default is the point of the
// block); fovy or fy (px), not both; width and height have the defaults of CameraSpec.
CameraSpec SceneReader::camera(const Located& at) {
  const Entries f = entries(at, {"position", "look_at", "fovy", "fy", "width", "height"});
  CameraSpec c;
  c.position = numbers<3>(require(at, f, "position"), "[x, y, z]");
  c.look_at = numbers<3>(require(at, f, "look_at"), "[x, y, z]");
  if (const auto v = get(f, "width")) c.width = integer(*v);
  if (const auto v = get(f, "height")) c.height = integer(*v);
  const auto fovy = get(f, "fovy"), fy = get(f, "fy");
  if (fovy && fy) fail(*fy, "give fovy or fy, not both");
  if (fovy) c.fovy_deg = number(*fovy);
  if (fy) {
    const double focal = number(*fy);
    if (!std::isfinite(focal) || focal <= 0) fail(*fy, fmt::format("must be greater than 0, got {}", focal));
    if (c.height >= kMinCameraPixels) c.fovy_deg = fovyFromFocal(focal, c.height);
  }
  return c;
}

// ---------------------------------------------------------------------------------------------
// Writing

// The shortest decimal that reads back as the same double (fmt's "{}"), or YAML's spelling of a
// non-finite value.
std::string num(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  return fmt::format("{}", v);
}

std::string numList(std::initializer_list<double> values) {
  std::string out = "[";
  for (double v : values) out += (out.size() > 1 ? ", " : "") + num(v);
  return out + "]";
}

// Strings are always quoted, so that an id such as "null", "true" or "1e3" reads back as a string.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\x{:02x}", static_cast<unsigned char>(c));
      continue;
    }
    out += c;
  }
  return out + "\"";
}

bool isPlainKey(const std::string& key) {
  return !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

}  // namespace

SceneError::SceneError(std::string source, int line, std::string field, std::string reason, int error_number)
    : std::runtime_error(errorMessage(source, line, field, reason)),
      source_(std::move(source)),
      line_(line),
      field_(std::move(field)),
      reason_(std::move(reason)),
      error_number_(error_number) {}

namespace {

// Where each YAML document of a text starts, and its first node (the line a person would look at).
struct DocumentStarts : YAML::EventHandler {
  std::vector<YAML::Mark> starts, roots;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { node(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { node(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t, const std::string&) override { node(mark); }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    node(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    node(mark);
  }
  void OnMapEnd() override {}
  void node(const YAML::Mark& mark) {
    if (roots.size() < starts.size()) roots.push_back(mark);
  }
};

// A file holds one scene, so a second document is an error (YAML::Load would ignore it). Documents
// are counted here rather than with YAML::LoadAll: yaml-cpp 0.7 does not consume a ',' outside a
// flow collection and hands back the same empty document forever, so LoadAll never returned and
// its memory grew without bound (found by fuzz/fuzz_scene.cpp).
void requireOneDocument(const std::string& yaml_text, const std::string& source_name) {
  std::istringstream in(yaml_text);
  YAML::Parser parser(in);
  DocumentStarts documents;
  while (documents.starts.size() < 2 && parser.HandleNextDocument(documents)) {
  }
  if (documents.starts.size() < 2) return;
  const YAML::Mark& second = documents.starts[1];
  if (second.pos == documents.starts[0].pos) {
    const bool comma = second.pos >= 0 && static_cast<size_t>(second.pos) < yaml_text.size() &&
                       yaml_text[static_cast<size_t>(second.pos)] == ',';
    throw SceneError(source_name, second.line + 1, "",
                     comma ? "unexpected ',' (commas separate items only inside [...] or {...})"
                           : "the YAML parser cannot get past this point");
  }
  const YAML::Mark& at = documents.roots.size() > 1 ? documents.roots[1] : second;
  throw SceneError(source_name, at.line + 1, "", "a scene file holds one YAML document");
}

}  // namespace

int SceneLines::lineOf(std::string field) const { return lineOfField(lines_, root_line_, std::move(field)); }

Scene parseScene(const std::string& yaml_text, const std::string& source_name, SceneLines* lines) {
  SceneReader reader(source_name);
  Scene scene;
  try {
    requireOneDocument(yaml_text, source_name);
    scene = reader.read(YAML::Load(yaml_text));
  } catch (const YAML::Exception& e) {
    throw SceneError(source_name, e.mark.is_null() ? 0 : e.mark.line + 1, "", e.msg);
  }
  if (const auto problem = findSceneProblem(scene))
    throw SceneError(source_name, reader.lineOf(problem->field), problem->field, problem->reason);
  if (lines) {
    lines->source_ = source_name;
    reader.moveLines(lines->lines_, lines->root_line_);
  }
  return scene;
}

const char* toString(FrictionCone cone) { return cone == FrictionCone::Elliptic ? "elliptic" : "pyramidal"; }

std::optional<FrictionCone> parseFrictionCone(const std::string& text) {
  if (text == "pyramidal") return FrictionCone::Pyramidal;
  if (text == "elliptic") return FrictionCone::Elliptic;
  return std::nullopt;
}

// A failure to open with errno unset, or to read, is reported as EIO: always a nonzero errno, so
// that callers tell access errors from content errors.
std::string readSceneFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw SceneError(path, 0, "", "is a directory, not a scene file", EISDIR);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int error = errno;
    throw SceneError(path, 0, "", fmt::format("cannot open the file: {}", std::strerror(error)), error ? error : EIO);
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw SceneError(path, 0, "", "cannot read the file", EIO);
  return text.str();
}

Scene loadScene(const std::string& path, SceneLines* lines) { return parseScene(readSceneFile(path), path, lines); }

std::string sceneToYaml(const Scene& s) {
  std::string out = "# kdrrf scene; the format is described in docs/scene-format.md\n";
  out += fmt::format("name: {}\n", quoted(s.name));
  out += fmt::format("table: {{center: {}, size: {}}}\n", numList({s.table.center_x, s.table.center_y}),
                     numList({s.table.size_x, s.table.size_y}));

  out += "robot:\n";
  out += fmt::format("  base: {}\n", numList({s.robot.base.x, s.robot.base.y, s.robot.base.yaw}));
  if (const auto& q = s.robot.initial_joints)
    out += fmt::format("  initial_joints: {}\n", numList({(*q)[0], (*q)[1], (*q)[2], (*q)[3], (*q)[4], (*q)[5], (*q)[6]}));
  if (const auto& t = s.robot.start_tool) out += fmt::format("  start_tool: {}\n", numList({t->x, t->y, t->yaw}));
  out += fmt::format("  push_height: {}\n", num(s.robot.push_height));

  // The robot's friction and the cone only when not the default, so that the files written before
  // they existed are unchanged.
  const PhysicsSpec defaults;
  out += fmt::format("physics: {{timestep: {}, contact_friction: {}{}{}}}\n", num(s.physics.timestep),
                     num(s.physics.contact_friction),
                     s.physics.robot_friction == defaults.robot_friction
                         ? ""
                         : fmt::format(", robot_friction: {}", num(s.physics.robot_friction)),
                     s.physics.friction_cone == defaults.friction_cone
                         ? ""
                         : fmt::format(", friction_cone: {}", toString(s.physics.friction_cone)));

  out += s.objects.empty() ? "objects: []\n" : "objects:\n";
  for (const ObjectSpec& o : s.objects) {
    out += fmt::format("  - {{id: {}, pose: {}, size: {}, mass: {}, friction: {}, class: {}{}}}\n", quoted(o.id),
                       numList({o.pose.x, o.pose.y, o.pose.yaw}), numList({o.size_x, o.size_y, o.size_z}),
                       num(o.mass), num(o.friction), o.class_id, o.target ? ", target: true" : "");
  }
  out += s.obstacles.empty() ? "obstacles: []\n" : "obstacles:\n";
  for (const ObstacleSpec& o : s.obstacles) {
    out += fmt::format("  - {{id: {}, pose: {}, size: {}}}\n", quoted(o.id), numList({o.pose.x, o.pose.y, o.pose.yaw}),
                       numList({o.size_x, o.size_y, o.size_z}));
  }
  out += s.goal_regions.empty() ? "goal_regions: []\n" : "goal_regions:\n";
  for (const GoalRegion& g : s.goal_regions) {
    out += fmt::format("  - {{class: {}, center: {}, size: {}}}\n", g.class_id, numList({g.center_x, g.center_y}),
                       numList({g.size_x, g.size_y}));
  }

  out += "task:\n";
  out += fmt::format("  type: {}\n", quoted(s.task.type));
  for (const auto& [key, value] : s.task.params)
    out += fmt::format("  {}: {}\n", isPlainKey(key) ? key : quoted(key), num(value));
  // Only when the file had one: scenes without a camera keep their text (and run files theirs).
  if (const auto& c = s.camera) {
    out += "camera:\n";
    out += fmt::format("  position: {}\n", numList({c->position[0], c->position[1], c->position[2]}));
    out += fmt::format("  look_at: {}\n", numList({c->look_at[0], c->look_at[1], c->look_at[2]}));
    out += fmt::format("  fovy: {}\n  width: {}\n  height: {}\n", num(c->fovy_deg), c->width, c->height);
  }
  return out;
}

void saveScene(const Scene& scene, const std::string& path) {
  if (const auto problem = findSceneProblem(scene))
    throw SceneError(path, 0, problem->field, problem->reason + " (scene not saved)");
  writeFileAtomically(path, sceneToYaml(scene));
}

}  // namespace kdrrf
