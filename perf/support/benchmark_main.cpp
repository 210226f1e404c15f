// The main of every benchmark binary: MuJoCo's error handlers first (they throw instead of
// waiting for Enter), then Google Benchmark's usual flags and runs.
#include <benchmark/benchmark.h>

#include "kdrrf/model/mujoco_support.h"

int main(int argc, char** argv) {
  kdrrf::installMujocoHandlers();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
