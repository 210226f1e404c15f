// kdrrf scene ...: check, export and generate scene files.
#include <memory>
#include <string>

#include <fmt/format.h>

#include "kdrrf/cli/commands.h"
#include "kdrrf/cli/output_check.h"
#include "kdrrf/model/atomic_file.h"
#include "kdrrf/model/mjcf_builder.h"
#include "kdrrf/model/mujoco_support.h"
#include "kdrrf/model/scene_io.h"
#include "kdrrf/tasks/scene_generator.h"
#include "kdrrf/tasks/start_configuration.h"
#include "kdrrf/tasks/task_registry.h"
#include "kdrrf/world/world.h"

namespace kdrrf::cli {
namespace {

std::string counted(size_t n, const char* noun) { return fmt::format("{} {}{}", n, noun, n == 1 ? "" : "s"); }

std::string summary(const Scene& scene) {
  return fmt::format("{}: {}, {}, task {}", scene.name, counted(scene.objects.size(), "object"),
                     counted(scene.obstacles.size(), "obstacle"), scene.task.type);
}

// A scene is OK when it loads (every rule of scene_io), its start configuration exists (given, or
// solved at its start tool pose) and MuJoCo compiles its model.
void runCheck(const std::string& file) {
  const Scene scene = loadPlanningScene(file);
  const World world(scene);
  fmt::print("{}: OK\n", summary(scene));
}

// The model is compiled before anything is written, so an exported file always loads in MuJoCo.
// `model`: "planner" (the planner's simple model) or "full" (the full-physics executor's world).
void runExport(const std::string& file, const std::string& output, const std::string& model) {
  requireWritableFile("-o", output);
  const Scene scene = loadPlanningScene(file);  // the keyframe needs the start joints
  const World world(scene);  // validates the scene and its model
  const bool full = model == "full";
  const std::string mjcf = buildSceneMjcf(scene, {.for_export = true, .full_physics = full});
  loadModelFromXml(mjcf, output);
  writeFileAtomically(output, mjcf);
  fmt::print("{}: wrote {} ({}objects at their poses; keyframe 'start' holds the arm's start joints)\n",
             summary(scene), output, full ? "full-physics world: free boxes under gravity, torque motors; " : "");
}

// Solves the start joints at the scene's start tool pose (robot.start_tool or the default), even
// where the file already has initial_joints, and writes the scene with them (atomically; the file
// is rewritten in the canonical format, so comments are not kept).
void runSolveStart(const std::string& file, const std::string& output) {
  requireWritableFile("-o", output);
  SceneLines lines;
  Scene scene = loadScene(file, &lines);
  const panda::Joints q = solveStartJoints(scene, lines);
  scene.robot.initial_joints = q;
  saveScene(scene, output);
  const Pose2 t = startTool(scene.robot);
  fmt::print("{}: start tool [{}, {}, {}] (base frame) -> initial_joints [{:.4f}, {:.4f}, {:.4f}, {:.4f}, {:.4f}, "
             "{:.4f}, {:.4f}]; wrote {}\n",
             summary(scene), t.x, t.y, t.yaw, q[0], q[1], q[2], q[3], q[4], q[5], q[6], output);
}

void addSolveStartCommand(CLI::App& scene) {
  CLI::App* cmd = scene.add_subcommand("solve-start", "Solve robot.initial_joints by IK at robot.start_tool and write them");
  auto file = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  cmd->add_option("FILE", *file, "Scene file (YAML, docs/scene-format.md)")->required();
  cmd->add_option("-o,--output", *output, "scene file to write (default: FILE itself)");
  cmd->callback([file, output] { runSolveStart(*file, output->empty() ? *file : *output); });
}

void addCheckCommand(CLI::App& scene) {
  CLI::App* check = scene.add_subcommand("check", "Validate a scene file and compile its MuJoCo model");
  auto file = std::make_shared<std::string>();
  check->add_option("FILE", *file, "Scene file (YAML, docs/scene-format.md)")->required();
  check->callback([file] { runCheck(*file); });
}

void addExportCommand(CLI::App& scene) {
  CLI::App* exp = scene.add_subcommand("export", "Write a scene's standalone MuJoCo model (MJCF)");
  auto file = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  exp->add_option("FILE", *file, "Scene file (YAML, docs/scene-format.md)")->required();
  auto model = std::make_shared<std::string>("planner");
  exp->add_option("-o,--output", *output, "MJCF file to write")->required();
  exp->add_option("--model", *model, "planner (the planner's model) or full (the full-physics executor's world)")
      ->check(CLI::IsMember({"planner", "full"}))
      ->capture_default_str();
  exp->callback([file, output, model] { runExport(*file, *output, *model); });
}

void addGenerateCommand(CLI::App& scene) {
  CLI::App* gen = scene.add_subcommand("generate", "Generate a seeded scene of the paper's set-ups");
  auto task = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  auto seed = std::make_shared<std::uint64_t>(1);
  auto options = std::make_shared<GeneratorOptions>();
  gen->add_option("--task", *task, "grasping | relocating | sorting | sorting-goals")
      ->required()
      ->check(CLI::IsMember(taskTypes()));
  gen->add_option("--seed", *seed, "seed of the layout")->capture_default_str();
  gen->add_option("--setup", options->setup, "sim (paper Sec. VI-A) or real (Sec. VI-B)")
      ->check(CLI::IsMember({"sim", "real"}))
      ->capture_default_str();
  gen->add_option("--objects", options->num_objects, "override the number of objects");
  gen->add_option("--classes", options->num_classes, "override the number of classes (sorting)");
  gen->add_option("--obstacles", options->num_obstacles, "override the number of static obstacles");
  auto cone = std::make_shared<std::string>("pyramidal");
  gen->add_option("--friction-cone", *cone, "physics.friction_cone: pyramidal or elliptic (docs/scene-format.md)")
      ->check(CLI::IsMember({"pyramidal", "elliptic"}))
      ->capture_default_str();
  gen->add_option("--robot-friction", options->robot_friction,
                  "physics.robot_friction, the arm-object sliding friction (docs/scene-format.md)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  gen->add_option("-o,--output", *output, "scene file to write (YAML)")->required();
  gen->callback([task, output, seed, options, cone] {
    requireWritableFile("-o", *output);
    options->friction_cone = *parseFrictionCone(*cone);  // CLI11 checked the name
    const Scene scene = generateScene(*task, *seed, *options);
    saveScene(scene, *output);
    fmt::print("{}: wrote {}\n", summary(scene), *output);
  });
}

}  // namespace

// Each subcommand registers itself on `scene`.
void registerSceneCommands(CLI::App& app) {
  CLI::App* scene = app.add_subcommand("scene", "Work with scene files (check, export, generate, solve-start)");
  scene->require_subcommand(1);
  addCheckCommand(*scene);
  addExportCommand(*scene);
  addGenerateCommand(*scene);
  addSolveStartCommand(*scene);
}

}  // namespace kdrrf::cli
