// The command-line tool as a user meets it: the README's main job (`kdrrf demo`), `scene generate`,
// `params`, and the run file of `plan` against its documentation (docs/run-format.md).
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "command_line.h"
#include "kdrrf/model/atomic_file.h"
#include "kdrrf/model/scene_io.h"
#include "kdrrf/planners/forest_planner.h"
#include "kdrrf/planners/planner_parameters.h"

namespace kdrrf {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using testing::CommandResult;
using testing::readText;

// `kdrrf args` in dir.
CommandResult kdrrf(const std::string& args, const fs::path& dir) { return testing::kdrrf(args, dir.string()); }

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("kdrrf_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// The top-level keys docs/run-format.md documents: the first column of its table, where a cell
// may name several (`planner`, `task`, ...). With `optional`, only the keys whose row says they
// are written "only with" some option; without, only the others.
std::set<std::string> documentedRunKeys(bool optional = false) {
  const std::string doc = readText(KDRRF_SOURCE_DIR "/docs/run-format.md");
  std::set<std::string> keys;
  std::istringstream in(doc);
  const std::regex name("`([a-z_0-9]+)`");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("| `", 0) != 0) continue;
    const size_t end_of_cell = line.find('|', 1);
    const bool only_with = line.find("| only with", end_of_cell) == end_of_cell;
    if (only_with != optional) continue;
    const std::string cell = line.substr(1, end_of_cell - 1);
    for (std::sregex_iterator it(cell.begin(), cell.end(), name), end; it != end; ++it) keys.insert((*it)[1]);
  }
  return keys;
}

