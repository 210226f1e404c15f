// The single target object of the grasping and relocating tasks.
#pragma once

#include <string>

#include "kdrrf/model/scene.h"

namespace kdrrf {

// Index of the one object with target = true; throws std::invalid_argument (naming the task) when
// the scene has none or several.
int findTargetObject(const Scene& scene, const std::string& task_name);

}  // namespace kdrrf
