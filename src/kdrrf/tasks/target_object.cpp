#include "kdrrf/tasks/target_object.h"

#include <stdexcept>

#include <fmt/format.h>

namespace kdrrf {

int findTargetObject(const Scene& scene, const std::string& task_name) {
  int target = -1, count = 0;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    if (!scene.objects[i].target) continue;
    target = static_cast<int>(i);
    ++count;
  }
  if (count != 1)
    throw std::invalid_argument(
        fmt::format("task '{}': the scene needs exactly one object with target = true, it has {}", task_name, count));
  return target;
}

}  // namespace kdrrf
