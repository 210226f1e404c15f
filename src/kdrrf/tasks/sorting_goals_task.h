// Sorting with goal regions (paper Sec. V, eqs. 2-3): every object of class i must have its centre
// inside the class's goal rectangle G_i (scene.goal_regions); the heuristic is the sum of squared
// distances of the objects to their goal centres. Formulas and choices: docs/tasks.md.
#pragma once

#include <vector>

#include "kdrrf/tasks/task.h"

namespace kdrrf {

class SortingGoalsTask final : public Task {
 public:
  // Throws std::invalid_argument unless every class among the objects has exactly one goal region.
  explicit SortingGoalsTask(const Scene& scene);

  std::string name() const override { return "sorting-goals"; }
  // Eq. (2): for all i, j in B_i: |x_j - x_Gi| <= size_x/2 and |y_j - y_Gi| <= size_y/2.
  bool goal(const State& q, const Pose2& tcp) const override;
  // Eq. (3): h_s = sum_i sum_{j in B_i} (x_j - x_Gi)^2 + (y_j - y_Gi)^2.
  double heuristic(const State& q, const Pose2& tcp) const override;
  // (2 (x_j - x_Gi), 2 (y_j - y_Gi), 0).
  std::vector<Eigen::Vector3d> objectGradients(const State& q, const Pose2& tcp) const override;

  // Each object's distance to its goal rectangle (0 inside), summed.
  double leastObjectTravel(const State& q) const override;

  // The goal region of each object.
  const GoalRegion& regionOf(int object) const { return object_region_[object]; }

 private:
  std::vector<GoalRegion> object_region_;
};

}  // namespace kdrrf
