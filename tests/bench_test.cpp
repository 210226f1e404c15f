// The bench layer: shard slicing, statistics, results lines and files (resume, torn lines), merge,
// report, the OMPL log writer, and the whole `kdrrf bench` pipeline through the CLI on a tiny run.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "command_line.h"
#include "kdrrf/bench/host_info.h"
#include "kdrrf/bench/merge.h"
#include "kdrrf/bench/ompl_log.h"
#include "kdrrf/bench/paired_comparison.h"
#include "kdrrf/bench/paper_tables.h"
#include "kdrrf/bench/report.h"
#include "kdrrf/bench/result_line.h"
#include "kdrrf/bench/results_file.h"
#include "kdrrf/bench/shard.h"
#include "kdrrf/bench/statistics.h"
#include "kdrrf/bench/success_plot.h"
#include "kdrrf/bench/trial.h"
#include "kdrrf/bench/version.h"
#include "kdrrf/execution/run_json.h"
#include "kdrrf/planners/params.h"
#include "kdrrf/planners/planner_registry.h"

namespace kdrrf::bench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using kdrrf::testing::kdrrf;
using kdrrf::testing::readText;
using kdrrf::testing::CommandResult;
using kdrrf::testing::spawnKdrrf;
using kdrrf::testing::waitFor;

// ---------------------------------------------------------------------------------------------
// Helpers

// A fresh folder under the temporary directory, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("kdrrf_bench_" + std::string(info->name()) + "_" + std::to_string(getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};


void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// Trials of the quick suite, for lines built without running anything.
std::vector<Trial> quickTrials(int trials = 2) {
  TrialRequest request;
  request.trials = trials;
  return planTrials(findSuite("quick"), request);
}

RunResult fakeRun(bool success, double time, int actions) {
  RunResult r;
  r.success = success;
  r.outcome = success ? RunOutcome::Goal : RunOutcome::Budget;
  r.planning_time_s = time;
  r.num_actions = actions;
  r.num_transit_motions = actions / 4;
  r.heuristic_start = 1.0;
  r.heuristic_final = success ? 0.0 : 0.5;
  r.object_travel_m = 0.1 + 0.004 * actions;
  r.least_object_travel_m = 0.05;
  return r;
}

// A scene of 4 objects in 2 classes (nothing is generated).
Scene fakeScene() {
  Scene s;
  for (int i = 0; i < 4; ++i) {
    ObjectSpec o;
    o.id = std::string(1, static_cast<char>('a' + i));
    o.class_id = i % 2;
    s.objects.push_back(o);
  }
  return s;
}

json fakeLine(const Trial& trial, bool success, double time, int actions) {
  return resultLine(trial, fakeScene(), fakeRun(success, time, actions), {time + 1, time}, {"host", "cpu model", 1});
}

// A reader of OMPL's benchmark log grammar (OMPL doc/markdown/benchmark.md, "The benchmark
// logfile format"), written from the grammar; fails the test on the first deviation.
struct OmplLogSummary {
  std::string experiment;
  int planners = 0;
  std::map<std::string, int> runs;  // planner -> runs
  std::vector<std::string> properties;
};

OmplLogSummary readOmplLog(const std::string& text) {
  OmplLogSummary s;
  const std::vector<std::string> lines = splitLines(text);
  size_t i = 0;
  const auto next = [&]() -> std::string {
    if (i >= lines.size()) {
      ADD_FAILURE() << "log ends early";
      return "";
    }
    return lines[i++];
  };
  const auto endsWith = [](const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
  };
  const auto count = [&](const std::string& line, const std::string& tail) {
    EXPECT_TRUE(endsWith(line, tail)) << "'" << line << "' should end with '" << tail << "'";
    return std::atoi(line.c_str());
  };
  EXPECT_EQ(next(), std::string("kdrrf version ") + kVersion);
  std::string line = next();
  EXPECT_EQ(line.rfind("Experiment ", 0), 0u) << line;
  s.experiment = line.substr(std::min<size_t>(line.size(), 11));
  EXPECT_EQ(s.experiment.find(' '), std::string::npos);
  EXPECT_EQ(next().rfind("Running on ", 0), 0u);
  EXPECT_EQ(next().rfind("Starting at ", 0), 0u);
  for (int block = 0; block < 2; ++block) {  // setup, then cpuinfo
    EXPECT_EQ(next(), "<<<|");
    while (i < lines.size() && lines[i] != "|>>>") ++i;
    EXPECT_EQ(next(), "|>>>");
  }
  count(next(), " is the random seed");
  count(next(), " seconds per run");
  count(next(), " MB per run");
  count(next(), " runs per planner");
  count(next(), " seconds spent to collect the data");
  const int enums = count(next(), " enum type");
  for (int k = 0; k < enums; ++k) EXPECT_NE(next().find('|'), std::string::npos);
  s.planners = count(next(), " planners");
  for (int p = 0; p < s.planners; ++p) {
    const std::string name = next();
    const int common = count(next(), " common properties");
    for (int k = 0; k < common; ++k) EXPECT_NE(next().find(" = "), std::string::npos);
    const int properties = count(next(), " properties for each run");
    s.properties.clear();
    for (int k = 0; k < properties; ++k) {
      const std::string prop = next();
      const std::string type = prop.substr(prop.rfind(' ') + 1);
      EXPECT_TRUE(type == "REAL" || type == "INTEGER" || type == "BOOLEAN" || type == "ENUM") << prop;
      s.properties.push_back(prop);
    }
    const int runs = count(next(), " runs");
    s.runs[name] = runs;
    for (int k = 0; k < runs; ++k) {
      const std::string run = next();
      EXPECT_TRUE(endsWith(run, "; ")) << run;
      size_t values = 0;
      for (size_t at = 0; (at = run.find("; ", at)) != std::string::npos; at += 2) ++values;
      EXPECT_EQ(values, static_cast<size_t>(properties)) << run;
    }
    EXPECT_EQ(next(), ".");
  }
  EXPECT_EQ(i, lines.size()) << "text after the last planner";
  return s;
}

// ---------------------------------------------------------------------------------------------
// Shards

TEST(Shard, ParsesKOverN) {
  const Shard s = parseShard("3/16");
  EXPECT_EQ(s.index, 3);
  EXPECT_EQ(s.count, 16);
  for (const char* bad : {"", "3", "0/4", "5/4", "a/b", "1/0", "-1/4", "1/4x", "/4"})
    EXPECT_THROW(parseShard(bad), std::invalid_argument) << bad;
}

TEST(Shard, SlicesAreDisjointAndCoverTheList) {
  for (int n : {1, 2, 3, 16}) {
    std::vector<int> owner(37, 0);
    for (int k = 1; k <= n; ++k)
      for (size_t i : shardPositions(owner.size(), {k, n})) {
        EXPECT_EQ(i % n, static_cast<size_t>(k - 1));
        ++owner[i];
      }
    for (int o : owner) EXPECT_EQ(o, 1) << "N = " << n;
  }
}

// ---------------------------------------------------------------------------------------------
// Statistics

