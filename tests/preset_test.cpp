// Planner presets: the named planners do what their papers say (dhRRT never reads the heuristic's
// gradient, kdRRF's roots follow the paper's stretch rule per task), our additions are the only
// difference between a planner and its guided twin, and the planning budget only cuts a run.
#include <atomic>
#include <cmath>
#include <regex>
#include <limits>
#include <set>
#include <thread>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "command_line.h"
#include "fixtures.h"
#include "kdrrf/execution/closed_loop.h"
#include "kdrrf/execution/simulated_executor.h"
#include "kdrrf/execution/simulated_run.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/task_registry.h"

namespace kdrrf {
namespace {

using testing::relocatingScene;
using testing::sortingGoalsScene;

// A task whose gradient is poisoned: every component NaN, and every call counted. Goal and
// heuristic are the real task's.
class PoisonedGradientTask : public Task {
 public:
  explicit PoisonedGradientTask(const Task& real) : real_(real) {}
  std::string name() const override { return real_.name(); }
  bool goal(const State& q, const Pose2& tcp) const override { return real_.goal(q, tcp); }
  double heuristic(const State& q, const Pose2& tcp) const override { return real_.heuristic(q, tcp); }
  std::vector<Eigen::Vector3d> objectGradients(const State& q, const Pose2&) const override {
    ++calls;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return std::vector<Eigen::Vector3d>(q.numObjects(), Eigen::Vector3d(nan, nan, nan));
  }
  mutable std::atomic<int> calls{0};

