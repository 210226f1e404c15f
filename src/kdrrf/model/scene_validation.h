// The rules a scene must satisfy before anything is built from it: numbers in range, unique ids,
// objects on the table and apart, a task the tasks layer knows with the targets and goal regions it
// needs. The YAML reader (model/scene_io.h) applies them to every file it loads; code that builds
// scenes (the scene generator, tests) can apply them directly.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "kdrrf/model/scene.h"

namespace kdrrf {

// The task types the tasks layer provides (keep in step with its registry).
inline constexpr std::array<const char*, 4> kTaskTypes = {"grasping", "relocating", "sorting", "sorting-goals"};

// Why a scene is invalid. `field` names the offending value as the scene file does
// (docs/scene-format.md), e.g. "objects[3].size[0]", so that a reader can point at its line.
struct SceneProblem {
  std::string field;
  std::string reason;
};

// The first problem found, or nothing for a valid scene. Values are checked before the relations
// between them, so a broken size is reported rather than the overlap it causes.
std::optional<SceneProblem> findSceneProblem(const Scene& scene);

}  // namespace kdrrf
