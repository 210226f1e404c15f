// Pictures of runs (viz/): a small run file written by hand, rendered, and the files checked -
// they exist, decode at the size the layout gives, show the target and the table in their
// colours, draw transit dashed and class hulls tinted; broken run files name the broken field.
#include "kdrrf/viz/render_run.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cairo.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>

#include <fmt/format.h>
#include <regex>

#include <gtest/gtest.h>

#include "scratch_dir.h"
#include <nlohmann/json.hpp>

#include "kdrrf/model/scene_io.h"
#include "kdrrf/viz/palette.h"
#include "kdrrf/viz/run_file.h"
#include "kdrrf/viz/top_view.h"

namespace kdrrf::viz {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kWidth = 800;

ObjectSpec box(const std::string& id, double x, double y, double yaw = 0, int class_id = 0) {
  ObjectSpec o;
  o.id = id;
  o.pose = {x, y, yaw};
  o.class_id = class_id;
  return o;
}

// Three objects (the target in the middle), a wall, a relocating goal at the far left corner.
Scene relocatingScene() {
  Scene s;
  s.name = "viz-test";
  s.objects = {box("a", 0.40, 0.20, 0.3), box("t", 0.50, 0.05), box("b", 0.60, -0.20, -0.5)};
  s.objects[1].target = true;
  ObstacleSpec wall;
  wall.id = "wall";
  wall.pose = {0.80, -0.25, 0.0};
  wall.size_x = 0.03, wall.size_y = 0.2;
  s.obstacles = {wall};
  s.task.type = "relocating";
  s.task.params = {{"goal_x", 0.75}, {"goal_y", 0.25}, {"goal_radius", 0.08}};
  return s;
}

// Two classes of three boxes each, apart: the sorting goal already holds.
Scene sortingScene() {
  Scene s;
  s.name = "viz-sorting";
  s.objects = {box("a0", 0.40, 0.10), box("a1", 0.50, 0.10), box("a2", 0.45, 0.20),
               box("b0", 0.70, -0.20, 0, 1), box("b1", 0.80, -0.20, 0, 1), box("b2", 0.75, -0.10, 0, 1)};
  s.task.type = "sorting";
  return s;
}

json poses(const std::vector<Pose2>& p) {
  json out = json::array();
  for (const Pose2& q : p) out.push_back({q.x, q.y, q.yaw});
  return out;
}

json frame(double t, const char* phase, int cycle, int action, double x, double y, const std::vector<Pose2>& objects) {
  return {{"t", t},           {"phase", phase}, {"cycle", cycle}, {"action", action},
          {"robot", json::array({0, 0.3, 0, -2.2, 0, 2.5, 0.8})}, {"tcp", {x, y, 0.01, 0.0}},
          {"objects", poses(objects)}};
}

json cycle(int k, bool with_forest) {
  json c = {{"cycle", k},           {"planning_time_s", 0.8}, {"planned", true},          {"reason", "progress"},
            {"tree", 1},            {"num_controls", 2},      {"transit", true},          {"heuristic_start", 0.6},
            {"heuristic_predicted", 0.4}, {"heuristic_observed", 0.41}, {"controls", json::array()},
            {"transit_path", json::array()}, {"forest", json::object()}};
  if (with_forest) {
    // Tree 0 rooted at the tool, tree 1 rooted behind the target; the chosen branch 3 -> 4 -> 5.
    c["forest_snapshot"] = {{"node_xy", {{0.35, 0.0}, {0.38, -0.05}, {0.33, -0.1}, {0.45, 0.05}, {0.49, 0.1}, {0.53, 0.12}}},
                            {"parent", {-1, 0, 1, -1, 3, 4}},
                            {"tree", {0, 0, 0, 1, 1, 1}},
                            {"chosen_branch", {3, 4, 5}}};
  }
  return c;
}

// A run of `scene`: the tool goes from (0.35, 0) in transit behind the target, then pushes it 6 cm
// along +x in two controls. With `target_path` false no object is moved (for scenes without one).
json runJson(const Scene& scene, bool target_path = true) {
  std::vector<Pose2> start;
  for (const ObjectSpec& o : scene.objects) start.push_back(o.pose);
  std::vector<Pose2> mid = start, end = start;
  if (target_path) mid[1].x += 0.03, end[1].x += 0.06;
  const json trajectory = {frame(0, "start", 0, 0, 0.35, 0.0, start),    frame(0.2, "transit", 0, 0, 0.40, 0.02, start),
                           frame(0.4, "transit", 0, 0, 0.45, 0.05, start), frame(0.6, "rearrange", 0, 1, 0.48, 0.05, mid),
                           frame(0.8, "rearrange", 0, 2, 0.51, 0.05, end)};
  return {{"format", "kdrrf-run/1"},
          {"success", false},
          {"outcome", "budget"},
          {"message", ""},
          {"planner", "kdrrf"},
          {"task", scene.task.type},
          {"scene", scene.name},
          {"scene_yaml", sceneToYaml(scene)},
          {"seed", 7},
          {"params", json::object()},
          {"budget_s", 10.0},
          {"planning_time_s", 1.6},
          {"execution_time_s", 0.8},
          {"num_actions", 2},
          {"num_transit_motions", 1},
          {"num_cycles", 2},
          {"ee_path_length_m", {{"transit", 0.11}, {"rearrange", 0.06}}},
          {"transit_joint_length_rad", 0.3},
          {"heuristic_start", 0.6},
          {"heuristic_final", nullptr},
          {"final_state", {{"robot", json::array({0, 0.3, 0, -2.2, 0, 2.5, 0.8})}, {"objects", poses(end)}}},
          {"cycles", {cycle(0, true), cycle(1, false)}},
          {"trajectory", trajectory}};
}

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;

SurfacePtr loadPng(const std::string& path) {
  return SurfacePtr(cairo_image_surface_create_from_png(path.c_str()), cairo_surface_destroy);
}

// The colour of pixel (x, y) of an opaque ARGB32 image.
Rgba pixel(cairo_surface_t* s, const Eigen::Vector2d& p) {
  cairo_surface_flush(s);
  const int x = static_cast<int>(std::floor(p.x())), y = static_cast<int>(std::floor(p.y()));
  EXPECT_TRUE(x >= 0 && y >= 0 && x < cairo_image_surface_get_width(s) && y < cairo_image_surface_get_height(s));
  const unsigned char* row = cairo_image_surface_get_data(s) + y * cairo_image_surface_get_stride(s);
  const std::uint32_t argb = reinterpret_cast<const std::uint32_t*>(row)[x];
  return Rgba::hex(argb & 0xffffff, ((argb >> 24) & 0xff) / 255.0);
}

// Within 3/255 per channel.
::testing::AssertionResult near(const Rgba& got, const Rgba& want) {
  const double tol = 3.0 / 255;
  if (std::abs(got.r - want.r) <= tol && std::abs(got.g - want.g) <= tol && std::abs(got.b - want.b) <= tol)
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << fmt::format("got rgb({:.0f}, {:.0f}, {:.0f}), want rgb({:.0f}, {:.0f}, {:.0f})",
                                                      got.r * 255, got.g * 255, got.b * 255, want.r * 255,
                                                      want.g * 255, want.b * 255);
}

// `top` painted with alpha `a` over `under`.
Rgba over(const Rgba& top, double a, const Rgba& under) {
  return {a * top.r + (1 - a) * under.r, a * top.g + (1 - a) * under.g, a * top.b + (1 - a) * under.b, 1};
}

// A scratch directory per test (tests/scratch_dir.h).
class RenderFiles : public testing::ScratchDirTest {
 protected:
  std::string writeRun(const json& run, const std::string& name = "run.json") const {
    std::ofstream(path(name)) << run.dump(1);
    return path(name);
  }

