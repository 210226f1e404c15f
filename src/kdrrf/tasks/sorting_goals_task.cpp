#include "kdrrf/tasks/sorting_goals_task.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

namespace kdrrf {

SortingGoalsTask::SortingGoalsTask(const Scene& scene) {
  std::map<int, const GoalRegion*> by_class;
  for (const GoalRegion& g : scene.goal_regions) {
    if (!by_class.emplace(g.class_id, &g).second)
      throw std::invalid_argument(
          fmt::format("task 'sorting-goals': class {} has more than one goal region", g.class_id));
    if (!(g.size_x > 0 && g.size_y > 0))
      throw std::invalid_argument(fmt::format("task 'sorting-goals': the goal region of class {} has size {} x {}",
                                              g.class_id, g.size_x, g.size_y));
  }
  for (const ObjectSpec& o : scene.objects) {
    const auto it = by_class.find(o.class_id);
    if (it == by_class.end())
      throw std::invalid_argument(
          fmt::format("task 'sorting-goals': class {} (object '{}') has no goal region", o.class_id, o.id));
    object_region_.push_back(*it->second);
  }
}

bool SortingGoalsTask::goal(const State& q, const Pose2&) const {
  for (int j = 0; j < q.numObjects(); ++j) {
    const Pose2 p = q.object(j);
    const GoalRegion& g = object_region_[j];
    if (!(std::abs(p.x - g.center_x) <= g.size_x / 2 && std::abs(p.y - g.center_y) <= g.size_y / 2)) return false;
  }
  return true;
}

double SortingGoalsTask::heuristic(const State& q, const Pose2&) const {
  double h = 0;
  for (int j = 0; j < q.numObjects(); ++j) {
    const Pose2 p = q.object(j);
    const GoalRegion& g = object_region_[j];
    h += (p.x - g.center_x) * (p.x - g.center_x) + (p.y - g.center_y) * (p.y - g.center_y);
  }
  return h;
}

double SortingGoalsTask::leastObjectTravel(const State& q) const {
  double travel = 0;
  for (int j = 0; j < q.numObjects(); ++j) {
    const Pose2 p = q.object(j);
    const GoalRegion& g = object_region_[j];
    travel += std::hypot(std::max(0.0, std::abs(p.x - g.center_x) - g.size_x / 2),
                         std::max(0.0, std::abs(p.y - g.center_y) - g.size_y / 2));
  }
  return travel;
}

std::vector<Eigen::Vector3d> SortingGoalsTask::objectGradients(const State& q, const Pose2&) const {
  std::vector<Eigen::Vector3d> grad(q.numObjects());
  for (int j = 0; j < q.numObjects(); ++j) {
    const Pose2 p = q.object(j);
    const GoalRegion& g = object_region_[j];
    grad[j] = {2 * (p.x - g.center_x), 2 * (p.y - g.center_y), 0.0};
  }
  return grad;
}

}  // namespace kdrrf