TEST(Jobs, DefaultIsWhatTheCoresAndTheFreeMemoryAllow) {
  const std::uint64_t gib = 1ull << 30;
  EXPECT_EQ(defaultJobs(2, 16 * gib, 1), 2);      // cores bound
  EXPECT_EQ(defaultJobs(16, 1 * gib, 1), 2);      // memory bound: 1 GiB / 512 MiB
  EXPECT_EQ(defaultJobs(16, gib / 4, 1), 1);      // never below one
  EXPECT_EQ(defaultJobs(8, std::nullopt, 2), 4);  // no MemAvailable: cores / threads
  EXPECT_EQ(defaultJobs(1, 16 * gib, 4), 1);
  EXPECT_EQ(parseMemAvailable("MemTotal:       24000000 kB\nMemFree: 1 kB\nMemAvailable:   2097152 kB\n"),
            std::optional<std::uint64_t>(2 * gib));
  EXPECT_EQ(parseMemAvailable("MemTotal: 1 kB\n"), std::nullopt);
  EXPECT_EQ(parseMemAvailable("MemAvailable: lots\n"), std::nullopt);
  ASSERT_TRUE(memAvailableBytes());  // Linux has had MemAvailable since 3.14
  // --help states the rule and this machine's figure.
  const CommandResult help = kdrrf("bench run --help", "/");
  EXPECT_NE(help.output.find("MemAvailable / 512 MiB"), std::string::npos) << help.output;
}

TEST(Statistics, MeanStdMedian) {
  const std::vector<double> x = {2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(mean(x), 5.0);
  EXPECT_DOUBLE_EQ(populationStd(x), 2.0);
  EXPECT_DOUBLE_EQ(median(x), 4.5);
  EXPECT_DOUBLE_EQ(median({3, 1, 2}), 2.0);
  const Summary s = summarize({54.8});
  EXPECT_EQ(s.n, 1);
  EXPECT_DOUBLE_EQ(s.std, 0.0);  // the paper's "54.8 +- 0.0"
  EXPECT_DOUBLE_EQ(s.min, 54.8);
  EXPECT_TRUE(std::isnan(summarize({}).mean));
  EXPECT_TRUE(std::isnan(median({})));
  EXPECT_EQ(meanStd(20.25, 18.94), "20.2 ± 18.9");
  EXPECT_EQ(meanStd(NAN, 0), "--");
}

// ---------------------------------------------------------------------------------------------
// Trials, keys and lines

TEST(Trials, ListIsTaskMajorPairedAndDeterministic) {
  TrialRequest request;
  request.trials = 3;
  request.first_seed = 10;
  const std::vector<Trial> trials = planTrials(findSuite("quick"), request);
  ASSERT_EQ(trials.size(), 4u * 3u * 2u);
  std::set<std::string> keys;
  for (const Trial& t : trials) keys.insert(t.key());
  EXPECT_EQ(keys.size(), trials.size());
  EXPECT_EQ(trials[0].key(), "quick/grasping/kdrrf/seed-10");
  EXPECT_EQ(trials[1].key(), "quick/grasping/dhrrt/seed-10");
  EXPECT_EQ(trials[2].key(), "quick/grasping/kdrrf/seed-11");
  // Paired: both planners of a trial index share the scene and the executor's and planner's seeds.
  EXPECT_EQ(trials[0].scene_seed, trials[1].scene_seed);
  EXPECT_EQ(trials[0].executorSeed(), trials[1].executorSeed());
  EXPECT_EQ(trials[0].plannerSeed(), trials[1].plannerSeed());
  EXPECT_NE(trials[0].plannerSeed(), trials[2].plannerSeed());
  EXPECT_NE(trials[0].plannerSeed(), trials[0].executorSeed());
  // The same request gives the same list.
  const std::vector<Trial> again = planTrials(findSuite("quick"), request);
  for (size_t i = 0; i < trials.size(); ++i) EXPECT_EQ(trials[i].fingerprint(), again[i].fingerprint());
}

TEST(Trials, RequestSelectsAndOverrides) {
  TrialRequest request;
  request.tasks = {"sorting-goals", "grasping"};  // suite order whatever the order given
  request.planners = {"dhrrt", "dhrrt"};
  request.trials = 1;
  request.budget_scale = 0.5;
  request.params = {"controls=7"};
  const std::vector<Trial> trials = planTrials(findSuite("quick"), request);
  ASSERT_EQ(trials.size(), 2u);
  EXPECT_EQ(trials[0].task, "grasping");
  EXPECT_EQ(trials[1].task, "sorting-goals");
  EXPECT_DOUBLE_EQ(trials[0].budget_s, 10.0);
  EXPECT_EQ(trials[0].params.integer("controls"), 7);

  TrialRequest plain = request;
  plain.params.clear();
  EXPECT_NE(planTrials(findSuite("quick"), plain)[0].fingerprint(), trials[0].fingerprint());

  TrialRequest bad = request;
  bad.params = {"no_such_param=1"};
  EXPECT_THROW(planTrials(findSuite("quick"), bad), ParamError);
  bad = request;
  bad.budget_scale = 0;
  EXPECT_THROW(planTrials(findSuite("quick"), bad), std::invalid_argument);
  EXPECT_THROW(findSuite("nope"), std::invalid_argument);
}

TEST(Trials, RealSuiteEmulatesTheRobot) {
  const std::vector<Trial> trials = planTrials(findSuite("real"), {});
  ASSERT_EQ(trials.size(), 4u * 10u * 5u);  // kdrrf, kdrrf-uniform, dhrrt and the two guided presets
  for (const Trial& t : trials) {
    EXPECT_DOUBLE_EQ(t.params.real("max_linear_speed"), 0.1);
    EXPECT_TRUE(t.perturbation.any());
    EXPECT_EQ(t.scene.setup, "real");
    EXPECT_DOUBLE_EQ(t.budget_s, t.task == "sorting-goals" ? 180 : 60);
  }
  const std::vector<Trial> sim = planTrials(findSuite("sim"), {});
  EXPECT_EQ(sim.size(), 4u * 100u * 5u);
  EXPECT_FALSE(sim.front().perturbation.any());
}

TEST(ResultLine, RoundTripsThroughParseRecord) {
  const Trial trial = quickTrials().front();
  const json line = fakeLine(trial, true, 3.5, 12);
  EXPECT_EQ(line.count("trajectory"), 0u);
  const TrialRecord r = parseRecord(json::parse(line.dump()));
  EXPECT_EQ(r.key, trial.key());
  EXPECT_EQ(r.config, trial.fingerprint());
  EXPECT_EQ(r.task, "grasping");
  EXPECT_EQ(r.planner, "kdrrf");
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.outcome, "goal");
  EXPECT_DOUBLE_EQ(r.planning_time_s, 3.5);
  EXPECT_EQ(r.num_actions, 12);
  EXPECT_EQ(r.scene_seed, trial.scene_seed);
  EXPECT_DOUBLE_EQ(r.budget_s, 20);
  EXPECT_EQ(r.params["trees"], 5);
  EXPECT_EQ(r.scene_objects, 4);
  EXPECT_EQ(r.scene_classes, 0);  // grasping: classes do not matter
  EXPECT_DOUBLE_EQ(r.object_travel_m, 0.1 + 0.004 * 12);
  EXPECT_DOUBLE_EQ(r.least_object_travel_m, 0.05);

  const TrialRecord e = parseRecord(errorLine(trial, "boom", {1, 1}, {"h", "c", 1}));
  EXPECT_FALSE(e.success);
  EXPECT_EQ(e.outcome, kErrorOutcome);
  EXPECT_TRUE(std::isnan(e.heuristic_start));
  EXPECT_TRUE(std::isnan(e.object_travel_m));
  EXPECT_TRUE(std::isnan(e.least_object_travel_m));

  json missing = line;
  missing.erase("num_actions");
  EXPECT_THROW(parseRecord(missing), RecordError);
  json wrong = line;
  wrong["success"] = "yes";
  EXPECT_THROW(parseRecord(wrong), RecordError);
}

