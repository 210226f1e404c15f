// Plans a scene with kdRRF under a planning budget against the simulated executor and prints the
// outcome: the smallest use of an installed kdrrf.
//   plan_scene [scene.yaml] [budget_s]   (no scene: a generated sim relocating scene, seed 1)
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "kdrrf/execution/simulated_run.h"
#include "kdrrf/model/scene_io.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/scene_generator.h"
#include "kdrrf/version.h"

int main(int argc, char** argv) {
  try {
    const kdrrf::Scene scene = argc > 1 ? kdrrf::loadScene(argv[1]) : kdrrf::generateScene("relocating", 1);
    kdrrf::SimulatedRunSpec spec;
    spec.run.budget_s = argc > 2 ? std::atof(argv[2]) : 60.0;
    const kdrrf::RunResult run = kdrrf::runSimulated(scene, kdrrf::plannerParams("kdrrf", scene.task.type), spec);
    std::printf("kdrrf %s, scene '%s' (%s, %zu objects): %s, %d actions, %.2f s planning\n", kdrrf::kVersion,
                scene.name.c_str(), scene.task.type.c_str(), scene.objects.size(), kdrrf::toString(run.outcome),
                run.num_actions, run.planning_time_s);
    return run.outcome == kdrrf::RunOutcome::Goal ? 0 : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plan_scene: %s\n", e.what());
    return 1;
  }
}