  // The error renderRun gives for the run file, or "" when it renders.
  std::string renderError(const json& run) const {
    try {
      renderRun(writeRun(run), path("out"), {});
    } catch (const RunFileError& e) {
      return e.what();
    }
    return "";
  }

  Run kdrrf(const std::string& args) const {
    const std::string out = path("stdout.txt"), err = path("stderr.txt");
    const std::string command = fmt::format("'{}' {} >'{}' 2>'{}'", KDRRF_BINARY, args, out, err);
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read(out), read(err)};
  }

};

TEST_F(RenderFiles, WritesStartFinalAndCyclePictures) {
  const std::string out = path("pictures/nested");  // created when missing
  renderRun(writeRun(runJson(relocatingScene())), out, {true, kWidth});
  for (const char* name : {"start", "final", "cycle_0"})
    for (const char* ext : {".svg", ".png"}) EXPECT_TRUE(fs::is_regular_file(fs::path(out) / (std::string(name) + ext))) << name << ext;
  // Cycle 1 has no forest snapshot, so no picture; no temporary file is left behind.
  EXPECT_FALSE(fs::exists(fs::path(out) / "cycle_1.png"));
  for (const auto& entry : fs::directory_iterator(out)) EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
}

TEST_F(RenderFiles, CyclePicturesOnlyOnRequest) {
  renderRun(writeRun(runJson(relocatingScene())), path("out"), {false, kWidth});
  EXPECT_TRUE(fs::exists(path("out/final.png")));
  EXPECT_FALSE(fs::exists(path("out/cycle_0.png")));
}