// ---------------------------------------------------------------------------------------------
// Results files: torn lines, resume, appends

TEST(ResultsFile, ParsesWholeLinesAndSpotsATornLastLine) {
  const std::string a = R"({"a":1})", b = R"({"b":2})";
  ResultsText t = parseResultsText(a + "\n\n" + b + "\n", "f");
  EXPECT_EQ(t.lines.size(), 2u);
  EXPECT_TRUE(t.torn.empty());
  EXPECT_FALSE(t.missing_newline);

  t = parseResultsText(a + "\n" + b + "\n" + R"({"c":)", "f");
  EXPECT_EQ(t.lines.size(), 2u);
  EXPECT_EQ(t.torn, R"({"c":)");
  EXPECT_EQ(t.kept_bytes, a.size() + b.size() + 2);

  t = parseResultsText(a + "\n" + b, "f");  // whole, but the newline is missing
  EXPECT_EQ(t.lines.size(), 2u);
  EXPECT_TRUE(t.torn.empty());
  EXPECT_TRUE(t.missing_newline);

  EXPECT_THROW(parseResultsText(a + "\nnot json\n" + b + "\n", "f"), ResultsFileError);
  EXPECT_TRUE(parseResultsText("", "f").lines.empty());
}

TEST(ResultsFile, RepairCutsTheTornLineAndAppendsWholeLines) {
  TempDir dir;
  const std::string path = dir / "r.jsonl";
  EXPECT_TRUE(repairResultsFile(path).lines.empty());  // no file yet
  writeText(path, "{\"a\":1}\n{\"b\":2}\n{\"c\":3,\"d");
  const ResultsText r = repairResultsFile(path);
  EXPECT_EQ(r.lines.size(), 2u);
  EXPECT_FALSE(r.torn.empty());
  EXPECT_EQ(readText(path), "{\"a\":1}\n{\"b\":2}\n");

  writeText(path, "{\"a\":1}");
  repairResultsFile(path);
  EXPECT_EQ(readText(path), "{\"a\":1}\n");

  // Many threads appending at once: every line whole.
  {
    ResultsAppender out(path);
    std::vector<std::thread> threads;
    for (int k = 0; k < 4; ++k)
      threads.emplace_back([&out, k] {
        for (int i = 0; i < 50; ++i) out.append({{"thread", k}, {"i", i}, {"pad", std::string(500, 'x')}});
      });
    for (std::thread& t : threads) t.join();
  }
  const ResultsText all = readResultsFile(path);
  EXPECT_TRUE(all.torn.empty());
  EXPECT_EQ(all.lines.size(), 1u + 200u);
}

// ---------------------------------------------------------------------------------------------
// Merge

TEST(Merge, DedupesSortsAndRefusesConflicts) {
  const std::vector<Trial> trials = quickTrials();
  std::vector<json> lines;
  for (size_t i = 0; i < trials.size(); ++i) lines.push_back(fakeLine(trials[i], i % 3 != 0, 1.0 + i, 5 + i));
  // Two shards, given in reverse order, plus the first shard again.
  NamedLines odd{"odd", {}}, even{"even", {}};
  for (size_t i = 0; i < lines.size(); ++i) (i % 2 ? odd : even).lines.push_back(lines[i]);
  const std::vector<json> merged = mergeLines({odd, even, odd});
  ASSERT_EQ(merged.size(), lines.size());
  for (size_t i = 1; i < merged.size(); ++i) EXPECT_FALSE(lineBefore(merged[i], merged[i - 1]));
  std::set<std::string> keys;
  for (const json& l : merged) keys.insert(l["key"].get<std::string>());
  EXPECT_EQ(keys.size(), lines.size());
  EXPECT_EQ(merged.front()["task"], "grasping");
  EXPECT_EQ(merged.front()["planner"], "kdrrf");  // planner registry order
  EXPECT_EQ(merged.back()["task"], "sorting-goals");

  NamedLines other{"other", {fakeLine(trials[0], true, 99.0, 1)}};
  EXPECT_THROW(mergeLines({even, other}), MergeConflict);
  NamedLines broken{"broken", {json{{"format", "kdrrf-bench/1"}}}};
  EXPECT_THROW(mergeLines({broken}), RecordError);
}

// A camera trial is a row of its own (@camera), as a full-executor trial is (@full): its key says
// so, and a Gaussian and a camera line of one trial merge into two rows, also from files whose
// camera lines were keyed like the Gaussian ones (builds before 2026-12-17).
TEST(Merge, KeepsCameraAndGaussianTrialsApart) {
  Trial trial = quickTrials().front();
  const json gaussian = fakeLine(trial, true, 1.0, 5);
  trial.perception = "camera";
  const std::string label = trial.variant.empty() ? trial.planner : trial.variant;
  EXPECT_EQ(trial.key(), trialKey(trial.suite, trial.task, label + "@camera", trial.scene_seed));
  EXPECT_EQ(gaussian["key"], trialKey(trial.suite, trial.task, label, trial.scene_seed));
  json camera = fakeLine(trial, true, 2.0, 7);
  camera["perception"] = {{"observations", 3}, {"sightings", 30}, {"detected", 27}, {"occluded", 2},
                          {"missed_occluded", 2}, {"error_mm", {{"median", 0.7}, {"p90", 1.8}}},
                          {"error_deg", {{"median", 0.05}, {"p90", 0.3}}},
                          {"observe_ms", {{"median", 350.0}, {"max", 420.0}}}};
  json old_camera = camera;
  old_camera["key"] = gaussian["key"];
  for (const json& c : {camera, old_camera}) {
    const std::vector<json> merged = mergeLines({{"gaussian", {gaussian}}, {"camera", {c}}});
    ASSERT_EQ(merged.size(), 2u);
    std::set<std::string> labels;
    for (const json& l : merged) labels.insert(parseRecord(l).label());
    EXPECT_EQ(labels, (std::set<std::string>{"kdrrf", "kdrrf@camera"}));
  }
  // A camera option is a row of its own too, named by its --perception name.
  trial.perception = "camera+predict";
  EXPECT_EQ(trial.key(), trialKey(trial.suite, trial.task, label + "@camera+predict", trial.scene_seed));
  json predicted = camera;
  predicted["key"] = trial.key();
  predicted["perception_mode"] = "camera+predict";
  EXPECT_EQ(parseRecord(predicted).label(), "kdrrf@camera+predict");
  EXPECT_EQ(mergeLines({{"camera", {camera}}, {"predicted", {predicted}}}).size(), 2u);
  predicted["perception_mode"] = "gaussian";
  EXPECT_THROW(parseRecord(predicted), RecordError);
}

