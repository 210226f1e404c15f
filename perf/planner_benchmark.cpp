// One planning cycle of kdRRF from the start of generated sim scenes, at 1 and 2 threads: the same
// cycle each time (a fresh planner with the same seed), so the ratio of two times is the planner's
// parallel speed-up.
//   BM_PlanningCycle/<task>/<threads>/<ahead>  the preset's cycle: SpawnForest, then ExpandForest
//                                              and EvaluateProgress until a node makes progress p
//   BM_FullForest/<task>/<threads>/<ahead>     the same with p out of reach, so that the cycle
//                                              grows the forest to S_max = 200 nodes: mostly
//                                              expansions
//   BM_RolloutThroughput/<task>                Gamma's rollouts from the scene's start with random
//                                              twists, on 1 and 2 independent threads (each its
//                                              own mjData and freeze): items_per_second at 2
//                                              threads over 1 is what this machine's cores give
//                                              the planner's parallel part at best
// task 0: relocating (N = 36), 1: sorting with goals (N = 9); ahead: the expand_ahead parameter.
// Counters: the cycle's expansions and rollouts (the same at every thread count).
// Run: ./build/planner_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <memory>

#include <benchmark/benchmark.h>

#include "kdrrf/planners/forest_planner.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/scene_generator.h"
#include "kdrrf/model/random.h"
#include "kdrrf/tasks/task_registry.h"

namespace {

using namespace kdrrf;

// The sim suite's scene of seed 1: task 0 relocating (36 boxes), 1 sorting with goals (9).
const char* taskType(int task) { return task == 0 ? "relocating" : "sorting-goals"; }
Scene simScene(int task) {
  GeneratorOptions options;
  options.setup = "sim";
  return generateScene(taskType(task), 1, options);
}

// One world per task for every benchmark and thread (function-local statics are built once,
// thread-safely); planners and rollouts only read it.
const World& sharedWorld(int task) {
  static const World relocating(simScene(0)), sorting_goals(simScene(1));
  return task == 0 ? relocating : sorting_goals;
}

void planCycles(benchmark::State& st, bool full_forest) {
  const char* task_type = taskType(static_cast<int>(st.range(0)));
  const World& world = sharedWorld(static_cast<int>(st.range(0)));
  const std::unique_ptr<Task> task = makeTask(world.scene());
  const State start = world.initialState();
  ParamSet params = plannerParams("kdrrf", task_type);
  if (full_forest) params.set("progress", "1000");
  params.set("expand_ahead", st.range(2) ? "true" : "false");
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

void BM_RolloutThroughput(benchmark::State& st) {
  const World& world = sharedWorld(static_cast<int>(st.range(0)));
  const TransitionParams params;
  const TransitionFunction gamma(world, params);
  ObjectFreeze freeze(world, params.freeze_reach_margin);
  MjDataPtr d = world.makeData();
  const State start = world.initialState();
  Rng rng(7);
  const double v = params.max_linear_speed, w = params.max_angular_speed;
  for (auto _ : st) {
    const Twist2 u{uniform(rng, -v, v), uniform(rng, -v, v), uniform(rng, -w, w)};
    benchmark::DoNotOptimize(gamma(d.get(), freeze, start, u, 0.4));
  }
  st.SetItemsProcessed(st.iterations());
}

// {task, threads, expand_ahead}: at one thread expand_ahead changes nothing.
void cycleArgs(benchmark::internal::Benchmark* b) {
  for (int task : {0, 1}) b->Args({task, 1, 1})->Args({task, 2, 0})->Args({task, 2, 1});
}
BENCHMARK(BM_PlanningCycle)->Apply(cycleArgs)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);
BENCHMARK(BM_FullForest)->Apply(cycleArgs)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);
BENCHMARK(BM_RolloutThroughput)->Arg(0)->Arg(1)->Threads(1)->Threads(2)->UseRealTime()->MinTime(3.0);

}  // namespace