// Every picture decodes at the layout's size and is not blank; the target's centre is yellow and
// a spot of bare table (between grid lines, away from everything) has the table's colour.
TEST_F(RenderFiles, PngsShowTargetAndTableInTheirColours) {
  const std::string run_path = writeRun(runJson(relocatingScene()));
  renderRun(run_path, path("out"), {true, kWidth});
  const RunFile run = readRunFile(run_path);
  const std::vector<std::pair<std::string, PictureSpec>> pictures = {
      {"start", {PictureKind::Start, 0}}, {"final", {PictureKind::Final, 0}}, {"cycle_0", {PictureKind::Cycle, 0}}};
  for (const auto& [name, spec] : pictures) {
    SCOPED_TRACE(name);
    const TopView view(run, spec, kWidth);
    SurfacePtr png = loadPng(path("out/" + name + ".png"));
    ASSERT_EQ(cairo_surface_status(png.get()), CAIRO_STATUS_SUCCESS);
    EXPECT_EQ(cairo_image_surface_get_width(png.get()), kWidth);
    EXPECT_EQ(cairo_image_surface_get_height(png.get()), view.height());
    EXPECT_GT(view.height(), kWidth / 2);

    // Not blank: plenty of pixels differ from the background.
    int coloured = 0;
    for (int y = 0; y < view.height(); y += 4)
      for (int x = 0; x < kWidth; x += 4) coloured += !near(pixel(png.get(), {x + 0.5, y + 0.5}), palette::kBackground);
    EXPECT_GT(coloured, kWidth * view.height() / 16 / 3);

    const Pose2 target = view.objects()[1];
    EXPECT_TRUE(near(pixel(png.get(), view.view()({target.x, target.y})), palette::kTarget));
    EXPECT_TRUE(near(pixel(png.get(), view.view()({0.25, -0.35})), palette::kTable));
  }
  // The final picture shows the target where it ended: 6 cm further along x.
  EXPECT_NEAR(TopView(run, {PictureKind::Final, 0}, kWidth).objects()[1].x, 0.56, 1e-12);
}

// y points up: the goal (y = 0.25) is drawn above the wall (y = -0.25), and x to the right.
TEST(TopView, MapsWorldToPixelsWithYUp) {
  const RunFile run = parseRunFile(runJson(relocatingScene()).dump(), "run.json");
  const TopView view(run, {PictureKind::Start, 0}, kWidth);
  const Eigen::Vector2d goal = view.view()({0.75, 0.25}), wall = view.view()({0.80, -0.25});
  EXPECT_LT(goal.y(), wall.y());
  EXPECT_LT(goal.x(), wall.x());
  // The table fills most of the width.
  EXPECT_GT(0.8 * view.view().pixelsPerMetre(), 0.7 * kWidth);
}