// --friction-cone elliptic, --robot-friction: the scenes' cone is part of the trial's settings and its key, so an
// elliptic line is a row of its own beside the pyramidal one; the pyramidal trial's fingerprint is
// the one written before the option existed (no "friction_cone" in its settings).
TEST(Merge, KeepsEllipticAndPyramidalTrialsApart) {
  TrialRequest request;
  request.trials = 1;
  const Trial pyramidal = planTrials(findSuite("quick"), request).front();
  request.friction_cone = FrictionCone::Elliptic;
  const Trial elliptic = planTrials(findSuite("quick"), request).front();
  EXPECT_EQ(pyramidal.scene.friction_cone, FrictionCone::Pyramidal);
  EXPECT_EQ(elliptic.scene.friction_cone, FrictionCone::Elliptic);
  EXPECT_FALSE(pyramidal.settings()["scene"].contains("friction_cone"));
  EXPECT_EQ(elliptic.settings()["scene"]["friction_cone"], "elliptic");
  EXPECT_NE(pyramidal.fingerprint(), elliptic.fingerprint());
  EXPECT_EQ(elliptic.key(), trialKey(pyramidal.suite, pyramidal.task, pyramidal.planner + "@elliptic",
                                     pyramidal.scene_seed));
  // The scene the trial generates has the cone, on the same layout.
  const Scene a = generateScene(pyramidal.task, pyramidal.scene_seed, pyramidal.scene);
  const Scene b = generateScene(elliptic.task, elliptic.scene_seed, elliptic.scene);
  EXPECT_EQ(b.physics.friction_cone, FrictionCone::Elliptic);
  EXPECT_EQ(a.objects, b.objects);
  const json p = fakeLine(pyramidal, true, 1.0, 5), e = fakeLine(elliptic, true, 2.0, 7);
  EXPECT_EQ(parseRecord(p).label(), pyramidal.planner);
  EXPECT_EQ(parseRecord(e).label(), pyramidal.planner + "@elliptic");
  EXPECT_EQ(mergeLines({{"p", {p}}, {"e", {e}}}).size(), 2u);
  json bad = e;
  bad["scene"]["friction_cone"] = "round";
  EXPECT_THROW(parseRecord(bad), RecordError);
  // --robot-friction likewise, after the cone in the key.
  request.robot_friction = 0.5;
  const Trial both = planTrials(findSuite("quick"), request).front();
  EXPECT_EQ(both.settings()["scene"]["robot_friction"], 0.5);
  EXPECT_EQ(both.key(), trialKey(pyramidal.suite, pyramidal.task, pyramidal.planner + "@elliptic@robot-mu0.5",
                                 pyramidal.scene_seed));
  EXPECT_EQ(generateScene(both.task, both.scene_seed, both.scene).physics.robot_friction, 0.5);
  const json r = fakeLine(both, true, 2.0, 7);
  EXPECT_EQ(parseRecord(r).label(), pyramidal.planner + "@elliptic@robot-mu0.5");
  bad = r;
  bad["scene"]["robot_friction"] = -1;
  EXPECT_THROW(parseRecord(bad), RecordError);
}

// ---------------------------------------------------------------------------------------------
// Report, plot, OMPL log

std::vector<TrialRecord> fakeRecords() {
  std::vector<TrialRecord> records;
  const std::vector<Trial> trials = quickTrials(4);
  for (size_t i = 0; i < trials.size(); ++i)
    records.push_back(parseRecord(fakeLine(trials[i], i % 4 != 3, 2.0 + i % 5, 10 + i % 7)));
  return records;
}

TEST(Report, PaperLayoutWithThePaperBeside) {
  const std::vector<TrialRecord> records = fakeRecords();
  const std::vector<GroupSummary> groups = summarizeGroups(records);
  ASSERT_EQ(groups.size(), 8u);  // 4 tasks x 2 planners
  EXPECT_EQ(groups[0].task, "grasping");
  EXPECT_EQ(groups[0].trials, 4);
  EXPECT_EQ(groups[0].scene, "sim, N = 4");
  EXPECT_EQ(groups[4].task, "sorting");
  EXPECT_EQ(groups[4].scene, "sim, N = 4, L = 2");
  const std::string md = markdownReport(groups);
  EXPECT_NE(md.find("| Success |"), std::string::npos);
  // Each row's k / n and mean ± std, computed here from the records themselves.
  for (const GroupSummary& g : groups) {
    int n = 0, k = 0;
    std::vector<double> times;
    for (const TrialRecord& r : records) {
      if (r.task != g.task || r.planner != g.planner) continue;
      ++n;
      if (r.success) ++k, times.push_back(r.planning_time_s);
    }
    double mean = 0, var = 0;
    for (double t : times) mean += t / times.size();
    for (double t : times) var += (t - mean) * (t - mean) / times.size();
    EXPECT_EQ(g.trials, n);
    EXPECT_EQ(g.successes, k);
    const std::string row = fmt::format("| {} | {} | {} | ", g.task, g.planner, g.scene);
    const size_t at = md.find(row);
    ASSERT_NE(at, std::string::npos) << row;
    const std::string line = md.substr(at, md.find('\n', at) - at);
    EXPECT_NE(line.find(fmt::format("| {} / {} (", k, n)), std::string::npos) << line;
    EXPECT_NE(line.find(fmt::format("| {:.1f} ± {:.1f} [", mean, std::sqrt(var))), std::string::npos) << line;
  }
  // The motion table's travel columns: per run over the successes, and per action over their actions.
  const size_t motion = md.find("Object travel per action (mm)");
  ASSERT_NE(motion, std::string::npos);
  for (const GroupSummary& g : groups) {
    int k = 0, actions = 0;
    double travel = 0;
    for (const TrialRecord& r : records)
      if (r.task == g.task && r.planner == g.planner && r.success) ++k, actions += r.num_actions, travel += r.object_travel_m;
    if (k == 0) continue;
    const size_t at = md.find(fmt::format("| {} | {} | ", g.task, g.planner), motion);
    ASSERT_NE(at, std::string::npos);
    const std::string line = md.substr(at, md.find('\n', at) - at);
    EXPECT_NE(line.find(fmt::format("| {:.2f} | 0.05 | {:.1f} |", travel / k, 1000 * travel / actions)), std::string::npos)
        << line;
  }
  EXPECT_NE(md.find("96 / 100"), std::string::npos);      // Table I, kdRRF grasping
  EXPECT_NE(md.find("215.3 ± 52.4"), std::string::npos);  // Table I, dhRRT sorting with goals
  // What the trials were, and kdRRF against dhRRT on every task.
  EXPECT_NE(md.find("Trials: 32 in all, 4 per cell; scene seeds 1–4"), std::string::npos);
  EXPECT_NE(md.find("cpu model (host), 1 job"), std::string::npos);
  EXPECT_NE(md.find(std::string("kdrrf ") + kVersion), std::string::npos);
  for (const char* task : {"grasping", "relocating", "sorting", "sorting-goals"})
    EXPECT_NE(md.find(fmt::format("| {} | kdrrf vs dhrrt |", task)), std::string::npos) << task;
  const std::string csv = csvReport(groups);
  EXPECT_EQ(splitLines(csv).size(), 1u + groups.size());
  EXPECT_EQ(csv.rfind("suite,task,planner,", 0), 0u);
  // Fields of a CSV line; a quoted field may hold commas.
  const auto columns = [](const std::string& line) {
    int n = 1;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') quoted = !quoted;
      if (c == ',' && !quoted) ++n;
    }
    return n;
  };
  for (const std::string& line : splitLines(csv)) EXPECT_EQ(columns(line), columns(splitLines(csv)[0])) << line;

  const PaperFigures* t2 = paperFigures("II", "sorting-goals", "dhrrt");
  ASSERT_NE(t2, nullptr);
  EXPECT_EQ(t2->successes, 0);
  EXPECT_FALSE(t2->time_s.has_value());
  EXPECT_EQ(paperFigures("I", "grasping", "kdrrf-uniform"), nullptr);
}

