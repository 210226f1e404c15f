// Cost of the transition function Gamma per simulated second, for N = 9, 20 and 36 objects in a
// grid on the table, with the tool pushing into the clutter (contacts) or moving beside it; and,
// next to it, the full-physics executor's world doing the same push. Gamma's second
// argument is the planner model's friction cone (0 pyramidal, the default; 1 elliptic), its third
// the active set (0: every object live; 1: the objects the push cannot reach frozen,
// TransitionParams::freeze_unreachable), side by side.
// Run: ./build/transition_benchmark  (reports real time per simulated second as "time").
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "kdrrf/execution/full_executor.h"
#include "kdrrf/model/mjcf_builder.h"
#include "kdrrf/world/kinematics.h"
#include "kdrrf/world/transition.h"

namespace {

using namespace kdrrf;

Scene gridScene(int n) {
  Scene s;
  s.name = fmt::format("grid{}", n);
  const int cols = 6;
  for (int i = 0; i < n; ++i) {
    ObjectSpec o;
    o.id = fmt::format("o{}", i);
    o.pose = {0.5 + 0.07 * (i / cols), -0.175 + 0.07 * (i % cols), 0.0};
    s.objects.push_back(o);
  }
  return s;
}

void runGamma(benchmark::State& st, bool into_clutter) {
  const int n = static_cast<int>(st.range(0));
  Scene scene = gridScene(n);
  scene.physics.friction_cone = st.range(1) ? FrictionCone::Elliptic : FrictionCone::Pyramidal;
  World world(scene);
  MjDataPtr d = world.makeData();
  Rng rng(1);
  const Pose2 start = into_clutter ? Pose2{0.43, 0.035, kPi / 2} : Pose2{0.35, 0.0, 0.0};
  const auto joints = solvePlanarIk(world, d.get(), start, world.scene().robot.push_height,
                                    {0, 0.3, 0, -2.2, 0, 2.5, 0.8}, rng);
  if (!joints) {
    st.SkipWithError("no IK solution for the start pose");
    return;
  }
  State q(n);
  q.setRobot(*joints);
  for (int i = 0; i < n; ++i) q.setObject(i, world.scene().objects[i].pose);
  TransitionParams params;
  params.freeze_unreachable = st.range(2) != 0;
  TransitionFunction gamma(world, params);
  ObjectFreeze freeze(world, params.freeze_reach_margin);
  const Twist2 v = into_clutter ? Twist2{0.15, 0.0, 0.0} : Twist2{0.0, 0.15, 0.0};
  const double duration = 0.4;
  long contacts = 0, frozen = 0, redos = 0;
  for (auto _ : st) {
    const TransitionResult r = gamma(d.get(), freeze, q, v, duration);
    frozen += r.frozen_objects, redos += r.freeze_redos;
    if (!r.ok()) {
      st.SkipWithError(r.reason.c_str());
      return;
    }
    contacts += static_cast<long>(r.touched_objects.size());
    benchmark::DoNotOptimize(r.state);
  }
  // Real time per simulated second: scale the per-iteration time by 1 / duration.
  st.counters["sim_s_per_wall_s"] =
      benchmark::Counter(duration * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
  st.counters["touched"] = static_cast<double>(contacts) / static_cast<double>(st.iterations());
  st.counters["steps"] = gamma.stepsFor(duration);
  st.counters["frozen"] = static_cast<double>(frozen) / static_cast<double>(st.iterations());
  st.counters["redos"] = static_cast<double>(redos) / static_cast<double>(st.iterations());
}

// The same push in the full-physics world: free boxes under gravity with table contacts at a
// 2 ms step, the arm torque-driven by its servo. A fresh executor per iteration (not timed), so
// that every iteration pushes the same clutter.
void runFull(benchmark::State& st, bool into_clutter) {
  const int n = static_cast<int>(st.range(0));
  Scene scene = gridScene(n);
  World world(scene);
  MjDataPtr d = world.makeData();
  Rng rng(1);
  const Pose2 start = into_clutter ? Pose2{0.43, 0.035, kPi / 2} : Pose2{0.35, 0.0, 0.0};
  const auto joints = solvePlanarIk(world, d.get(), start, scene.robot.push_height, {0, 0.3, 0, -2.2, 0, 2.5, 0.8}, rng);
  if (!joints) {
    st.SkipWithError("no IK solution for the start pose");
    return;
  }
  scene.robot.initial_joints = *joints;
  const State q = World(scene).initialState();
  const Twist2 v = into_clutter ? Twist2{0.15, 0.0, 0.0} : Twist2{0.0, 0.15, 0.0};
  const double duration = 0.4;
  for (auto _ : st) {
    st.PauseTiming();
    FullExecutor exec(scene, q, {}, {}, 1, 1e9);
    st.ResumeTiming();
    const ExecutionReport r = exec.execute({v}, duration);
    if (!r.ok || r.aborted) {
      st.SkipWithError(r.reason.c_str());
      return;
    }
    benchmark::DoNotOptimize(exec.time());
  }
  st.counters["sim_s_per_wall_s"] =
      benchmark::Counter(duration * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
  st.counters["steps"] = std::lround(duration / fullPhysicsTimestep(scene));
}

void BM_FullWorldIntoClutter(benchmark::State& st) { runFull(st, true); }
void BM_FullWorldFreeMotion(benchmark::State& st) { runFull(st, false); }
BENCHMARK(BM_FullWorldIntoClutter)->Arg(9)->Arg(20)->Arg(36)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FullWorldFreeMotion)->Arg(9)->Arg(20)->Arg(36)->Unit(benchmark::kMillisecond);

void BM_GammaIntoClutter(benchmark::State& st) { runGamma(st, true); }
void BM_GammaFreeMotion(benchmark::State& st) { runGamma(st, false); }

BENCHMARK(BM_GammaIntoClutter)->ArgsProduct({{9, 20, 36}, {0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GammaFreeMotion)->ArgsProduct({{9, 20, 36}, {0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);

}  // namespace
