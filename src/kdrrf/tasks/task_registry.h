// The one place where tasks are registered and chosen by name (scene.task.type). Each task declares
// its numeric parameters with a default and a valid range; makeTask validates scene.task.params
// against the declarations before building the task.
//
//   type            parameter           default  range          meaning
//   grasping        eps_alpha           0.2      (0, pi/4]      yaw tolerance to a grasp angle (rad)
//                   w_d                 0.7      [0, 100]       weight of the TCP-target distance
//                   w_a                 0.3      [0, 100]       weight of the yaw error
//                   region_half_depth   0.015    (0, 0.05]      G_R half size along tool x (m)
//                   region_half_width   0.015    (0, 0.04]      G_R half size along tool y (m)
//   relocating      goal_x, goal_y      required on the table   goal centre (m)
//                   goal_radius         0.1      (0, 0.5]       goal radius (m)
//   sorting         eps_d               0.05     (0, 0.5]       hull separation (m)
//                   w_compact           1        [0, 100]       weight of the compactness term
//                   w_separate          1        [0, 100]       weight of the separation term
//   sorting-goals   (none)
// Formulas: docs/tasks.md.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "kdrrf/model/scene.h"
#include "kdrrf/tasks/task.h"

namespace kdrrf {

// A declared task parameter.
struct TaskParamInfo {
  std::string name;
  double default_value = 0;  // NaN when required
  double min = 0, max = 0;   // valid range, [min, max] or (min, max] when min_open
  bool min_open = false;
  bool required = false;
  std::string description;
};

// The registered task types, in registration order.
const std::vector<std::string>& taskTypes();
// The parameters a task type declares; throws std::invalid_argument ("task.type: ...") for an
// unknown type.
const std::vector<TaskParamInfo>& taskParams(const std::string& type);
// spec.params checked against the declarations and completed with the defaults: every declared
// parameter, by name. Throws std::invalid_argument naming "task.<param>" and the reason for an
// unknown name, a missing required parameter or a value out of range (NaN included).
std::map<std::string, double> resolveTaskParams(const TaskSpec& spec);
// The task of scene.task, built for the scene's objects (states given to it must have them).
// Throws std::invalid_argument for bad parameters (as resolveTaskParams) and for a scene the task
// cannot work on (no target, a single class, a class without a goal region, ...).
std::unique_ptr<Task> makeTask(const Scene& scene);

}  // namespace kdrrf
