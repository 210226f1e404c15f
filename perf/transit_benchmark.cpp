// Cost of transit motions in generated sim relocating scenes of N = 9, 20 and 36 objects:
//   BM_TransitCheck  one Q^R_free check of the arm (what RRT-Connect calls per state);
//   BM_ExistsPath    one ExistsPath query of SpawnForest (Alg. 2) from the start configuration to
//                    a root sampled as the planner samples them (IK near a random object), with
//                    the median and 90th percentile over the queries as counters.
// Run: ./build/transit_benchmark
#include <algorithm>
#include <chrono>
#include <vector>

#include <benchmark/benchmark.h>

#include "kdrrf/planners/root_sampler.h"
#include "kdrrf/planners/transit_planner.h"
#include "kdrrf/tasks/scene_generator.h"
#include "kdrrf/world/kinematics.h"

namespace {

using namespace kdrrf;

struct Queries {
  std::unique_ptr<World> world;
  State start;
  std::vector<panda::Joints> roots;  // IK solutions near objects, free of contact
};

// Roots sampled as spawnForest samples them, kept when IK reaches them and the arm touches nothing.
Queries makeQueries(int n, int count) {
  GeneratorOptions options;
  options.setup = "sim";
  options.num_objects = n;
  Queries q;
  q.world = std::make_unique<World>(generateScene("relocating", 1, options));
  q.start = q.world->initialState();
  MjDataPtr d = q.world->makeData();
  TransitPlanner checker(*q.world, {}, 1);
  checker.setObstacles(q.start);
  Rng rng(7);
  RootSamplingParams roots;
  for (int attempt = 0; attempt < 50 * count && static_cast<int>(q.roots.size()) < count; ++attempt) {
    const Pose2 pose = sampleToolPoseNear(q.start.object(uniformIndex(rng, n)), roots, rng);
    if (!q.world->onTable(pose.x, pose.y)) continue;
    const auto joints = solvePlanarIk(*q.world, d.get(), pose, q.world->scene().robot.push_height, q.start.robot(), rng);
    if (joints && checker.isFree(*joints)) q.roots.push_back(*joints);
  }
  return q;
}

void BM_TransitCheck(benchmark::State& st) {
  const Queries q = makeQueries(static_cast<int>(st.range(0)), 20);
  TransitPlanner planner(*q.world, {}, 1);
  planner.setObstacles(q.start);
  size_t k = 0;
  for (auto _ : st) benchmark::DoNotOptimize(planner.isFree(q.roots[k++ % q.roots.size()]));
}

void BM_ExistsPath(benchmark::State& st) {
  const Queries q = makeQueries(static_cast<int>(st.range(0)), 40);
  std::vector<double> ms;
  long found = 0, checks = 0;
  for (auto _ : st) {
    TransitPlanner planner(*q.world, {}, 3);
    planner.setObstacles(q.start);
    for (const panda::Joints& root : q.roots) {
      const auto t0 = std::chrono::steady_clock::now();
      found += planner.plan(q.start.robot(), root).has_value();
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    checks += planner.collisionChecks();
  }
  std::sort(ms.begin(), ms.end());
  st.counters["median_ms"] = ms[ms.size() / 2];
  st.counters["p90_ms"] = ms[ms.size() * 9 / 10];
  st.counters["found"] = static_cast<double>(found) / static_cast<double>(ms.size());
  st.counters["queries"] = static_cast<double>(q.roots.size());
  st.counters["checks_per_query"] = static_cast<double>(checks) / static_cast<double>(ms.size());
}

BENCHMARK(BM_TransitCheck)->Arg(9)->Arg(20)->Arg(36)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ExistsPath)->Arg(9)->Arg(20)->Arg(36)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
