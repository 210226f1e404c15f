// The run-file reader of `render` and `view` (viz/run_file.cpp), with the scene it embeds.
#include "fuzz_support.h"
#include "kdrrf/viz/run_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const kdrrf::viz::RunFile run = kdrrf::viz::parseRunFile(kdrrf::fuzz::text(data, size), "fuzz.json");
    // What the pictures index by must agree with the scene it came with.
    for (const kdrrf::viz::RunFrame& f : run.trajectory)
      if (f.objects.size() != run.scene.objects.size()) kdrrf::fuzz::broken("a frame's objects differ from the scene's");
    if (run.final_objects.size() != run.scene.objects.size()) kdrrf::fuzz::broken("final objects differ from the scene's");
  } catch (const kdrrf::viz::RunFileError&) {
  }
  return 0;
}
