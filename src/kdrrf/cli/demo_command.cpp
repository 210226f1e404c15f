// kdrrf demo: the main job on an embedded default scene — a kdRRF run, end to end: generate the
// scene, plan and execute in closed loop, write the scene and the run JSON.
#include <unistd.h>

#include <filesystem>

#include <fmt/format.h>

#include "kdrrf/cli/commands.h"
#include "kdrrf/cli/output_check.h"
#include "kdrrf/cli/run_planner.h"
#include "kdrrf/execution/run_json.h"
#include "kdrrf/model/atomic_file.h"
#include "kdrrf/model/scene_io.h"
#include "kdrrf/tasks/scene_generator.h"
#include "kdrrf/tasks/task_registry.h"
#include "kdrrf/viz/render_run.h"

namespace kdrrf::cli {
namespace {

struct DemoOptions {
  std::string task = "relocating";
  int objects = 12;
  std::uint64_t scene_seed = 1;
  std::string output_dir = "kdrrf-demo";
  PlanOptions plan;
};

void runDemo(DemoOptions& o) {
  GeneratorOptions gen;
  gen.num_objects = o.objects;
  if (o.task == "sorting" || o.task == "sorting-goals") gen.num_objects = 0;  // the paper's 3 x 3
  requireWritableFolder("-o", o.output_dir);
  const Scene scene = generateScene(o.task, o.scene_seed, gen);
  std::filesystem::create_directories(o.output_dir);
  const std::string scene_file = o.output_dir + "/scene.yaml", run_file = o.output_dir + "/run.json";
  saveScene(scene, scene_file);
  fmt::print("kdrrf demo: {} with {} objects ({}), planner {}, budget {} s\n", o.task, scene.objects.size(),
             scene_file, o.plan.planner, o.plan.budget);
  const RunResult r = runPlanner(scene, o.plan, isatty(STDERR_FILENO) != 0);
  writeFileAtomically(run_file, toJson(r).dump(1) + "\n");
  fmt::print("{}: {} after {:.1f} s planning, {} rearranging actions, {} transit motions, {} cycles\n", r.planner,
             r.success ? "goal reached" : fmt::format("no goal ({})", toString(r.outcome)), r.planning_time_s,
             r.num_actions, r.num_transit_motions, r.cycles.size());
  fmt::print("heuristic {:.4f} -> {:.4f}; run written to {}\n", r.heuristic_start, r.heuristic_final, run_file);
  viz::renderRun(run_file, o.output_dir, {.cycles = true});
  fmt::print("pictures: {0}/start.png, {0}/final.png, {0}/cycle_<k>.png (and .svg)\n", o.output_dir);
}

}  // namespace

void registerDemoCommand(CLI::App& app) {
  auto o = std::make_shared<DemoOptions>();
  o->plan.budget = 120;  // about 20 s on an idle 2-core machine: room for a loaded one
  o->plan.params.push_back("record_forest=true");  // the demo draws every cycle's forest
  CLI::App* demo = app.add_subcommand("demo", "Run kdRRF end to end on an embedded default scene");
  demo->add_option("--task", o->task, "task of the generated scene")->check(CLI::IsMember(taskTypes()))->capture_default_str();
  demo->add_option("--objects", o->objects, "objects (grasping, relocating)")->check(CLI::Range(1, 48))->capture_default_str();
  demo->add_option("--scene-seed", o->scene_seed, "seed of the generated scene")->capture_default_str();
  demo->add_option("-o,--output-dir", o->output_dir, "folder for scene.yaml and run.json")->capture_default_str();
  addPlanOptions(*demo, o->plan);
  demo->callback([o] { runDemo(*o); });
}

}  // namespace kdrrf::cli