// The ablation suite: kdrrf-guided and one variant per ingredient, each a change of the full
// configuration's parameters; a variant that changes nothing on a task is not run there.
// Lines of --perception camera trials carry their perception figures: they are rows of their own
// ("@camera") with a perception table whose figures are the lines' own, pooled as documented.
TEST(Compare, PairsTrialsByKeyAndSplitsDecisionsFromSpeed) {
  // Before: three trials per group, planning 2, 4 and 6 s. After: the same trials and one more seed
  // per group; the first group's seed-1 trial is left out, so it is in "before" only.
  const std::vector<Trial> three = quickTrials(3), four = quickTrials(4);
  std::vector<TrialRecord> before, after;
  for (const Trial& t : three) before.push_back(parseRecord(fakeLine(t, true, 2.0 * t.index + 2.0, 10)));
  const std::string first_group = three.front().task + "/" + three.front().planner;
  int left_out = 0;
  for (const Trial& t : four) {
    const bool first = t.task + "/" + t.planner == first_group;
    if (first && t.index == 0) {
      ++left_out;
      continue;
    }
    const double was = 2.0 * t.index + 2.0;
    if (first && t.index == 1) {
      after.push_back(parseRecord(fakeLine(t, true, 2 * was, 12)));  // other decisions, and slower
    } else if (first && t.index == 2) {
      after.push_back(parseRecord(fakeLine(t, false, was, 10)));  // the budget ended it
    } else {
      after.push_back(parseRecord(fakeLine(t, true, was / 2, 10)));  // the same run, twice as fast
    }
  }
  ASSERT_EQ(left_out, 1);
  const PairedComparison c = compareRuns(before, after);
  const size_t groups = four.size() / 4;
  ASSERT_EQ(c.groups.size(), groups);
  EXPECT_EQ(c.only_before, 1);
  EXPECT_EQ(c.only_after, static_cast<int>(groups));  // seed 4 of every group
  for (const PairedGroup& g : c.groups) {
    if (g.task + "/" + g.label == first_group) {
      // Seeds 2 and 3 pair up: one took other decisions, the other failed after (no time pair).
      EXPECT_EQ(g.pairs, 2);
      EXPECT_EQ(g.same_decisions, 0);
      EXPECT_EQ(g.success_before, 2);
      EXPECT_EQ(g.success_after, 1);
      ASSERT_EQ(g.time_before_s.size(), 1u);
      EXPECT_DOUBLE_EQ(g.ratio_median, 2.0);
      EXPECT_DOUBLE_EQ(g.ratio_total, 2.0);
      EXPECT_TRUE(std::isnan(g.ratio_same_median));  // no pair took the same decisions
    } else {
      EXPECT_EQ(g.pairs, 3);
      EXPECT_EQ(g.same_decisions, 3);
      EXPECT_EQ(g.success_after, 3);
      EXPECT_DOUBLE_EQ(g.ratio_median, 0.5);
      EXPECT_DOUBLE_EQ(g.ratio_median_ci.lo, 0.5);
      EXPECT_DOUBLE_EQ(g.ratio_median_ci.hi, 0.5);
      EXPECT_DOUBLE_EQ(g.ratio_total, 0.5);
      EXPECT_DOUBLE_EQ(g.ratio_same_median, 0.5);
      // Three pairs, all faster after: W+ = 0, the one assignment of 8 at that end.
      EXPECT_DOUBLE_EQ(g.time_test.w_plus, 0.0);
      EXPECT_DOUBLE_EQ(g.time_test.p, 0.25);
    }
  }
  const std::string md = pairedMarkdown(c, "a.jsonl", "b.jsonl");
  EXPECT_NE(md.find("### a.jsonl (before) against b.jsonl (after)"), std::string::npos) << md;
  EXPECT_NE(md.find("| 3 | 3 | 3 → 3 | 4.0 / 2.0 | 0.50 [0.50, 0.50] | 0.50 | 0.50 | 0.250 | 10.0 / 10.0 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("1 only in the first, " + std::to_string(groups) + " only in the second"), std::string::npos) << md;

  // Nothing in common: an error, not an empty table.
  const std::vector<TrialRecord> lone = {before.front()};
  EXPECT_THROW(compareRuns(lone, std::vector<TrialRecord>(after.begin(), after.begin() + 1)), std::runtime_error);
}

TEST(Report, CameraTrialsGetAPerceptionTable) {
  const std::vector<Trial> trials = quickTrials(2);
  std::vector<TrialRecord> records;
  int camera = 0;
  for (const Trial& t : trials) {
    if (t.task != "grasping") continue;
    json line = fakeLine(t, true, 3.0, 12);
    records.push_back(parseRecord(line));  // the same trial with Gaussian noise: its own row
    PerceptionStats st;
    st.observations = 10, st.sightings = 40, st.detected = 30 + camera, st.occluded = 6, st.missed_occluded = 4;
    st.error_mm_median = 0.1 * (camera + 1), st.error_mm_p90 = 0.5, st.error_deg_median = 0.02, st.error_deg_p90 = 0.1;
    st.observe_ms_median = 150 + 10 * camera, st.observe_ms_max = 300 + camera;
    line["perception"] = toJson(st);
    if (camera == 0) line["success_true"] = false;  // a goal seen on a stale pose, not true
    records.push_back(parseRecord(line));
    ++camera;
  }
  ASSERT_EQ(camera, 4);  // 2 planners x 2 trials
  EXPECT_EQ(records[1].label(), records[0].label() + "@camera");
  ASSERT_TRUE(records[1].perception);
  EXPECT_EQ(records[1].perception->detected, 30);
  const std::vector<GroupSummary> groups = summarizeGroups(records);
  const GroupSummary* kdrrf_camera = nullptr;
  for (const GroupSummary& g : groups)
    if (g.planner == "kdrrf@camera") kdrrf_camera = &g;
  ASSERT_NE(kdrrf_camera, nullptr);
  EXPECT_EQ(kdrrf_camera->perception.trials, 2);
  EXPECT_EQ(kdrrf_camera->perception.sightings, 80);
  const std::string md = markdownReport(groups);
  EXPECT_NE(md.find("| Observations | Detected |"), std::string::npos) << md;
  // kdrrf's camera trials are the loop's lines 0 and 2 (the list is trial-major, then planner):
  // detected 30 and 32 of 40 -> 62 / 80 = 77.5 %, 12 / 80 occluded, 8 of the 18 misses, error
  // medians 0.1 and 0.3 -> 0.20 mm, observation medians 150 and 170 -> 160 ms, the largest 302 ms.
  EXPECT_NE(md.find("| grasping | kdrrf@camera | 2 | 2 / 1 | 20 | 77.5 % | 15.0 % | 44.4 % | 0.20 / 0.50 | 0.020 / 0.100 | 160 / 302 |"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("| grasping | kdrrf | 2 | 2 / 2 | 20 |"), std::string::npos);  // Gaussian rows have no perception row

  json bad = fakeLine(trials[0], true, 3.0, 12);
  bad["perception"] = toJson(PerceptionStats{});
  bad["perception"]["error_mm"].erase("p90");
  try {
    parseRecord(bad);
    ADD_FAILURE() << "no error for a perception block without error_mm.p90";
  } catch (const RecordError& e) {
    EXPECT_NE(std::string(e.what()).find("perception.error_mm.p90"), std::string::npos) << e.what();
  }
}

TEST(Ablation, OneIngredientOffPerRow) {
  const Suite& suite = findSuite("ablation");
  TrialRequest request;
  request.trials = 1;
  const std::vector<Trial> trials = planTrials(suite, request);
  std::map<std::string, std::map<std::string, const Trial*>> by_task;  // task -> label -> trial
  for (const Trial& t : trials) {
    EXPECT_EQ(t.planner, "kdrrf-guided");
    by_task[t.task][t.variant.empty() ? t.planner : t.variant] = &t;
  }
  ASSERT_EQ(by_task.size(), 4u);
  for (const auto& [task, rows] : by_task) {
    const json full = rows.at("kdrrf-guided")->params.toJson();
    const json faithful = plannerParams("kdrrf", task).toJson();
    EXPECT_EQ(rows.at("no-transit")->params.toJson()["transit"], false);
    EXPECT_EQ(rows.at("no-transit")->params.toJson()["trees"], 1);
    EXPECT_EQ(rows.at("two-trees")->params.toJson()["trees"], 2);
    EXPECT_EQ(rows.at("uniform-roots")->params.toJson()["root_selection"], "uniform");
    // The paper's stretch differs from ours on every task: e^x against x^2, and the reverse.
    EXPECT_EQ(rows.at("paper-stretch")->params.toJson()["stretch"], faithful["stretch"]) << task;
    EXPECT_NE(full["stretch"], faithful["stretch"]) << task;
    EXPECT_EQ(rows.at("plain-q_rand")->params.toJson()["rand_object_selection"], "uniform");
    // Steering is on for sorting with goals only, so its row exists there only.
    EXPECT_EQ(rows.count("no-steering"), task == "sorting-goals" ? 1u : 0u) << task;
    // Roots behind their object are off in relocating, so that row is not run there.
    EXPECT_EQ(rows.count("uniform-bearing"), task == "relocating" ? 0u : 1u) << task;
    for (const auto& [label, trial] : rows) {
      // Each variant differs from the full configuration in its own parameters only.
      const json p = trial->params.toJson();
      const SuiteVariant* v = findVariant(suite, label);
      for (const auto& [name, value] : p.items()) {
        if (value == full[name]) continue;
        ASSERT_NE(v, nullptr) << label;
        const bool own = std::any_of(v->params.begin(), v->params.end(), [&](const std::string& a) {
                           return a.rfind(name + "=", 0) == 0;
                         }) || std::count(v->reference_params.begin(), v->reference_params.end(), name) > 0;
        EXPECT_TRUE(own) << label << " changes " << name;
      }
      EXPECT_EQ(trial->key(), trialKey("ablation", task, label, 1));
    }
  }
  TrialRequest variant_elsewhere;
  variant_elsewhere.planners = {"no-transit"};  // a variant of the ablation suite only
  EXPECT_THROW(planTrials(findSuite("sim"), variant_elsewhere), std::invalid_argument);

  // The report's ablation table: a row per ingredient and task, the skipped ones said to be so.
  std::vector<TrialRecord> records;
  for (const Trial& t : trials) {
    const bool off = !t.variant.empty();
    records.push_back(parseRecord(fakeLine(t, true, off ? 6.0 : 4.0, off ? 30 : 20)));
  }
  const std::string md = markdownReport(summarizeGroups(records));
  EXPECT_NE(md.find("| Switched off |"), std::string::npos);
  EXPECT_NE(md.find("| relocating | gradient-guided q_rand | 1 / 1 → 1 / 1 | 4.0 → 6.0 | +2.0 |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| grasping | steered controls | same configuration as kdrrf-guided on this task"),
            std::string::npos);
}

TEST(SuccessPlot, CurveIsTheFractionSolvedWithinT) {
  std::vector<TrialRecord> group(4);
  // Judged on the true state: trial 2 saw its goal (success) but missed it in truth.
  group[0].success_true = true, group[0].planning_time_s = 2;
  group[1].success_true = true, group[1].planning_time_s = 5;
  group[2].success = true, group[2].success_true = false, group[2].planning_time_s = 10;
  group[3].success_true = true, group[3].planning_time_s = 5;
  const auto curve = successCurve(group, 10);
  const auto at = [&](double t) {
    double f = 0;
    for (const auto& [x, y] : curve)
      if (x <= t) f = y;
    return f;
  };
  EXPECT_DOUBLE_EQ(curve.front().first, 0);
  EXPECT_DOUBLE_EQ(curve.back().first, 10);
  EXPECT_DOUBLE_EQ(at(1), 0.0);
  EXPECT_DOUBLE_EQ(at(3), 0.25);
  EXPECT_DOUBLE_EQ(at(10), 0.75);
  const std::string svg = successPlotSvg(fakeRecords());
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  size_t lines = 0;
  for (size_t at_ = 0; (at_ = svg.find("stroke-width=\"2\"", at_)) != std::string::npos; ++at_) ++lines;
  EXPECT_EQ(lines, 8u);  // one line per planner and task
  EXPECT_NE(svg.find("dhrrt"), std::string::npos);
}

TEST(OmplLog, FollowsTheLogfileGrammar) {
  const std::vector<OmplExperiment> experiments = omplExperiments(fakeRecords());
  ASSERT_EQ(experiments.size(), 4u);
  EXPECT_EQ(experiments[0].name, "quick-grasping");
  const std::string log = omplLog(experiments[0]);
  const OmplLogSummary s = readOmplLog(log);
  EXPECT_EQ(s.experiment, "quick-grasping");
  EXPECT_EQ(s.planners, 2);
  EXPECT_EQ(s.runs.at("kdrrf"), 4);
  EXPECT_EQ(s.runs.at("dhrrt"), 4);
  ASSERT_GE(s.properties.size(), 4u);
  EXPECT_EQ(s.properties[0], "time REAL");
  EXPECT_EQ(s.properties[1], "solved BOOLEAN");
  EXPECT_NE(log.find("num_actions INTEGER\n"), std::string::npos);
  EXPECT_NE(log.find("num_transit_motions INTEGER\n"), std::string::npos);
  EXPECT_NE(log.find("\n20 seconds per run\n"), std::string::npos);
  EXPECT_NE(log.find("\n4 runs per planner\n"), std::string::npos);
  EXPECT_NE(log.find("\noutcome|goal|budget|"), std::string::npos);
  // The first run of kdrrf: solved, time 2.
  EXPECT_NE(log.find("\n2; 1; 0; 10; "), std::string::npos);

  // Two parameter sets of one planner: two configurations with distinct names.
  std::vector<TrialRecord> records = experiments[0].records;
  records.back().params["controls"] = 9;
  const OmplLogSummary two = readOmplLog(omplLog({"x", records}));
  EXPECT_EQ(two.planners, 3);
}

// kdrrf/version.h is generated from project(VERSION); the changelog has an entry for it.
TEST(Version, IsTheCMakeProjectsAndHasAChangelogEntry) {
  const std::string cmake = readText(KDRRF_SOURCE_DIR "/CMakeLists.txt");
  EXPECT_NE(cmake.find(std::string("project(kdrrf VERSION ") + kVersion + " "), std::string::npos);
  const std::string changelog = readText(KDRRF_SOURCE_DIR "/CHANGELOG.md");
  EXPECT_NE(changelog.find(std::string("\n## ") + kVersion), std::string::npos)
      << "CHANGELOG.md has no '## " << kVersion << "' entry";
}

// ---------------------------------------------------------------------------------------------
// The pipeline through the CLI, tiny: 2 tasks x 2 planners x 1 trial with 10 s budgets.

std::map<std::string, json> linesByKey(const std::string& path) {
  std::map<std::string, json> out;
  for (const std::string& line : splitLines(readText(path))) {
    const json j = json::parse(line);  // throws on a torn line
    EXPECT_TRUE(out.emplace(j.at("key").get<std::string>(), j).second) << "duplicate key";
  }
  return out;
}

// SIGKILL (no handler runs, a line may be torn) in the middle of a suite, then the same command
// again: it resumes, and the file ends with the uninterrupted run's trials, each once, every line
// whole, the same decisions for each (budgets five times the suite's: no budget cuts these trials).
TEST(BenchCli, ResumesAfterSigkillWithEveryTrialOnce) {
  TempDir dir;
  const std::string run = "bench run --suite quick --tasks grasping --trials 3 --jobs 2 --budget-scale 5 ";
  const pid_t pid = spawnKdrrf(run + "-o killed.jsonl", dir / "");
  bool some = false;
  for (int k = 0; k < 6000 && !some; ++k) {
    some = splitLines(readText(dir / "killed.jsonl")).size() >= 2;
    if (!some) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(some) << readText(dir / "out.txt");
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  const int status = waitFor(pid, 30);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  const std::string left = readText(dir / "killed.jsonl");
  const size_t before = static_cast<size_t>(std::count(left.begin(), left.end(), '\n'));  // whole lines
  ASSERT_LT(before, 6u) << "the suite ended before it was killed: the test killed nothing";

  const CommandResult resumed = kdrrf(run + "-o killed.jsonl", dir / "");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find(fmt::format("{} already in", before)), std::string::npos) << resumed.output;
  ASSERT_EQ(kdrrf(run + "-o whole.jsonl", dir / "").exit_code, 0);
  const std::map<std::string, json> killed = linesByKey(dir / "killed.jsonl"), whole = linesByKey(dir / "whole.jsonl");
  ASSERT_EQ(killed.size(), 6u);
  ASSERT_EQ(whole.size(), 6u);
  for (const auto& [key, line] : whole) {
    ASSERT_TRUE(killed.count(key)) << key;
    const json& k = killed.at(key);
    EXPECT_EQ(k.at("outcome"), line.at("outcome")) << key;
    EXPECT_EQ(k.at("num_actions"), line.at("num_actions")) << key;
    EXPECT_EQ(k.at("num_cycles"), line.at("num_cycles")) << key;
    EXPECT_EQ(k.at("heuristic_final"), line.at("heuristic_final")) << key;
  }
}

TEST(BenchCli, RunResumeRepairShardMergeReportExport) {
  TempDir dir;
  // Budgets of 100 s: these four-object trials reach their goal in seconds, so no budget cuts them
  // even on a busy machine, and every run of a trial is the same run.
  const std::string run = "bench run --suite quick --tasks grasping,sorting --trials 1 --jobs 2 --budget-scale 5 ";

  // Run: one line per trial, with the fields the format promises.
  CommandResult r = kdrrf(run + "-o results.jsonl", dir / "");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::map<std::string, json> lines = linesByKey(dir / "results.jsonl");
  const std::set<std::string> expected_keys = {"quick/grasping/kdrrf/seed-1", "quick/grasping/dhrrt/seed-1",
                                               "quick/sorting/kdrrf/seed-1", "quick/sorting/dhrrt/seed-1"};
  std::set<std::string> keys;
  for (const auto& [key, line] : lines) {
    keys.insert(key);
    for (const char* field :
         {"suite", "task", "planner", "trial", "scene_seed", "success", "success_true", "outcome", "planning_time_s",
          "num_actions",
          "num_transit_motions", "num_cycles", "budget_s", "ee_path_length_m", "heuristic_start", "heuristic_final",
          "params", "perturbation", "config", "scene_objects", "wall_time_s", "cpu_time_s"})
      EXPECT_TRUE(line.contains(field)) << key << " lacks " << field;
    EXPECT_FALSE(line.contains("trajectory"));
    EXPECT_DOUBLE_EQ(line["budget_s"].get<double>(), 100.0);
    EXPECT_EQ(line["outcome"], "goal") << key;
    EXPECT_NE(line["outcome"], "error") << line["message"];
  }
  EXPECT_EQ(keys, expected_keys);

  // Resume: nothing left to run.
  r = kdrrf(run + "-o results.jsonl", dir / "");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("4 already in results.jsonl, 0 to run"), std::string::npos) << r.output;
  EXPECT_EQ(splitLines(readText(dir / "results.jsonl")).size(), 4u);

  // Other settings under the same keys are refused.
  r = kdrrf("bench run --suite quick --tasks grasping,sorting --trials 1 --jobs 2 -o results.jsonl", dir / "");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("other settings"), std::string::npos) << r.output;

  // A crash mid-write: the last line torn. Resuming cuts it off and runs that trial again.
  std::vector<std::string> text = splitLines(readText(dir / "results.jsonl"));
  const std::string last = text.back();
  text.pop_back();
  std::string torn;
  for (const std::string& l : text) torn += l + "\n";
  writeText(dir / "results.jsonl", torn + last.substr(0, last.size() / 2));
  r = kdrrf(run + "-o results.jsonl", dir / "");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("torn last line"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 to run"), std::string::npos) << r.output;
  lines = linesByKey(dir / "results.jsonl");
  keys.clear();
  for (const auto& [key, line] : lines) keys.insert(key);
  EXPECT_EQ(keys, expected_keys);

  // Shards 1/2 and 2/2, merged: the same trials with the same results (every run reached its goal).
  ASSERT_EQ(kdrrf(run + "--shard 1/2 -o shard1.jsonl", dir / "").exit_code, 0);
  ASSERT_EQ(kdrrf(run + "--shard 2/2 -o shard2.jsonl", dir / "").exit_code, 0);
  EXPECT_EQ(linesByKey(dir / "shard1.jsonl").size(), 2u);
  r = kdrrf("bench merge shard2.jsonl shard1.jsonl -o merged.jsonl", dir / "");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::map<std::string, json> merged = linesByKey(dir / "merged.jsonl");
  ASSERT_EQ(merged.size(), lines.size());
  int compared = 0;
  for (const auto& [key, line] : lines) {
    ASSERT_TRUE(merged.count(key)) << key;
    const json& other = merged.at(key);
    EXPECT_EQ(other["config"], line["config"]) << key;
    EXPECT_EQ(other["scene_seed"], line["scene_seed"]);
    ASSERT_TRUE(line["success"].get<bool>() && other["success"].get<bool>()) << key;
    EXPECT_EQ(other["num_actions"], line["num_actions"]) << key;
    EXPECT_EQ(other["num_cycles"], line["num_cycles"]) << key;
    EXPECT_DOUBLE_EQ(other["heuristic_final"].get<double>(), line["heuristic_final"].get<double>()) << key;
    ++compared;
  }
  EXPECT_EQ(compared, 4);

  // Report: the table with k / n, and the plot.
  r = kdrrf("bench report merged.jsonl --plot success.svg", dir / "");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("| grasping | kdrrf |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| 1 / 1 ("), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("96 / 100"), std::string::npos) << r.output;
  const std::string svg = readText(dir / "success.svg");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("<polyline"), std::string::npos);
  r = kdrrf("bench report merged.jsonl --format csv -o table.csv", dir / "");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(splitLines(readText(dir / "table.csv")).size(), 1u + 4u);

  // Compare: the merged shards against the first run pair up trial by trial and took the same
  // decisions; files without a trial in common are refused.
  r = kdrrf("bench compare results.jsonl merged.jsonl -o compare.md", dir / "");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string comparison = readText(dir / "compare.md");
  EXPECT_NE(comparison.find("| quick | grasping | kdrrf | 1 | 1 | 1 → 1 |"), std::string::npos) << comparison;
  EXPECT_NE(comparison.find("0 only in the first, 0 only in the second"), std::string::npos) << comparison;
  r = kdrrf("bench compare shard1.jsonl shard2.jsonl", dir / "");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("shard1.jsonl and shard2.jsonl: no trial is in both"), std::string::npos) << r.output;

  // OMPL logs: one per experiment (task), each following the grammar.
  r = kdrrf("bench export-ompl merged.jsonl -o results.log", dir / "");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* task : {"grasping", "sorting"}) {
    const std::string log = readText(dir / (std::string("results.quick-") + task + ".log"));
    ASSERT_FALSE(log.empty()) << task;
    const OmplLogSummary s = readOmplLog(log);
    EXPECT_EQ(s.experiment, std::string("quick-") + task);
    EXPECT_EQ(s.planners, 2);
    EXPECT_EQ(s.runs.count("kdrrf") ? s.runs.at("kdrrf") : 0, 1);
    EXPECT_EQ(s.runs.count("dhrrt") ? s.runs.at("dhrrt") : 0, 1);
  }
}

