// The camera and AprilTag perception (perception/, execution/camera_executor.h): rendered headless
// on Mesa's software rasterizer, so these run on machines with no GPU and no display.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "fixtures.h"
#include "scratch_dir.h"
#include "kdrrf/execution/run_json.h"
#include "kdrrf/execution/simulated_run.h"
#include "kdrrf/model/atomic_file.h"
#include "kdrrf/perception/camera_perception.h"
#include "kdrrf/perception/tag_image.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/viz/run_file.h"
#include "kdrrf/viz/viewer_page.h"

namespace kdrrf {
namespace {

using testing::cube;

// Objects spread over the table's middle at yaws all around the circle (the tag has no symmetry,
// so every yaw must come back as it is), the arm near its base, out of the camera's way.
Scene tagScene() {
  return testing::smallScene("sorting", {cube("a", 0.5, -0.2, 0.0), cube("b", 0.62, 0.0, 2.5), cube("c", 0.7, 0.25, -1.2),
                                         cube("d", 0.45, 0.18, -2.9), cube("e", 0.8, -0.15, 0.7)});
}

State initialState(const Scene& s) {
  World world(s);
  return world.initialState();
}

TEST(Perception, TagImageIsLibapriltagsCode) {
  const Image tag = tagImage(3, 4);
  ASSERT_EQ(tag.width, 40);
  // The quiet zone is white, the border inside it black.
  EXPECT_EQ(tag.pixels[0], 255);
  EXPECT_EQ(tag.row(6)[3 * 6], 0);
  EXPECT_THROW(tagImage(kTagFamilyCodes, 4), std::invalid_argument);
}

// Independent ground truth: the poses the scene put the objects at.
TEST(Perception, TagsAtKnownPosesAreRecovered) {
  const Scene s = tagScene();
  CameraPerception camera(s, s);
  const State truth = initialState(s);
  PerceptionFrame frame;
  const State seen = camera.observe(truth, &frame);
  ASSERT_EQ(frame.objects.size(), s.objects.size());
  for (size_t i = 0; i < s.objects.size(); ++i) {
    SCOPED_TRACE(s.objects[i].id);
    const ObjectSighting& o = frame.objects[i];
    EXPECT_TRUE(o.detected);
    EXPECT_FALSE(o.stale);
    EXPECT_FALSE(o.occluded);
    const Pose2 p = seen.object(static_cast<int>(i));
    // Stated tolerance (docs/perception.md): 1 mm and 0.5 degree on an unoccluded 4 cm tag
    // (measured here: at most 0.05 mm and 0.25 degree).
    EXPECT_NEAR(p.x, s.objects[i].pose.x, 0.001);
    EXPECT_NEAR(p.y, s.objects[i].pose.y, 0.001);
    EXPECT_LT(std::abs(wrapAngle(p.yaw - s.objects[i].pose.yaw)), 0.5 * kPi / 180);
  }
  // The arm's joints are proprioception: exact.
  EXPECT_EQ(seen.robot(), truth.robot());
}

// The hand hovers over object b, which has moved since it was last seen: b must be reported
// missed and stale at its last observed pose, not at some wrong pose, and the others still seen.
TEST(Perception, ObjectUnderTheHandIsMissedAndStale) {
  Scene s = tagScene();
  s.robot.push_height = 0.08;  // the tool above the 5 cm cubes
  CameraPerception camera(s, s);
  World world(s);
  MjDataPtr d = world.makeData();
  State truth = world.initialState();
  PerceptionFrame first;
  const State before = camera.observe(truth, &first);
  ASSERT_TRUE(first.objects[1].detected);

  const Pose2 moved{0.64, 0.01, 2.6};
  truth.setObject(1, moved);
  truth.setRobot(testing::armAt(world, d.get(), {moved.x, moved.y, moved.yaw + kPi / 2}));
  PerceptionFrame second;
  const State after = camera.observe(truth, &second);
  const ObjectSighting& b = second.objects[1];
  EXPECT_FALSE(b.detected);
  EXPECT_TRUE(b.stale);
  EXPECT_TRUE(b.occluded);
  const Pose2 kept = after.object(1), last = before.object(1);
  EXPECT_EQ(kept.x, last.x);
  EXPECT_EQ(kept.y, last.y);
  EXPECT_EQ(kept.yaw, last.yaw);
  for (size_t i : {0u, 2u, 3u, 4u}) EXPECT_TRUE(second.objects[i].detected) << s.objects[i].id;
}

// camera+predict: the same hidden object takes the pose the planner expected, not its last seen
// one, while every object whose tag is seen keeps what the camera found; the next observation that
// misses it again, with no new prediction, keeps the predicted pose.
TEST(Perception, MissedObjectTakesThePredictionWhenGivenOne) {
  Scene s = tagScene();
  s.robot.push_height = 0.08;
  CameraPerception camera(s, s);
  World world(s);
  MjDataPtr d = world.makeData();
  State truth = world.initialState();
  camera.observe(truth);

  const Pose2 moved{0.64, 0.01, 2.6};
  truth.setObject(1, moved);
  truth.setRobot(testing::armAt(world, d.get(), {moved.x, moved.y, moved.yaw + kPi / 2}));
  State expected = truth;  // the planner's prediction: near the truth, off by a few mm everywhere
  for (int i = 0; i < expected.numObjects(); ++i) {
    Pose2 p = expected.object(i);
    p.x += 0.004, p.y -= 0.003, p.yaw += 0.05;
    expected.setObject(i, p);
  }
  PerceptionFrame frame;
  const State seen = camera.observe(truth, &frame, &expected);
  const ObjectSighting& b = frame.objects[1];
  EXPECT_FALSE(b.detected);
  EXPECT_TRUE(b.stale);
  EXPECT_TRUE(b.predicted);
  EXPECT_EQ(seen.object(1).x, expected.object(1).x);
  EXPECT_EQ(seen.object(1).y, expected.object(1).y);
  EXPECT_EQ(seen.object(1).yaw, expected.object(1).yaw);
  for (int i : {0, 2, 3, 4}) {
    SCOPED_TRACE(s.objects[i].id);
    ASSERT_TRUE(frame.objects[i].detected);
    EXPECT_FALSE(frame.objects[i].predicted);
    EXPECT_LT(std::hypot(seen.object(i).x - truth.object(i).x, seen.object(i).y - truth.object(i).y), 0.001);
  }
  PerceptionFrame again;
  const State later = camera.observe(truth, &again);
  EXPECT_TRUE(again.objects[1].stale);
  EXPECT_FALSE(again.objects[1].predicted);
  EXPECT_EQ(later.object(1).x, expected.object(1).x);
  EXPECT_EQ(later.object(1).y, expected.object(1).y);
}

// The --perception names and their options, both ways; a wrong name lists the right ones.
TEST(Perception, NamesParseToTheirOptions) {
  for (const std::string& name : perceptionNames()) EXPECT_EQ(parsePerception(name).name(), name);
  const Perception both = parsePerception("camera+predict+confirm");
  EXPECT_TRUE(both.camera && both.predict_missed && both.confirm_goal);
  const Perception gaussian = parsePerception("gaussian");
  EXPECT_FALSE(gaussian.camera || gaussian.predict_missed || gaussian.confirm_goal);
  try {
    parsePerception("camera+confirm+predict");
    FAIL() << "accepted a misordered name";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("camera+predict+confirm"), std::string::npos) << e.what();
  }
}

TEST(Perception, SameStateGivesTheSameImageAndDetections) {
  const Scene s = tagScene();
  const State truth = initialState(s);
  CameraPerception one(s, s), two(s, s);
  const Image a = one.render(truth), b = two.render(truth), c = one.render(truth);
  EXPECT_EQ(a.pixels, b.pixels);
  EXPECT_EQ(a.pixels, c.pixels);
  const std::vector<TagDetection> da = one.detect(a), db = two.detect(b);
  ASSERT_EQ(da.size(), db.size());
  for (size_t k = 0; k < da.size(); ++k) {
    EXPECT_EQ(da[k].id, db[k].id);
    EXPECT_EQ(da[k].centre, db[k].centre);
    EXPECT_EQ(da[k].rotation, db[k].rotation);
    EXPECT_EQ(da[k].translation, db[k].translation);
  }
}

// A closed-loop run with --perception camera twice: the same observations, outcome and figures.
TEST(Perception, CameraRunIsDeterministic) {
  const Scene s = testing::relocatingScene();
  SimulatedRunSpec spec;
  spec.perception = parsePerception("camera");
  spec.run.budget_s = 3;
  spec.run.clock = pollClock(1e-3);  // a budget in polls: the same cut however busy the machine
  const ParamSet params = plannerParams("kdrrf", s.task.type);
  const RunResult r1 = runSimulated(s, params, spec), r2 = runSimulated(s, params, spec);
  ASSERT_TRUE(r1.perception && r2.perception);
  ASSERT_GE(r1.perception->frames.size(), 2u);
  ASSERT_EQ(r1.perception->frames.size(), r2.perception->frames.size());
  for (size_t k = 0; k < r1.perception->frames.size(); ++k) {
    const PerceptionFrame &a = r1.perception->frames[k], &b = r2.perception->frames[k];
    EXPECT_EQ(a.cycle, b.cycle);
    for (size_t i = 0; i < a.objects.size(); ++i) {
      EXPECT_EQ(a.objects[i].detected, b.objects[i].detected);
      EXPECT_EQ(a.objects[i].observed.x, b.objects[i].observed.x);
      EXPECT_EQ(a.objects[i].observed.y, b.objects[i].observed.y);
      EXPECT_EQ(a.objects[i].observed.yaw, b.objects[i].observed.yaw);
    }
  }
  EXPECT_EQ(toString(r1.outcome), toString(r2.outcome));
  EXPECT_EQ(r1.num_actions, r2.num_actions);
  // The run file's block: the first observation precedes cycle 0.
  const nlohmann::json j = toJson(r1);
  ASSERT_TRUE(j.contains("perception"));
  EXPECT_EQ(j["perception"]["observations"][0]["cycle"], -1);
  EXPECT_EQ(j["perception"]["stats"]["observations"], r1.perception->frames.size());
  // A Gaussian run's file has no perception block.
  spec.perception = parsePerception("gaussian");
  spec.run.budget_s = 1;
  spec.run.clock = pollClock(1e-3);
  EXPECT_FALSE(toJson(runSimulated(s, params, spec)).contains("perception"));
}

// camera+predict+confirm in a closed loop: every object the camera missed after a segment of
// controls takes the planner's pose (so it is not left where the hand hid it), the run file names
// the mode and lists them, and the run ends on a look from the start configuration when it ended
// on a goal with a tag missed.
TEST(Perception, CameraOptionsRunInTheLoop) {
  const Scene s = testing::relocatingScene();
  SimulatedRunSpec spec;
  spec.perception = parsePerception("camera+predict+confirm");
  spec.run.budget_s = 20;
  spec.run.clock = pollClock(0.01);  // a budget in polls: as many cycles however slow the rendering
  const RunResult r = runSimulated(s, plannerParams("kdrrf", s.task.type), spec);
  ASSERT_TRUE(r.perception);
  EXPECT_EQ(r.perception->mode, "camera+predict+confirm");
  int predicted = 0;
  for (const PerceptionFrame& f : r.perception->frames)
    for (const ObjectSighting& o : f.objects) {
      if (o.predicted) {
        EXPECT_TRUE(o.stale);
      }
      predicted += o.predicted;
    }
  EXPECT_GT(predicted, 0) << "the hand hid no tag after a push: the scene no longer tests the option";
  const nlohmann::json j = toJson(r);
  EXPECT_EQ(j["perception"]["mode"], "camera+predict+confirm");
  size_t listed = 0;
  for (const auto& o : j["perception"]["observations"]) listed += o["predicted"].size();
  EXPECT_EQ(listed, static_cast<size_t>(predicted));
  // The run reaches its goal through a look-again: a goal was seen with a tag missed, the arm went
  // back to the start to look, and each look followed an observation that had missed a tag.
  ASSERT_EQ(r.outcome, RunOutcome::Goal) << r.message;
  const auto missedOne = [](const PerceptionFrame& f) {
    return std::any_of(f.objects.begin(), f.objects.end(), [](const ObjectSighting& o) { return o.stale; });
  };
  int looks = 0;
  for (size_t k = 1; k < r.perception->frames.size(); ++k) {
    const int cycle = r.perception->frames[k].cycle;
    const auto rec = std::find_if(r.cycles.begin(), r.cycles.end(), [&](const CycleRecord& c) { return c.cycle == cycle; });
    ASSERT_NE(rec, r.cycles.end()) << "an observation after cycle " << cycle << ", which is not recorded";
    if (rec->reason != "look-again") continue;
    ++looks;
    EXPECT_TRUE(missedOne(r.perception->frames[k - 1])) << "a look-again after cycle " << cycle << " that saw every tag";
  }
  EXPECT_GT(looks, 0) << "no goal was seen with a tag missed: the scene no longer tests the look";
  // The run ends on a look that saw every tag, or on one from the start configuration.
  const World world(s);
  const bool at_start = r.final_state.robot() == world.initialState().robot();
  EXPECT_TRUE(!missedOne(r.perception->frames.back()) || at_start);
}

// A look-again (or return, or leave-contact) that found no path leaves the arm where it is; the
// run file's cycle says why in `no_path`. A move that ran has no such field: its transit_motion
// says how it went.
TEST(Perception, AnArmMoveWithoutAPathSaysWhyInTheRunFile) {
  CycleRecord stayed;
  stayed.reason = "look-again";
  stayed.tree = -1;
  stayed.transit_stopped = "the configuration to move to touches an object, an obstacle or the table: the arm stays";
  const nlohmann::json j = toJson(stayed);
  EXPECT_EQ(j["no_path"], stayed.transit_stopped);
  EXPECT_FALSE(j.contains("transit_motion"));
  CycleRecord moved = stayed;
  moved.transit = true;
  moved.transit_stopped = "";
  EXPECT_FALSE(toJson(moved).contains("no_path"));
  EXPECT_TRUE(toJson(moved).contains("transit_motion"));
}

// The run file of kdrrf on the relocating test scene perceived as `perception` says, on a budget of
// `polls_k` thousand polls.
nlohmann::json relocatingRunJson(const char* perception, double polls_k) {
  const Scene s = testing::relocatingScene();
  SimulatedRunSpec spec;
  spec.perception = parsePerception(perception);
  spec.run.budget_s = polls_k;
  spec.run.clock = pollClock(1e-3);
  return toJson(runSimulated(s, plannerParams("kdrrf", s.task.type), spec));
}

// kdrrf view --camera: one picture per observation, scaled to the width asked for, as PNG in
// base64; a run perceived with Gaussian noise has no pictures to give, and says why.
TEST(Perception, ReplayPageCarriesTheCameraPictures) {
  const Scene s = testing::relocatingScene();
  const viz::RunFile run = viz::parseRunFile(relocatingRunJson("camera", 3).dump(), "camera-run.json");
  ASSERT_TRUE(run.perception);
  const nlohmann::json plain = viz::viewerData(run);
  EXPECT_TRUE(plain["camera"].is_null());
  const nlohmann::json data = viz::viewerData(run, {.camera = true, .camera_width = 200});
  const nlohmann::json& camera = data["camera"];
  EXPECT_EQ(camera["width"], 200);
  EXPECT_EQ(camera["height"], std::lround(200.0 * run.perception->camera.height / run.perception->camera.width));
  ASSERT_EQ(camera["views"].size(), run.perception->observations.size());
  double last_t = -1;
  for (size_t k = 0; k < camera["views"].size(); ++k) {
    const nlohmann::json& v = camera["views"][k];
    const viz::RunObservation& o = run.perception->observations[k];
    EXPECT_EQ(v["cycle"], o.cycle);
    EXPECT_GE(v["t"].get<double>(), last_t);  // in time order, as the page looks them up
    last_t = v["t"].get<double>();
    EXPECT_EQ(v["of"], s.objects.size());
    EXPECT_EQ(v["detected"], std::count(o.detected.begin(), o.detected.end(), true));
    EXPECT_EQ(v["png"].get<std::string>().rfind("iVBORw0KGgo", 0), 0u);  // base64 of the PNG signature
  }
  EXPECT_EQ(camera["views"][0]["cycle"], -1);

  const viz::RunFile plain_run = viz::parseRunFile(relocatingRunJson("gaussian", 1).dump(), "noise-run.json");
  try {
    viz::viewerData(plain_run, {.camera = true});
    ADD_FAILURE() << "no error for --camera on a run without camera";
  } catch (const viz::RunFileError& e) {
    EXPECT_NE(std::string(e.what()).find("noise-run.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--perception camera"), std::string::npos) << e.what();
  }
}

// kdrrf render --camera-cycle: camera_<k>.png for each cycle asked for (-1: the first observation),
// a PNG at the camera's resolution, re-rendered from the run file with the tags it saw; a cycle the
// run has no observation after, and a run not perceived by camera, are refused with the file named.
class RenderCamera : public testing::ScratchDirTest {};

TEST_F(RenderCamera, WritesTheCameraPictureOfEachCycleAskedFor) {
  writeFileAtomically(path("run.json"), relocatingRunJson("camera", 3).dump());
  const viz::RunFile run = viz::readRunFile(path("run.json"));
  ASSERT_TRUE(run.perception);
  ASSERT_GE(run.perception->observations.size(), 2u);
  const int cycle = run.perception->observations[1].cycle;
  const Run r = kdrrf(fmt::format("render '{}' -o '{}' --camera-cycle -1 --camera-cycle {}", path("run.json"),
                                  path("pictures"), cycle));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (size_t k : {size_t{0}, size_t{1}}) {
    const viz::RunObservation& o = run.perception->observations[k];
    const std::string png = path(fmt::format("pictures/camera_{}.png", o.cycle));
    const std::string bytes = read(png);
    ASSERT_GE(bytes.size(), 24u) << png;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
    // IHDR: width and height, big-endian, at bytes 16 and 20.
    const auto be32 = [&](size_t at) {
      return (static_cast<unsigned char>(bytes[at]) << 24) | (static_cast<unsigned char>(bytes[at + 1]) << 16) |
             (static_cast<unsigned char>(bytes[at + 2]) << 8) | static_cast<unsigned char>(bytes[at + 3]);
    };
    EXPECT_EQ(be32(16), static_cast<unsigned>(run.perception->camera.width));
    EXPECT_EQ(be32(20), static_cast<unsigned>(run.perception->camera.height));
    // The same detections as the run recorded: the same software rasterizer gives the same image.
    const long detected = std::count(o.detected.begin(), o.detected.end(), true);
    EXPECT_NE(r.out.find(fmt::format("camera_{}.png: {} tags detected\n", o.cycle, detected)), std::string::npos) << r.out;
  }
  const Run missing = kdrrf(fmt::format("render '{}' -o '{}' --camera-cycle 999", path("run.json"), path("more")));
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("run.json: no camera observation after cycle 999"), std::string::npos) << missing.err;

  writeFileAtomically(path("noise.json"), relocatingRunJson("gaussian", 1).dump());
  const Run plain = kdrrf(fmt::format("render '{}' -o '{}' --camera-cycle 0", path("noise.json"), path("plain")));
  EXPECT_NE(plain.exit_code, 0);
  EXPECT_NE(plain.err.find("noise.json"), std::string::npos) << plain.err;
  EXPECT_NE(plain.err.find("--perception camera"), std::string::npos) << plain.err;
}

}  // namespace
}  // namespace kdrrf
