// kdrrf plan SCENE: one closed-loop run of a planner on a scene, written as run JSON.
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "kdrrf/cli/commands.h"
#include "kdrrf/cli/output_check.h"
#include "kdrrf/cli/run_planner.h"
#include "kdrrf/cli/stop_signals.h"
#include "kdrrf/execution/run_json.h"
#include "kdrrf/model/atomic_file.h"
#include "kdrrf/model/scene_io.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/start_configuration.h"
#include "kdrrf/tasks/task_registry.h"
#include "kdrrf/viz/render_run.h"

namespace kdrrf::cli {

void registerPlanCommand(CLI::App& app) {
  auto planner = std::make_shared<std::string>("kdrrf");
  auto task = std::make_shared<std::string>("relocating");
  CLI::App* list = app.add_subcommand("params", "List a planner's parameters: value, range, meaning and source");
  list->add_option("--planner", *planner, "planner name")->check(CLI::IsMember(plannerNames()))->capture_default_str();
  list->add_option("--task", *task, "task type (some defaults depend on it)")
      ->check(CLI::IsMember(taskTypes()))
      ->capture_default_str();
  auto markdown = std::make_shared<bool>(false);
  list->add_flag("--markdown", *markdown, "print docs/parameters.md: every parameter and every preset's choices");
  list->callback([planner, task, markdown] {
    if (*markdown)
      fmt::print("{}", parametersMarkdown());
    else
      fmt::print("{}", describePreset(plannerPreset(*planner, *task)));
  });

  auto opts = std::make_shared<PlanOptions>();
  auto output = std::make_shared<std::string>();
  auto scene_path = std::make_shared<std::string>();
  CLI::App* plan = app.add_subcommand("plan", "Plan and execute a task on a scene (closed loop), write run JSON");
  plan->add_option("scene", *scene_path, "scene file (YAML)")->required();
  addPlanOptions(*plan, *opts);
  plan->add_option("-o,--output", *output, "run JSON to write")->required();
  auto pictures = std::make_shared<std::string>();
  auto no_pictures = std::make_shared<bool>(false);
  plan->add_option("--pictures", *pictures, "folder for the pictures of the run (default: <output>-pictures)");
  plan->add_flag("--no-pictures", *no_pictures, "do not render pictures");
  plan->callback([opts, output, scene_path, pictures, no_pictures] {
    std::string dir = *pictures;
    if (dir.empty()) dir = std::filesystem::path(*output).replace_extension("").string() + "-pictures";
    requireWritableFile("-o", *output);
    if (!*no_pictures) requireWritableFolder("--pictures", dir);
    const Scene scene = loadPlanningScene(*scene_path);  // solves robot.initial_joints when absent
    const StopSignals signals;
    opts->cancel = &signals.flag();
    // Printed once the handlers are in place: from here a signal stops the run and writes it.
    fmt::print(stderr, "planning {} with {} (seed {}, budget {:g} s); Ctrl-C stops and writes the run\n", *scene_path,
               opts->planner, opts->seed, opts->budget);
    std::fflush(stderr);
    const RunResult result = runPlanner(scene, *opts, isatty(STDERR_FILENO) != 0);
    // A stopped run is still written, whole, with outcome "cancelled".
    writeFileAtomically(*output, toJson(result).dump(1) + "\n");
    if (signals.stopped()) {
      fmt::print("{}: stopped by a signal after {:.1f} s planning -> {}\n", result.planner, result.planning_time_s,
                 *output);
      std::fflush(stdout);
      throw CLI::RuntimeError(signals.exitCode());
    }
    fmt::print("{}: {} in {:.1f} s planning, {} actions, {} transit motions ({}) -> {}\n", result.planner,
               result.success ? "success" : "failure", result.planning_time_s, result.num_actions,
               result.num_transit_motions, toString(result.outcome), *output);
    if (!*no_pictures) {
      viz::renderRun(*output, dir, {.cycles = true});
      fmt::print("pictures in {}/\n", dir);
    }
  });
}

}  // namespace kdrrf::cli
