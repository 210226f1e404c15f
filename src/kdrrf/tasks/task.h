// A task (paper Sec. III-A, V): a goal criterion g(q), a heuristic h(q) that falls as the state nears
// the goal, and the gradient of h with respect to each object's pose, which task-oriented root
// sampling uses (Sec. IV-A). Tasks know nothing of planners.
//
// A task sees the state and the tool centre point's planar pose (x, y, yaw), which the caller
// already has from kinematics; it never runs MuJoCo itself, so tasks are cheap and thread-safe.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kdrrf/model/scene.h"
#include "kdrrf/world/state.h"

namespace kdrrf {

class Task {
 public:
  virtual ~Task() = default;

  // The registry name ("grasping", "relocating", "sorting", "sorting-goals").
  virtual std::string name() const = 0;
  // g(q): whether the state satisfies the task's goal.
  virtual bool goal(const State& q, const Pose2& tcp) const = 0;
  // h(q) >= 0, lower is closer to the goal.
  virtual double heuristic(const State& q, const Pose2& tcp) const = 0;
  // For each object i, (dh/dx_i, dh/dy_i, dh/dyaw_i). The default is central differences with step
  // `kGradientStep`; tasks override it where the derivative is easy to write down.
  virtual std::vector<Eigen::Vector3d> objectGradients(const State& q, const Pose2& tcp) const;

  // A lower bound on the planar distance (m) the objects' centres must travel, summed, for the goal
  // to hold from q; NaN where the task has no simple one (grasping, sorting without goals). The
  // bench reports it beside the travel a run made, to tell a long task from a wasteful plan.
  virtual double leastObjectTravel(const State& q) const;

  // The gradient by central differences, whatever the task overrides (tests compare against it).
  std::vector<Eigen::Vector3d> numericObjectGradients(const State& q, const Pose2& tcp) const;

  static constexpr double kGradientStep = 1e-5;
};

}  // namespace kdrrf