// `plan`'s run file has exactly the keys its documentation lists, and they mean what it says.
TEST_F(Cli, PlanWritesTheDocumentedRunFile) {
  ASSERT_EQ(kdrrf("scene generate --task relocating --seed 2 --objects 4 -o scene.yaml", dir_).exit_code, 0);
  const CommandResult r = kdrrf("plan scene.yaml --planner kdrrf --seed 1 --budget 60 --no-pictures -o run.json", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json run = json::parse(readText((dir_ / "run.json").string()));
  std::set<std::string> present;
  for (const auto& [key, value] : run.items()) present.insert(key);
  EXPECT_EQ(present, documentedRunKeys());
  // The keys written only with an option (`perception`: --perception camera) are documented too.
  EXPECT_EQ(documentedRunKeys(true), std::set<std::string>{"perception"});
  EXPECT_EQ(run["format"], "kdrrf-run/1");
  EXPECT_EQ(run["outcome"], "goal") << r.output;
  EXPECT_EQ(run["success"], true);
  EXPECT_EQ(run["success_true"], true);  // an exact executor sees the truth
  EXPECT_EQ(run["num_cycles"].get<size_t>(), run["cycles"].size());
  EXPECT_LE(run["planning_time_s"].get<double>(), 60.0 + 1.0);
  int actions = 0;
  for (const json& c : run["cycles"]) actions += c["executed_controls"].get<int>();
  EXPECT_EQ(run["num_actions"].get<int>(), actions);
  EXPECT_EQ(run["params"].size(), forestPlannerParams().toJson().size());
  const json& last = run["trajectory"].back();
  for (const char* field : {"t", "phase", "cycle", "action", "robot", "tcp", "objects"}) EXPECT_TRUE(last.contains(field));
  EXPECT_EQ(last["action"].get<int>(), actions);
  EXPECT_NEAR(last["t"].get<double>(), run["execution_time_s"].get<double>(), 1e-9);
  EXPECT_EQ(parseScene(run["scene_yaml"].get<std::string>(), "scene_yaml").objects.size(), 4u);
}

// The run file without what wall time decides: planning times, the longest stretch between budget
// polls, the executor's wall time, phase timers, the camera's render and detect times.
json withoutWallTime(json j) {
  j.erase("planning_time_s");
  j.erase("longest_poll_gap_s");
  j.erase("executor_wall_s");
  j.erase("phases_s");
  for (json& c : j["cycles"]) {
    c.erase("planning_time_s");
    c["forest"].erase("phases_s");
  }
  if (j.contains("perception")) {
    j["perception"]["stats"].erase("observe_ms");
    for (json& o : j["perception"]["observations"]) o.erase("render_ms"), o.erase("detect_ms");
  }
  return j;
}

// `plan --threads 1, 2, 4` writes the same run file (but for wall time) with the full executor, with
// the camera, and with every perturbation of the executor. The budget is far beyond what these runs
// need, so no run is cut by it on a busy machine.
TEST_F(Cli, PlanGivesTheSameRunForEveryThreadCount) {
  ASSERT_EQ(kdrrf("scene generate --task relocating --seed 2 --objects 4 -o scene.yaml", dir_).exit_code, 0);
  const char* executors[] = {
      "--executor full",
      "--perception camera",
      "--friction-spread 0.2 --mass-spread 0.2 --size-spread 0.05 --position-noise 0.003 --yaw-noise 0.02 "
      "--disturbance-period 3"};
  for (const std::string extra : executors) {
    SCOPED_TRACE(extra);
    std::string first;
    for (int threads : {1, 2, 4}) {
      const CommandResult r = kdrrf(
          "plan scene.yaml --seed 3 --budget 900 --no-pictures -o run.json --threads " + std::to_string(threads) + " " + extra,
          dir_);
      ASSERT_EQ(r.exit_code, 0) << r.output;
      const json run = json::parse(readText((dir_ / "run.json").string()));
      ASSERT_NE(run["outcome"], "budget") << "a budget cut the run: the comparison would test the clock";
      EXPECT_GT(run["num_actions"].get<int>(), 0);
      const std::string text = withoutWallTime(run).dump();
      if (first.empty()) first = text;
      else EXPECT_EQ(text, first) << threads << " threads";
    }
  }
}

// A wall-clock budget through the tool, at scale: 36 boxes with a goal out of reach, and the camera.
// Planning stops within the longest stretch between two polls of the budget, that stretch is an
// expansion's length (under a second even at N = 36), and the process takes no more than its
// planning, its executor, and what a run of 0.05 s takes besides (set-up and writing, measured
// on the machine as it is) + 1 s.
TEST_F(Cli, PlanKeepsItsBudgetAtScaleAndWithTheCamera) {
  struct Case {
    std::string name, generate, extra;
    double budget;
  };
  const Case cases[] = {
      {"36 boxes", "scene generate --task relocating --seed 1 --objects 36 -o scene.yaml", "--planner kdrrf-guided", 12},
      {"camera", "scene generate --task relocating --seed 2 --objects 9 -o scene.yaml", "--perception camera", 8}};
  struct Timed {
    json run;
    double wall, rest;  // s: the process's wall time, and what is neither planning nor the executor
  };
  const auto plan = [&](const Case& c, double budget) {
    const auto start = std::chrono::steady_clock::now();
    const CommandResult r = kdrrf(fmt::format("plan scene.yaml --seed 1 --budget {} --no-pictures -o run.json {}", budget, c.extra), dir_);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const json run = json::parse(readText((dir_ / "run.json").string()));
    return Timed{run, wall, wall - run["planning_time_s"].get<double>() - run["executor_wall_s"].get<double>()};
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    ASSERT_EQ(kdrrf(c.generate, dir_).exit_code, 0);
    // A goal of 1 mm radius: the budget, not the goal, ends the run.
    Scene scene = loadScene((dir_ / "scene.yaml").string());
    scene.task.params["goal_radius"] = 0.001;
    writeFileAtomically((dir_ / "scene.yaml").string(), sceneToYaml(scene));
    const Timed brief = plan(c, 0.05);
    const Timed t = plan(c, c.budget);
    const json& run = t.run;
    ASSERT_EQ(run["outcome"], "budget");
    const double planning = run["planning_time_s"], gap = run["longest_poll_gap_s"];
    EXPECT_GE(planning, c.budget);
    EXPECT_LE(planning, c.budget + gap + 1e-9);
    EXPECT_GT(gap, 0.0);
    EXPECT_LT(gap, 1.0) << "the budget went unread for " << gap << " s of planning";
    EXPECT_GE(run["num_cycles"].get<int>(), 2);
    EXPECT_GE(run["num_transit_motions"].get<int>(), 1);
    EXPECT_LE(t.rest, brief.rest + 1.0) << "wall " << t.wall << " s: planning " << planning << " s, executor "
                                        << run["executor_wall_s"] << " s; the brief run's rest " << brief.rest << " s";
    RecordProperty(c.name + " rest_s", std::to_string(t.rest));
    RecordProperty(c.name + " brief_rest_s", std::to_string(brief.rest));
    RecordProperty(c.name + " overrun_s", std::to_string(planning - c.budget));
  }
}

// Every `kdrrf` command line the README and the reference docs show (docs/experiments/ is history):
// its subcommand exists, every --flag it passes is one that subcommand's --help lists, and every
// `--param name=value` names a planner parameter.
TEST_F(Cli, TheDocsCommandsUseOnlyFlagsTheToolHas) {
  std::vector<fs::path> pages = {fs::path(KDRRF_SOURCE_DIR) / "README.md"};
  for (const auto& e : fs::directory_iterator(fs::path(KDRRF_SOURCE_DIR) / "docs"))
    if (e.path().extension() == ".md") pages.push_back(e.path());
  const std::map<std::string, std::set<std::string>> subcommands = {
      {"demo", {}}, {"params", {}}, {"plan", {}}, {"render", {}}, {"view", {}}, {"trajectory", {}},
      {"scene", {"check", "export", "generate", "solve-start"}},
      {"bench", {"run", "merge", "report", "compare", "export-ompl"}}};
  std::map<std::string, std::string> helps;
  const auto helpOf = [&](const std::string& command) -> const std::string& {
    if (!helps.count(command)) helps[command] = kdrrf(command + " --help", dir_).output;
    return helps[command];
  };
  const ParamSet params = forestPlannerParams();
  const std::regex call("\\bkdrrf ([a-z][a-z-]*)( [a-z][a-z-]*)?([^`#\\n]*)");
  const std::regex flag("(^|[\\s\\[(])(--[a-z][a-z0-9-]*)");
  const std::regex assignment("--param ([a-z_]+)=");
  int commands = 0, flags = 0;
  for (const fs::path& page : pages) {
    const std::string text = readText(page.string());
    for (std::sregex_iterator it(text.begin(), text.end(), call), end; it != end; ++it) {
      const std::string sub = (*it)[1], second = std::string((*it)[2]).empty() ? "" : std::string((*it)[2]).substr(1);
      if (!subcommands.count(sub)) continue;  // prose ("kdrrf is", "kdrrf plans"), not a command
      std::string command = sub;
      if (!subcommands.at(sub).empty()) {
        if (!subcommands.at(sub).count(second)) continue;  // the family named in prose ("kdrrf bench runs")
        command += " " + second;
      }
      const std::string& help = helpOf(command);
      ASSERT_NE(help.find("Usage:"), std::string::npos) << command << ": " << help;
      ++commands;
      const std::string rest = (*it)[3];
      for (std::sregex_iterator f(rest.begin(), rest.end(), flag); f != end; ++f) {
        const std::string name = (*f)[2];
        const std::regex listed("(^|[\\s,])" + name + "([\\s=,]|$)");
        EXPECT_TRUE(std::regex_search(help, listed)) << page << ": `kdrrf " << command << "` has no " << name;
        ++flags;
      }
      for (std::sregex_iterator a(rest.begin(), rest.end(), assignment); a != end; ++a)
        EXPECT_TRUE(params.has((*a)[1])) << page << ": no planner parameter " << (*a)[1];
    }
  }
  EXPECT_GT(commands, 30);
  EXPECT_GT(flags, 30);
}

// The README's main job: a generated relocating scene, planned and executed, with its pictures.
TEST_F(Cli, DemoRunsTheMainJob) {
  const CommandResult r = kdrrf("demo -o out", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json run = json::parse(readText((dir_ / "out/run.json").string()));
  EXPECT_EQ(run["task"], "relocating");
  EXPECT_EQ(run["success"], true) << r.output;
  EXPECT_EQ(loadScene((dir_ / "out/scene.yaml").string()).objects.size(), 12u);
  for (const char* picture : {"start.png", "start.svg", "final.png", "final.svg"})
    EXPECT_GT(fs::file_size(dir_ / "out" / picture), 1000u) << picture;
  EXPECT_NE(r.output.find("goal reached"), std::string::npos) << r.output;
}

// scene generate writes a scene that loads, with the asked counts and start joints solved.
TEST_F(Cli, SceneGenerateWritesALoadableScene) {
  const CommandResult r = kdrrf("scene generate --task sorting-goals --seed 4 --objects 6 --classes 2 -o s.yaml", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Scene s = loadScene((dir_ / "s.yaml").string());
  EXPECT_EQ(s.objects.size(), 6u);
  EXPECT_EQ(s.goal_regions.size(), 2u);
  EXPECT_TRUE(s.robot.initial_joints.has_value());
  const CommandResult bad = kdrrf("scene generate --task stacking --seed 1 -o t.yaml", dir_);
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_FALSE(fs::exists(dir_ / "t.yaml"));
}

// params lists every engine parameter, and the preset with its sources.
TEST_F(Cli, ParamsListsEveryParameterAndItsSource) {
  const CommandResult r = kdrrf("params --planner dhrrt --task grasping", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json all = forestPlannerParams().toJson();
  for (const auto& [name, value] : all.items())
    EXPECT_NE(r.output.find("  " + name + " "), std::string::npos) << name;
  EXPECT_EQ(r.output.rfind("dhrrt on grasping: ", 0), 0u) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex("\\n  trees +1 +in \\[1, 1000\\][^\\n]*\\n +dhRRT paper: one tree")));
  EXPECT_TRUE(std::regex_search(r.output, std::regex("\\n  max_linear_speed +0.2 m/s [^\\n]*\\n +paper: Sec. VI: ")));
  // Every parameter's line is followed by its source's.
  const std::regex source_line("\\n {20,}(paper|dhRRT paper|ours|engine): ");
  EXPECT_EQ(static_cast<size_t>(std::distance(std::sregex_iterator(r.output.begin(), r.output.end(), source_line),
                                              std::sregex_iterator())),
            all.size());
  // --markdown prints docs/parameters.md.
  EXPECT_EQ(kdrrf("params --markdown", dir_).output, readText(KDRRF_SOURCE_DIR "/docs/parameters.md"));
  EXPECT_NE(kdrrf("params --planner rrt-star --task grasping", dir_).exit_code, 0);
}

}  // namespace
}  // namespace kdrrf
