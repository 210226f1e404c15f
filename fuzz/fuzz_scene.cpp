// The scene reader end to end: YAML text -> Scene (with every validation rule) -> MJCF -> a model
// MuJoCo compiles. A scene the reader accepts must build and compile (scene check promises it),
// and write back to YAML that reads as the same scene.
#include "fuzz_support.h"
#include "kdrrf/model/mjcf_builder.h"
#include "kdrrf/model/mujoco_support.h"
#include "kdrrf/model/scene_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  kdrrf::installMujocoHandlers();
  kdrrf::Scene scene;
  try {
    scene = kdrrf::parseScene(kdrrf::fuzz::text(data, size), "fuzz.yaml");
  } catch (const kdrrf::SceneError&) {
    return 0;  // refused with file:line: field: reason
  }
  if (!(kdrrf::parseScene(kdrrf::sceneToYaml(scene), "again.yaml") == scene))
    kdrrf::fuzz::broken("a scene does not read back as itself");
  // MujocoError here is a defect: validation let through a scene MuJoCo cannot compile.
  kdrrf::loadModelFromXml(kdrrf::buildSceneMjcf(scene), "fuzz.yaml");
  return 0;
}
