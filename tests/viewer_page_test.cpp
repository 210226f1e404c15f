// The replay page's data (viz/viewer_page.h): the heuristic shown per frame, the arm exported from
// the MuJoCo model (composed as the page's script composes it, it must land where mj_kinematics
// puts the tool), the scene and frames, and a page that inlines the data and the bundle intact.
// The page in a browser is tests/viewer/viewer.test.mjs.
#include "fixtures.h"
#include "kdrrf/viz/viewer_page.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "kdrrf/model/random.h"
#include "kdrrf/viz/base64.h"
#include "kdrrf/viz/viewer_bundle.h"
#include "kdrrf/world/world.h"

namespace kdrrf::viz {
namespace {

using nlohmann::json;

RunFrame frame(double t, RunFrame::Phase phase, int cycle, int action) {
  RunFrame f;
  f.time = t;
  f.phase = phase;
  f.cycle = cycle;
  f.action = action;
  f.robot = {0.0, 0.3, 0.0, -2.2, 0.0, 2.5, 0.8};
  f.tcp = {0.4, 0.0, 0.01, 0.0};
  f.objects = {{0.5, -0.1, 0.0}, {0.6, 0.1, 0.2}};
  return f;
}

RunCycle cycle(int k, bool planned, double h_start, double h_observed) {
  RunCycle c;
  c.cycle = k;
  c.planned = planned;
  c.heuristic_start = h_start;
  c.heuristic_observed = h_observed;
  return c;
}

// Two objects (the first the target), a post, a relocating goal; two executed cycles, then one
// that found nothing.
RunFile smallRun() {
  RunFile r;
  r.source = "run.json";
  r.scene.name = "viewer-test";
  ObjectSpec a, b;
  a.id = "a", a.pose = {0.5, -0.1, 0.0}, a.target = true;
  b.id = "b", b.pose = {0.6, 0.1, 0.2}, b.class_id = 1;
  r.scene.objects = {a, b};
  ObstacleSpec post;
  post.id = "post", post.pose = {0.8, 0.3, 0.5};
  r.scene.obstacles = {post};
  r.scene.task.type = "relocating";
  r.scene.task.params = {{"goal_x", 0.75}, {"goal_y", 0.25}, {"goal_radius", 0.08}};
  r.planner = "kdrrf";
  r.task = "relocating";
  r.seed = 1234567890123456789ull;
  r.num_actions = 3;
  r.heuristic_start = 0.6;
  r.heuristic_final = 0.3;
  using P = RunFrame::Phase;
  r.trajectory = {frame(0, P::Start, 0, 0),     frame(0.2, P::Transit, 0, 0),   frame(0.4, P::Rearrange, 0, 1),
                  frame(0.6, P::Rearrange, 1, 1), frame(0.8, P::Rearrange, 1, 3)};
  r.cycles = {cycle(0, true, 0.6, 0.5), cycle(1, true, 0.5, 0.3), cycle(2, false, 0.3, 0.0)};
  ForestSnapshot forest;
  forest.node_xy = {{0.4, 0.0}, {0.45, 0.01}, {0.5, 0.03}};
  forest.parent = {-1, 0, 1};
  forest.tree = {0, 0, 0};
  forest.chosen_branch = {0, 1, 2};
  r.cycles[1].forest = forest;
  return r;
}

TEST(ViewerPage, HeuristicChangesWhenACycleFinishesExecuting) {
  const std::vector<double> h = frameHeuristics(smallRun());
  EXPECT_EQ(h, (std::vector<double>{0.6, 0.6, 0.5, 0.5, 0.3}));
}

TEST(ViewerPage, FramesOfUnlistedCyclesShowTheRunsStartHeuristic) {
  RunFile r = smallRun();
  r.cycles.clear();
  EXPECT_EQ(frameHeuristics(r), std::vector<double>(5, 0.6));
  // A start frame whose cycle executed nothing keeps that cycle's starting value.
  r = smallRun();
  r.trajectory.resize(1);
  r.cycles = {cycle(0, false, 0.6, 0.0)};
  EXPECT_EQ(frameHeuristics(r), std::vector<double>{0.6});
}

// The exported arm composed body by body (parent x T(pos) R(quat) x R(axis, q - ref) about the
// anchor), as viewer/src/arm.js does, puts the tool centre point where MuJoCo computes it.
TEST(ViewerPage, ArmKinematicsFromTheExportMatchMujoco) {
  const RunFile run = smallRun();
  const json robot = viewerData(run)["robot"];
  const json& bodies = robot["bodies"];
  ASSERT_FALSE(bodies.empty());
  EXPECT_EQ(bodies[0]["name"], "robot_base");
  EXPECT_EQ(bodies[0]["parent"], -1);
  std::vector<int> joints;
  for (const json& b : bodies)
    if (b["joint"] != -1) joints.push_back(b["joint"]);
  EXPECT_EQ(joints, (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
  int capsules = 0, boxes = 0;
  for (const json& g : robot["geoms"]) {
    capsules += g["type"] == "capsule";
    boxes += g["type"] == "box";
  }
  EXPECT_GE(capsules, 10);
  EXPECT_EQ(boxes, 3);  // palm and two fingers
  ASSERT_TRUE(robot.contains("tcp"));

  const World world(run.scene);
  MjDataPtr d = world.makeData();
  Rng rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const panda::Joints q = testing::randomJoints(rng);
    for (int j = 0; j < panda::kDof; ++j) d->qpos[world.robotQpos(j)] = q[j];
    mj_kinematics(world.model(), d.get());

    const auto vec = [](const json& v) { return Eigen::Vector3d(v[0], v[1], v[2]); };
    std::vector<Eigen::Isometry3d> frames;  // each body's joint frame in the world
    for (const json& b : bodies) {
      Eigen::Isometry3d t = b["parent"] == -1 ? Eigen::Isometry3d::Identity() : frames[b["parent"].get<int>()];
      t.translate(vec(b["pos"]));
      t.rotate(Eigen::Quaterniond(b["quat"][0], b["quat"][1], b["quat"][2], b["quat"][3]).normalized());
      if (b["joint"] != -1) {
        const Eigen::Vector3d anchor = vec(b["anchor"]);
        const double angle = q[b["joint"].get<int>()] - b["ref"].get<double>();
        t.translate(anchor);
        t.rotate(Eigen::AngleAxisd(angle, vec(b["axis"]).normalized()));
        t.translate(-anchor);
      }
      frames.push_back(t);
    }
    const Eigen::Vector3d tcp = frames[robot["tcp"]["body"].get<int>()] * vec(robot["tcp"]["pos"]);
    const Eigen::Vector3d expected(d->site_xpos + 3 * world.tcpSite());
    EXPECT_LT((tcp - expected).norm(), 1e-5) << "trial " << trial;
  }
}

TEST(ViewerPage, DataDescribesTheSceneFramesAndCycles) {
  const json data = viewerData(smallRun());
  EXPECT_EQ(data["format"], "kdrrf-viewer/1");
  EXPECT_EQ(data["run"]["seed"], "1234567890123456789");
  EXPECT_EQ(data["run"]["num_actions"], 3);
  EXPECT_EQ(data["objects"].size(), 2u);
  EXPECT_TRUE(data["objects"][0]["target"]);
  EXPECT_EQ(data["objects"][1]["class"], 1);
  EXPECT_EQ(data["obstacles"][0]["id"], "post");
  EXPECT_DOUBLE_EQ(data["goal_circle"]["radius"].get<double>(), 0.08);
  const json& f = data["frames"];
  EXPECT_EQ(f["t"].size(), 5u);
  EXPECT_EQ(f["robot"].size(), 5u * 7);
  EXPECT_EQ(f["tcp"].size(), 5u * 4);
  EXPECT_EQ(f["objects"].size(), 5u * 2 * 3);
  EXPECT_EQ(f["phase"], (std::vector<int>{0, 1, 2, 2, 2}));
  EXPECT_EQ(f["action"].back(), 3);
  EXPECT_DOUBLE_EQ(f["heuristic"].back().get<double>(), 0.3);
  ASSERT_EQ(data["cycles"].size(), 3u);
  EXPECT_TRUE(data["cycles"][0]["forest"].is_null());
  EXPECT_EQ(data["cycles"][1]["forest"]["parent"], (std::vector<int>{-1, 0, 1}));
  EXPECT_EQ(data["cycles"][1]["forest"]["xy"].size(), 6u);
}

// The text between `open` and the next "</script>" of the page.
std::string scriptText(const std::string& page, const std::string& open) {
  const size_t begin = page.find(open);
  if (begin == std::string::npos) return {};
  const size_t end = page.find("</script>", begin);
  return page.substr(begin + open.size(), end - begin - open.size());
}

TEST(ViewerPage, PageInlinesTheDataAndTheBundle) {
  RunFile run = smallRun();
  run.scene_name = "a <b> & \"c\" </script>";
  const std::string page = viewerPage(run);
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(page.find("<title>a &lt;b&gt; &amp; &quot;c&quot; &lt;/script&gt; \u2014 kdrrf replay</title>"), std::string::npos);
  // Two scripts, each closed once: the scene name's "</script>" is escaped in the data.
  size_t closes = 0;
  for (size_t at = page.find("</script"); at != std::string::npos; at = page.find("</script", at + 1)) ++closes;
  EXPECT_EQ(closes, 2u);
  const json data = json::parse(scriptText(page, "<script type=\"application/json\" id=\"kdrrf-data\">"));
  EXPECT_EQ(data["run"]["scene"], run.scene_name);
  EXPECT_EQ(data, viewerData(run));
  EXPECT_EQ(scriptText(page, "<script>"), std::string(viewerBundle()));
}

// The bundle compiled in is byte for byte the one esbuild wrote into the build tree.
TEST(ViewerPage, EmbeddedBundleIsTheBuiltOne) {
  const std::filesystem::path built = std::filesystem::path(KDRRF_BINARY).parent_path() / "viewer" / "viewer.bundle.js";
  std::ifstream in(built, std::ios::binary);
  ASSERT_TRUE(in) << built;
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_GT(text.str().size(), 100000u);
  EXPECT_EQ(std::string(viewerBundle()), text.str());
}

// RFC 4648's test vectors (section 10), bytes above 127, and the PNG signature the page embeds.
TEST(Base64, EncodesTheRfcVectors) {
  EXPECT_EQ(viz::base64Encode(""), "");
  EXPECT_EQ(viz::base64Encode("f"), "Zg==");
  EXPECT_EQ(viz::base64Encode("fo"), "Zm8=");
  EXPECT_EQ(viz::base64Encode("foo"), "Zm9v");
  EXPECT_EQ(viz::base64Encode("foob"), "Zm9vYg==");
  EXPECT_EQ(viz::base64Encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(viz::base64Encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(viz::base64Encode(std::string("\x00\xff\xfe", 3)), "AP/+");
  EXPECT_EQ(viz::base64Encode("\x89PNG\r\n\x1a\n"), "iVBORw0KGgo=");
}

}  // namespace
}  // namespace kdrrf::viz
