// One planning cycle of kdRRF from the start of generated sim scenes, at 1 and 2 threads: the same
// cycle each time (a fresh planner with the same seed), so the ratio of two times is the planner's
// parallel speed-up.
//   BM_PlanningCycle/<task>/<threads>  the preset's cycle: SpawnForest, then ExpandForest and
//                                      EvaluateProgress until a node makes progress p
//   BM_FullForest/<task>/<threads>     the same with p out of reach, so that the cycle grows the
//                                      forest to S_max = 200 nodes: mostly expansions
// task 0: relocating (N = 36), 1: sorting with goals (N = 9). Counters: the cycle's expansions and
// rollouts (the same at every thread count).
// Run: ./build/planner_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <memory>

#include <benchmark/benchmark.h>

#include "kdrrf/planners/forest_planner.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/scene_generator.h"
#include "kdrrf/tasks/task_registry.h"

namespace {

using namespace kdrrf;

void planCycles(benchmark::State& st, bool full_forest) {
  const char* task_type = st.range(0) == 0 ? "relocating" : "sorting-goals";
  GeneratorOptions options;
  options.setup = "sim";
  const World world(generateScene(task_type, 1, options));
  const std::unique_ptr<Task> task = makeTask(world.scene());
  const State start = world.initialState();
  ParamSet params = plannerParams("kdrrf", task_type);
  if (full_forest) params.set("progress", "1000");
  CycleStats stats;
  for (auto _ : st) {
    ForestPlanner planner(world, *task, params, 1, static_cast<int>(st.range(1)));
    benchmark::DoNotOptimize(planner.plan(start, [] { return false; }));
    stats = planner.stats();
  }
  st.SetLabel(task_type);
  st.counters["expansions"] = stats.expansions;
  st.counters["rollouts"] = stats.rollouts;
}

void BM_PlanningCycle(benchmark::State& st) { planCycles(st, false); }
void BM_FullForest(benchmark::State& st) { planCycles(st, true); }

BENCHMARK(BM_PlanningCycle)->ArgsProduct({{0, 1}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);
BENCHMARK(BM_FullForest)->ArgsProduct({{0, 1}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

}  // namespace