// ---------------------------------------------------------------------------------------------
// Signals: Ctrl-C and SIGTERM stop plan and bench run with the shell's codes (130, 143), leaving
// whole files; a second Ctrl-C ends the process at once.

// Waits until `path` contains `text` (the command has reached its loop), at most 60 s.
bool waitForText(const std::string& path, const std::string& text) {
  for (int k = 0; k < 3000; ++k) {
    if (readText(path).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

TEST(Signals, StopPlanAndBenchRunWithTheShellsCodes) {
  TempDir dir;
  ASSERT_EQ(kdrrf("scene generate --task sorting-goals --seed 3 -o hard.yaml", dir / "").exit_code, 0);
  const std::string plan = "plan hard.yaml --budget 300 --no-pictures -o run.json";
  for (const auto& [signal, code] : {std::pair{SIGINT, 130}, std::pair{SIGTERM, 143}}) {
    fs::remove(dir / "run.json");
    fs::remove(dir / "out.txt");  // the marker waited for is this run's
    const pid_t pid = spawnKdrrf(plan, dir / "");
    ASSERT_TRUE(waitForText(dir / "out.txt", "Ctrl-C stops")) << readText(dir / "out.txt");  // handlers installed
    ASSERT_EQ(kill(pid, signal), 0);
    const int status = waitFor(pid, 60);
    ASSERT_NE(status, -1) << "plan did not stop";
    ASSERT_TRUE(WIFEXITED(status)) << readText(dir / "out.txt");
    EXPECT_EQ(WEXITSTATUS(status), code) << readText(dir / "out.txt");
    const json run = json::parse(readText(dir / "run.json"));  // whole
    EXPECT_EQ(run.at("outcome"), "cancelled");
  }
  // A second Ctrl-C ends it at once; whatever file is there is whole.
  {
    fs::remove(dir / "run.json");
    fs::remove(dir / "out.txt");
    const pid_t pid = spawnKdrrf(plan, dir / "");
    ASSERT_TRUE(waitForText(dir / "out.txt", "Ctrl-C stops")) << readText(dir / "out.txt");
    ASSERT_EQ(kill(pid, SIGINT), 0);
    ASSERT_EQ(kill(pid, SIGINT), 0);
    const int status = waitFor(pid, 5);
    ASSERT_NE(status, -1) << "a second Ctrl-C did not end plan at once";
    EXPECT_TRUE((WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) || (WIFEXITED(status) && WEXITSTATUS(status) == 130));
    if (fs::exists(dir / "run.json")) {
      EXPECT_NO_THROW(json::parse(readText(dir / "run.json")));
    }
  }
  // bench run: SIGTERM (Slurm's time limit) once a trial has finished drops the trials in flight
  // and keeps the finished ones' lines, whole.
  {
    fs::remove(dir / "out.txt");
    const pid_t pid =
        spawnKdrrf("bench run --suite quick --tasks grasping --trials 3 --jobs 2 --budget-scale 5 -o results.jsonl", dir / "");
    bool finished_one = false;
    for (int k = 0; k < 6000 && !finished_one; ++k) {
      const std::string text = readText(dir / "results.jsonl");
      finished_one = text.find('\n') != std::string::npos;
      if (!finished_one) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_TRUE(finished_one) << readText(dir / "out.txt");
    ASSERT_EQ(kill(pid, SIGTERM), 0);
    const int status = waitFor(pid, 60);
    ASSERT_NE(status, -1) << "bench run did not stop";
    ASSERT_TRUE(WIFEXITED(status)) << readText(dir / "out.txt");
    EXPECT_EQ(WEXITSTATUS(status), 143) << readText(dir / "out.txt");
    EXPECT_NE(readText(dir / "out.txt").find("interrupted after"), std::string::npos);
    const std::map<std::string, json> lines = linesByKey(dir / "results.jsonl");  // every line parses, once
    EXPECT_GE(lines.size(), 1u);
    EXPECT_LT(lines.size(), 6u) << "the suite finished before the signal: nothing was interrupted";
  }
}

}  // namespace
}  // namespace kdrrf::bench