 private:
  const Task& real_;
};

RunOptions budget(double seconds) {
  RunOptions o;
  o.budget_s = seconds;
  return o;
}

// A closed-loop run against the exact executor with `task` standing for the scene's task.
RunResult runWith(const Scene& scene, const Task& task, const std::string& planner_name, std::uint64_t seed,
                  const RunOptions& options = budget(120)) {
  World world(scene);
  ForestPlanner planner(world, task, plannerParams(planner_name, scene.task.type), seed);
  SimulatedExecutor executor(scene, world.initialState(), planner.transition().params(), {}, seed + 1);
  return runClosedLoop(planner, task, executor, options);
}

void expectSameRun(const RunResult& a, const RunResult& b) {
  EXPECT_EQ(a.outcome, b.outcome);
  EXPECT_EQ(a.num_actions, b.num_actions);
  EXPECT_EQ(a.final_state, b.final_state);
  ASSERT_EQ(a.cycles.size(), b.cycles.size());
  for (size_t k = 0; k < a.cycles.size(); ++k) {
    EXPECT_EQ(a.cycles[k].controls, b.cycles[k].controls) << "cycle " << k;
    EXPECT_EQ(a.cycles[k].transit_path, b.cycles[k].transit_path) << "cycle " << k;
  }
}

// dhRRT's SampleState and controls never look at grad h: a poisoned gradient changes nothing, and
// the gradient is not even evaluated. dhrrt-guided, which does read it, is the control.
TEST(PresetFidelity, DhrrtNeverReadsTheGradient) {
  for (const Scene& scene : {relocatingScene(), sortingGoalsScene()}) {
    const auto real = makeTask(scene);
    const PoisonedGradientTask poisoned(*real);
    for (std::uint64_t seed : {3u, 8u}) {
      const RunResult clean = runWith(scene, *real, "dhrrt", seed);
      const RunResult dirty = runWith(scene, poisoned, "dhrrt", seed);
      ASSERT_TRUE(clean.success) << scene.task.type << " seed " << seed;
      const Pose2 tcp{dirty.trajectory.back().tcp[0], dirty.trajectory.back().tcp[1], dirty.trajectory.back().tcp[3]};
      EXPECT_TRUE(real->goal(dirty.final_state, tcp)) << scene.task.type;
      expectSameRun(clean, dirty);
    }
    EXPECT_EQ(poisoned.calls.load(), 0) << scene.task.type;
    runWith(scene, poisoned, "dhrrt-guided", 3);
    EXPECT_GT(poisoned.calls.load(), 0) << "dhrrt-guided reads the gradient, so the probe above can see a read";
  }
}

// Sec. IV-A: f = e^x where the gradient vanishes for most objects (one target: grasping,
// relocating), f = x^k where it is non-zero for all (sorting). Checked on the probabilities the
// planner's own settings give for a gradient that is 1 on object 0 and 0 elsewhere.
TEST(PresetFidelity, KdrrfRootsFollowThePaperStretchRule) {
  const std::vector<Eigen::Vector3d> grad = {{1, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  const double e = std::exp(1.0);
  for (const std::string& task : taskTypes()) {
    const ForestSettings kd = ForestSettings::from(plannerParams("kdrrf", task));
    EXPECT_EQ(kd.roots.root_selection, ObjectSelection::Task);
    const std::vector<double> p = objectSelectionProbabilities(grad, kd.roots.root_selection, kd.roots);
    const bool single_target = task == "grasping" || task == "relocating";
    // e^x: e / (e + 3) on the object with the gradient; x^2: all of it.
    EXPECT_NEAR(p[0], single_target ? e / (e + 3) : 1.0, 1e-12) << task;
    EXPECT_NEAR(p[1], single_target ? 1 / (e + 3) : 0.0, 1e-12) << task;
    // Ours is the reverse, in kdrrf-guided only.
    const ForestSettings guided = ForestSettings::from(plannerParams("kdrrf-guided", task));
    EXPECT_NEAR(objectSelectionProbabilities(grad, guided.roots.root_selection, guided.roots)[0], single_target ? 1.0 : e / (e + 3), 1e-12) << task;
    // kdrrf-uniform picks every object alike.
    const ForestSettings uniform = ForestSettings::from(plannerParams("kdrrf-uniform", task));
    for (double pi : objectSelectionProbabilities(grad, uniform.roots.root_selection, uniform.roots)) EXPECT_DOUBLE_EQ(pi, 0.25);
  }
}

// The faithful planners use the plain choices where the papers are silent, and a guided preset
// differs from its faithful twin in our additions only.
TEST(PresetFidelity, GuidedPresetsDifferInOurAdditionsOnly) {
  const std::set<std::string> ours = {"stretch",           "rand_object_selection", "descent_bias",
                                      "steered_controls",  "root_bearing",          "root_yaw",
                                      "transit_clearance", "joint_limit_margin"};
  for (const std::string& task : taskTypes()) {
    for (const std::string planner : {"kdrrf", "kdrrf-uniform", "dhrrt", "kdrrt", "r-kdrrt"}) {
      const ForestSettings s = ForestSettings::from(plannerParams(planner, task));
      EXPECT_EQ(s.rand_object_selection, ObjectSelection::Uniform) << planner << " on " << task;
      EXPECT_EQ(s.descent_bias, 0.0) << planner << " on " << task;
      EXPECT_EQ(s.steered_controls, 0) << planner << " on " << task;
      EXPECT_EQ(s.roots.root_bearing, RootBearing::Uniform) << planner << " on " << task;
      // Roots in Q^R_free, with the yaw sampled (Sec. IV-A, Alg. 2); Q_valid within the joint bounds.
      EXPECT_EQ(s.roots.root_yaw, RootYaw::Tool) << planner << " on " << task;
      EXPECT_EQ(s.transit_paths.transit_clearance, 0.0) << planner << " on " << task;
      EXPECT_EQ(s.gamma.joint_limit_margin, 0.0) << planner << " on " << task;
      // No source of a faithful preset calls a parameter an addition of ours.
      for (const PresetChoice& c : plannerPreset(planner, task).choices)
        EXPECT_EQ(c.source.where.find("addition"), std::string::npos) << planner << " on " << task << ": " << c.name;
    }
    for (const auto& [faithful, guided] : {std::pair{"kdrrf", "kdrrf-guided"}, std::pair{"dhrrt", "dhrrt-guided"}}) {
      const nlohmann::json a = plannerParams(faithful, task).toJson(), b = plannerParams(guided, task).toJson();
      std::set<std::string> changed;
      for (const auto& [name, value] : a.items())
        if (b.at(name) != value) changed.insert(name);
      for (const std::string& name : changed) EXPECT_TRUE(ours.count(name)) << name << " on " << task;
      EXPECT_TRUE(changed.count("rand_object_selection") && changed.count("descent_bias")) << task;
      EXPECT_EQ(changed.count("steered_controls"), task == "sorting-goals" ? 1u : 0u) << task;
      EXPECT_TRUE(changed.count("transit_clearance") && changed.count("joint_limit_margin")) << guided << " on " << task;
      EXPECT_EQ(changed.count("root_yaw"), std::string(guided) == "kdrrf-guided" ? 1u : 0u) << guided << " on " << task;
      // Roots behind their object: kdrrf-guided everywhere but relocating (dhRRT has no roots).
      const bool behind = std::string(guided) == "kdrrf-guided" && task != "relocating";
      EXPECT_EQ(changed.count("root_bearing"), behind ? 1u : 0u) << guided << " on " << task;
    }
  }
}

// Every parameter of every preset says where it comes from, and the preset is what the engine gets.
TEST(PresetFidelity, EveryParameterOfEveryPresetNamesItsSource) {
  const nlohmann::json declared = forestPlannerParams().toJson();
  ASSERT_EQ(plannerParameters().size(), declared.size());
  for (const std::string& task : taskTypes())
    for (const std::string& planner : plannerNames()) {
      const PlannerPreset preset = plannerPreset(planner, task);
      const ParamSet params = toParams(preset);
      ASSERT_EQ(preset.choices.size(), declared.size()) << planner << " on " << task;
      for (const PresetChoice& c : preset.choices) {
        EXPECT_TRUE(declared.contains(c.name)) << c.name;
        EXPECT_FALSE(c.source.where.empty()) << planner << " on " << task << ": " << c.name;
        EXPECT_EQ(params.text(c.name), c.value) << planner << " on " << task << ": " << c.name;
      }
      // The run file's record of them: the preset's sources, and "set" where the run changed one.
      ParamSet used = params;
      used.set("controls", "7");
      const nlohmann::json sources = parameterSources(planner, task, used);
      EXPECT_EQ(sources.size(), declared.size());
      EXPECT_EQ(sources.at("controls"), "set: by the run");
      EXPECT_EQ(sources.at("trees"), preset.choice("trees").source.text());
    }
  EXPECT_THROW(plannerPreset("kdrrf", "stacking"), ParamError);
  EXPECT_THROW(plannerPreset("rrt-star", "relocating"), ParamError);
}

// Each parameter sets a member of its own: set alone to a value other than its default, it reads
// back from the settings as that value and leaves every other parameter at its default (two
// parameters bound to one member, or one bound to none, would fail).
TEST(PlannerParameters, EachSetsAMemberOfItsOwn) {
  const ParamSet defaults = forestPlannerParams();
  const nlohmann::json declarations = defaults.declarations();
  for (const PlannerParameter& info : plannerParameters()) {
    SCOPED_TRACE(info.name);
    const nlohmann::json& d = declarations.at(info.name);
    ParamSet changed = defaults;
    const std::string type = d.at("type");
    if (type == "bool") {
      changed.set(info.name, d.at("value").get<bool>() ? "false" : "true");
    } else if (type == "choice") {
      for (const nlohmann::json& word : d.at("choices"))
        if (word != d.at("value")) changed.set(info.name, word.get<std::string>());
    } else {
      // A value inside the range that differs from the default and keeps the cross-checks
      // (root_min_distance <= root_max_distance, max_forest_size > trees) true.
      const double lo = d.at("min"), hi = d.at("max"), value = d.at("value");
      double other = value > lo ? lo + (value - lo) / 2 : std::min(hi, value + 1);
      if (type == "int") other = value > lo ? lo : value + 1;
      if (info.name == "trees") other = 2;
      if (info.name == "root_max_distance") other = 0.2;
      if (info.name == "max_forest_size") other = 300;
      changed.set(info.name, fmt::format("{}", other));
    }
    ASSERT_NE(changed.text(info.name), defaults.text(info.name));
    EXPECT_EQ(paramsOf(ForestSettings::from(changed)).toJson(), changed.toJson());
  }
  EXPECT_EQ(paramsOf(ForestSettings{}).toJson(), defaults.toJson());
}

// docs/parameters.md is what `kdrrf params --markdown` prints from the table, and every default that
// docs/planners.md states as "`name` = value [unit]" is the code's.
TEST(PlannerParameters, TheDocsStateTheCodesDefaults) {
  const std::string page = testing::readText(KDRRF_SOURCE_DIR "/docs/parameters.md");
  EXPECT_EQ(page, parametersMarkdown()) << "regenerate it: kdrrf params --markdown > docs/parameters.md";
  const ParamSet defaults = forestPlannerParams();
  const std::string planners = testing::readText(KDRRF_SOURCE_DIR "/docs/planners.md");
  ASSERT_FALSE(planners.empty());
  const std::regex stated("`([a-z_]+)` = ([0-9.]+) ?(mm|cm|m|rad|s)?\\b");
  int checked = 0;
  for (std::sregex_iterator it(planners.begin(), planners.end(), stated), end; it != end; ++it) {
    const std::string name = (*it)[1];
    if (!defaults.has(name)) continue;
    const std::string unit = (*it)[3];
    const double scale = unit == "mm" ? 1e-3 : unit == "cm" ? 1e-2 : 1.0;
    const double value = std::stod((*it)[2]) * scale;
    const nlohmann::json d = defaults.toJson().at(name);
    ASSERT_TRUE(d.is_number()) << name;
    EXPECT_NEAR(value, d.get<double>(), 1e-12) << "docs/planners.md states " << it->str();
    ++checked;
  }
  EXPECT_GE(checked, 4);
}

// Runs are deterministic and the budget only cuts them: a run that succeeded after T seconds of
// planning succeeds, identically, with a budget of T, and fails with a budget of T / 2. So the
// anytime curve "solved with planning_time_s <= b" is what a benchmark at budget b would report.
// Planning "time" here is a count of the loop's polls (pollClock): the same on any machine.
TEST(Anytime, TheBudgetOnlyCutsARun) {
  const Scene scene = relocatingScene();
  const auto task = makeTask(scene);
  for (std::uint64_t seed : {2u, 5u, 9u}) {
    RunOptions full;
    full.budget_s = 1e9;
    full.clock = pollClock(1e-3);
    const RunResult a = runWith(scene, *task, "kdrrf", seed, full);
    ASSERT_TRUE(a.success) << "seed " << seed;
    const double t = a.planning_time_s;

    RunOptions at_t = full;
    at_t.budget_s = t;
    at_t.clock = pollClock(1e-3);
    const RunResult b = runWith(scene, *task, "kdrrf", seed, at_t);
    EXPECT_TRUE(b.success) << "seed " << seed;
    EXPECT_DOUBLE_EQ(b.planning_time_s, t);
    expectSameRun(a, b);

    RunOptions half = full;
    half.budget_s = t / 2;
    half.clock = pollClock(1e-3);
    const RunResult c = runWith(scene, *task, "kdrrf", seed, half);
    EXPECT_FALSE(c.success) << "seed " << seed;
    EXPECT_EQ(c.outcome, RunOutcome::Budget);
    // What it did execute is the start of the full run.
    ASSERT_LE(c.cycles.size(), a.cycles.size());
    for (size_t k = 0; k + 1 < c.cycles.size(); ++k) EXPECT_EQ(c.cycles[k].controls, a.cycles[k].controls);
  }
}

// No clock but the planning budget enters a run: the same run, whole, with both cores idle and with
// three threads spinning beside it (transit queries end on iterations, not on a time limit).
TEST(Determinism, TheSameRunUnderLoad) {
  const Scene scene = sortingGoalsScene();
  const auto task = makeTask(scene);
  const RunResult idle = runWith(scene, *task, "kdrrf", 4);
  ASSERT_TRUE(idle.success);
  std::atomic<bool> stop{false};
  std::vector<std::thread> load;
  for (int k = 0; k < 3; ++k)
    load.emplace_back([&stop] {
      volatile double x = 1;
      while (!stop.load()) x = x * 1.0000001 + 1e-9;
    });
  const RunResult busy = runWith(scene, *task, "kdrrf", 4);
  stop = true;
  for (std::thread& t : load) t.join();
  expectSameRun(idle, busy);
  ASSERT_EQ(idle.trajectory.size(), busy.trajectory.size());
  for (size_t k = 0; k < idle.trajectory.size(); ++k) {
    EXPECT_EQ(idle.trajectory[k].robot, busy.trajectory[k].robot) << "frame " << k;
    EXPECT_EQ(idle.trajectory[k].objects, busy.trajectory[k].objects) << "frame " << k;
  }
}

// The C rollouts of an expansion and the root attempts of SpawnForest run on the planner's threads;
// the run is the same, whole, for 1, 2 and 4 threads on every task.
TEST(Threads, TheSameRunForEveryThreadCount) {
  for (const Scene& scene : {testing::graspingScene(), relocatingScene(), testing::sortingScene(), sortingGoalsScene()}) {
    std::vector<RunResult> runs;
    for (int threads : {1, 2, 4}) {
      SimulatedRunSpec spec;
      spec.planner_seed = 12;
      spec.executor_seed = 13;
      spec.run.budget_s = 120;
      spec.run.clock = pollClock(0.01);  // 12,000 polls: no run is cut by how busy the machine is
      spec.threads = threads;
      runs.push_back(runSimulated(scene, plannerParams("kdrrf", scene.task.type), spec));
      ASSERT_TRUE(runs.back().success) << scene.task.type << ", " << threads << " threads";
    }
    for (size_t k = 1; k < runs.size(); ++k) {
      expectSameRun(runs[0], runs[k]);
      ASSERT_EQ(runs[0].trajectory.size(), runs[k].trajectory.size()) << scene.task.type;
      for (size_t f = 0; f < runs[0].trajectory.size(); ++f)
        EXPECT_EQ(runs[0].trajectory[f].robot, runs[k].trajectory[f].robot) << scene.task.type << " frame " << f;
      EXPECT_EQ(runs[0].cycles.back().stats.rollouts, runs[k].cycles.back().stats.rollouts) << scene.task.type;
      ASSERT_EQ(runs[0].cycles.size(), runs[k].cycles.size()) << scene.task.type;
      for (size_t c = 0; c < runs[0].cycles.size(); ++c) {
        const CycleStats& a = runs[0].cycles[c].stats;
        const CycleStats& b = runs[k].cycles[c].stats;
        EXPECT_EQ(a.root_attempts, b.root_attempts) << scene.task.type << " cycle " << c;
        EXPECT_EQ(a.roots_rejected_ik + a.roots_rejected_collision + a.roots_rejected_path,
                  b.roots_rejected_ik + b.roots_rejected_collision + b.roots_rejected_path)
            << scene.task.type << " cycle " << c;
        EXPECT_EQ(runs[0].cycles[c].transit_path, runs[k].cycles[c].transit_path) << scene.task.type << " cycle " << c;
      }
    }
    // Roots were attempted (and some rejected), so the parallel attempts were exercised.
    int attempts = 0, rejected = 0;
    for (const CycleRecord& c : runs[0].cycles)
      attempts += c.stats.root_attempts,
          rejected += c.stats.roots_rejected_ik + c.stats.roots_rejected_collision + c.stats.roots_rejected_path;
    EXPECT_GT(attempts, 0) << scene.task.type;
    EXPECT_GT(rejected, 0) << scene.task.type;
  }
}

}  // namespace
}  // namespace kdrrf
