// Relocating (paper Sec. V, defined as in Ren et al. IROS 2022): push the target object into a
// circular goal region on the table. Formulas and choices: docs/tasks.md.
#pragma once

#include <limits>

#include "kdrrf/tasks/task.h"

namespace kdrrf {

struct RelocatingParams {
  double goal_x = std::numeric_limits<double>::quiet_NaN();  // m, required
  double goal_y = std::numeric_limits<double>::quiet_NaN();  // m, required
  double goal_radius = 0.1;                                  // m
};

class RelocatingTask final : public Task {
 public:
  // Throws std::invalid_argument unless exactly one object is the target and the goal centre lies
  // on the table.
  RelocatingTask(const Scene& scene, const RelocatingParams& params);

  std::string name() const override { return "relocating"; }
  // |p_target - g| <= goal_radius.
  bool goal(const State& q, const Pose2& tcp) const override;
  // h = |p_tcp - p_target| + |p_target - g|.
  double heuristic(const State& q, const Pose2& tcp) const override;
  std::vector<Eigen::Vector3d> objectGradients(const State& q, const Pose2& tcp) const override;

  // The target's distance to the goal disc (0 inside).
  double leastObjectTravel(const State& q) const override;

  int target() const { return target_; }
  const RelocatingParams& params() const { return params_; }

 private:
  RelocatingParams params_;
  int target_ = -1;
};

}  // namespace kdrrf