TEST_F(RenderFiles, SvgDrawsTransitDashed) {
  renderRun(writeRun(runJson(relocatingScene())), path("out"), {false, kWidth});
  const std::string final_svg = read(path("out/final.svg"));
  EXPECT_EQ(final_svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(final_svg.find(fmt::format("width=\"{}px\"", kWidth)), std::string::npos);
  EXPECT_NE(final_svg.find("</svg>"), std::string::npos);
  // The transit itself is dashed, not only the legend's sample: a dashed path through the tool's
  // transit points (start (0.35, 0), then (0.40, 0.02), (0.45, 0.05)), in picture coordinates.
  const RunFile run = parseRunFile(runJson(relocatingScene()).dump(), "run.json");
  const TopView view(run, {PictureKind::Final, 0}, kWidth);
  const std::vector<Eigen::Vector2d> expected = {view.view()({0.35, 0.0}), view.view()({0.40, 0.02}),
                                                 view.view()({0.45, 0.05})};
  const std::regex dashed_path(R"re(<path style="[^"]*stroke-dasharray[^"]*" d="([^"]*)")re");
  const std::regex number(R"([-0-9.]+)");
  int transit_paths = 0;
  for (std::sregex_iterator it(final_svg.begin(), final_svg.end(), dashed_path), end; it != end; ++it) {
    const std::string d = (*it)[1];
    std::vector<double> xy;
    for (std::sregex_iterator n(d.begin(), d.end(), number), e; n != e; ++n) xy.push_back(std::stod((*n)[0]));
    if (xy.size() != 2 * expected.size()) continue;
    bool through = true;
    for (size_t k = 0; k < expected.size(); ++k)
      through = through && std::abs(xy[2 * k] - expected[k].x()) < 0.01 && std::abs(xy[2 * k + 1] - expected[k].y()) < 0.01;
    transit_paths += through;
  }
  EXPECT_EQ(transit_paths, 1) << final_svg.substr(0, 4000);
}

// The sorting task draws each class's convex hull: a spot inside class 0's hull, between its
// boxes, has the class colour laid over the table.
TEST_F(RenderFiles, SortingDrawsClassHulls) {
  const std::string run_path = writeRun(runJson(sortingScene(), false));
  renderRun(run_path, path("out"), {false, kWidth});
  const RunFile run = readRunFile(run_path);
  const TopView view(run, {PictureKind::Start, 0}, kWidth);
  SurfacePtr png = loadPng(path("out/start.png"));
  ASSERT_EQ(cairo_surface_status(png.get()), CAIRO_STATUS_SUCCESS);
  const Rgba hull = over(palette::classColor(0), palette::kHullAlpha, palette::kTable);
  EXPECT_TRUE(near(pixel(png.get(), view.view()({0.45, 0.14})), hull));
  EXPECT_TRUE(near(pixel(png.get(), view.view()({0.25, -0.35})), palette::kTable));
  // Class 1's boxes are in the second class colour.
  EXPECT_TRUE(near(pixel(png.get(), view.view()({0.75, -0.10})), palette::classColor(1)));
}

// --- Broken run files: the error names the file and the field. ---

TEST_F(RenderFiles, MissingFieldIsNamed) {
  json run = runJson(relocatingScene());
  run["trajectory"][3].erase("tcp");
  EXPECT_EQ(renderError(run), path("run.json") + ": field 'trajectory[3].tcp': missing");
}

TEST(RunFile, WrongTypesAreNamed) {
  const auto error = [](const std::function<void(json&)>& edit) -> std::string {
    json run = runJson(relocatingScene());
    edit(run);
    try {
      parseRunFile(run.dump(), "run.json");
    } catch (const RunFileError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(error([](json& r) { r["trajectory"][3]["tcp"] = {0.1, 0.2, 0.3}; }),
            "run.json: field 'trajectory[3].tcp': expected 4 numbers, got an array of 3");
  EXPECT_EQ(error([](json& r) { r["trajectory"][2]["tcp"][1] = "x"; }),
            "run.json: field 'trajectory[2].tcp': expected 4 numbers, element 1 is a string");
  EXPECT_EQ(error([](json& r) { r["success"] = "yes"; }), "run.json: field 'success': expected true or false, got a string");
  EXPECT_EQ(error([](json& r) { r["seed"] = -1; }), "run.json: field 'seed': expected a non-negative integer, got a number");
  EXPECT_EQ(error([](json& r) { r["trajectory"][1]["phase"] = "flying"; }),
            "run.json: field 'trajectory[1].phase': expected \"start\", \"transit\" or \"rearrange\", got \"flying\"");
  EXPECT_EQ(error([](json& r) { r["final_state"]["objects"].erase(0); }),
            "run.json: field 'final_state.objects': expected 3 poses [x, y, yaw] (one per scene object), got 2");
  EXPECT_EQ(error([](json& r) { r["cycles"][0]["forest_snapshot"]["parent"] = {-1, 0}; }),
            "run.json: field 'cycles[0].forest_snapshot.parent': expected 6 entries (one per node of node_xy), got 2");
  EXPECT_EQ(error([](json& r) { r["cycles"][0]["forest_snapshot"]["chosen_branch"] = {3, 9}; }),
            "run.json: field 'cycles[0].forest_snapshot.chosen_branch': element 1 is 9, expected a value in [0, 5]");
  EXPECT_EQ(error([](json& r) { r["ee_path_length_m"].erase("transit"); }),
            "run.json: field 'ee_path_length_m.transit': missing");
  EXPECT_EQ(error([](json& r) { r["cycles"] = json::object(); }), "run.json: field 'cycles': expected an array, got an object");
  EXPECT_EQ(error([](json& r) { r["format"] = "kdrrf-run/2"; }),
            "run.json: field 'format': expected \"kdrrf-run/1\", got \"kdrrf-run/2\"");
  EXPECT_EQ(error([](json& r) { r["scene_yaml"] = "name: x\n"; }).rfind("run.json: field 'scene_yaml': not a valid scene: ", 0), 0u);
}

TEST(RunFile, ReadsTheFields) {
  const RunFile r = parseRunFile(runJson(relocatingScene()).dump(), "run.json");
  EXPECT_EQ(r.scene, relocatingScene());
  EXPECT_EQ(r.planner, "kdrrf");
  EXPECT_EQ(r.seed, 7u);
  EXPECT_EQ(r.num_transit_motions, 1);
  EXPECT_TRUE(std::isnan(r.heuristic_final));  // null in the file
  ASSERT_EQ(r.trajectory.size(), 5u);
  EXPECT_EQ(r.trajectory[1].phase, RunFrame::Phase::Transit);
  EXPECT_EQ(r.trajectory[4].tcp[0], 0.51);
  ASSERT_EQ(r.cycles.size(), 2u);
  ASSERT_TRUE(r.cycles[0].forest.has_value());
  EXPECT_FALSE(r.cycles[1].forest.has_value());
  EXPECT_EQ(r.cycles[0].forest->chosen_branch, (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(r.cycles[0].forest->node_xy[4], Eigen::Vector2d(0.49, 0.1));
}

TEST(RunFile, NotJsonOrMissingFile) {
  EXPECT_THROW(
      {
        try {
          parseRunFile("{\"format\": ", "run.json");
        } catch (const RunFileError& e) {
          EXPECT_EQ(std::string(e.what()).rfind("run.json: not valid JSON: ", 0), 0u) << e.what();
          throw;
        }
      },
      RunFileError);
  EXPECT_THROW(readRunFile("/nonexistent/run.json"), RunFileError);
}

// Found by fuzz/fuzz_run_file.cpp: a number too large for a double escaped as nlohmann's own
// out_of_range error, without the file's name.
TEST(RunFile, NumberBeyondADoubleNamesTheFile) {
  json run = runJson(relocatingScene());
  std::string text = run.dump();
  const std::string budget = "\"budget_s\":" + run["budget_s"].dump();
  ASSERT_NE(text.find(budget), std::string::npos);
  text.replace(text.find(budget), budget.size(), "\"budget_s\":6.7e787460996673148");
  try {
    parseRunFile(text, "run.json");
    FAIL() << "accepted a number beyond a double";
  } catch (const RunFileError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("run.json: not valid JSON: ", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("number overflow"), std::string::npos) << e.what();
  }
}

// --- The command line. ---

TEST_F(RenderFiles, CliRendersAndReportsErrors) {
  const std::string good = writeRun(runJson(relocatingScene()), "good.json");
  const Run ok = kdrrf(fmt::format("render '{}' -o '{}' --cycles", good, path("cli")));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(path("cli/final.svg")));
  EXPECT_TRUE(fs::exists(path("cli/cycle_0.png")));

  json broken = runJson(relocatingScene());
  broken["trajectory"][3]["tcp"] = {1, 2};
  const std::string bad = writeRun(broken, "bad.json");
  const Run failed = kdrrf(fmt::format("render '{}' -o '{}'", bad, path("cli_bad")));
  EXPECT_EQ(failed.exit_code, 1);
  EXPECT_NE(failed.err.find("bad.json: field 'trajectory[3].tcp': expected 4 numbers"), std::string::npos) << failed.err;
  EXPECT_FALSE(fs::exists(path("cli_bad")));  // nothing is created for a broken run

  const Run missing_output = kdrrf(fmt::format("render '{}'", good));
  EXPECT_NE(missing_output.exit_code, 0);
}

}  // namespace
}  // namespace kdrrf::viz
