// What an executor watches while the arm follows a transit path (Executor::follow): the tool's
// path, the steps in which the arm touched objects, and how far each object has moved from where
// the transit found it. Both executors step their own physics and use this one account, so that a
// transit is judged, and reported, the same way in either.
#pragma once

#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include "kdrrf/execution/executor.h"
#include "kdrrf/world/state.h"

namespace kdrrf {

// WorldT is World or FullWorld: both read a State, an object's dofs and its contacts from mjData.
template <class WorldT>
class TransitGuard {
 public:
  // Starts the account at the state in `data`, whose kinematics are current, with the tool at
  // `tool_start`; `report` receives the figures (its other fields are the executor's).
  TransitGuard(const WorldT& world, const mjData* data, const Eigen::Vector3d& tool_start, double tolerance_m,
               ExecutionReport& report)
      : world_(world), data_(data), start_(world.readState(data)), tool_start_(tool_start), tool_(tool_start),
        tolerance_m_(tolerance_m), report_(report) {}

  // After each physics step: the time since the transit began and the tool's position now.
  void stepped(double t_s, const Eigen::Vector3d& tool, double dt) {
    report_.tool_path_m += (tool - tool_).norm();
    tool_velocity_ = (tool - tool_) / dt;
    tool_ = tool;
    t_s_ = t_s;
  }
  // The objects the arm touched in this step (none: no contact).
  void touched(const std::vector<int>& objects) {
    if (objects.empty()) return;
    ++report_.robot_object_contacts;
    for (const int i : objects) touches_.add(i, stepOf(i));
  }
  // Whether every object is within the tolerance of where the transit found it; every object's
  // displacement counts towards max_displacement_m. The first over it is the transit's
  // displaced_object, with the reason and the steps that moved it; false from then on. Where the
  // step has already stopped the transit (`stopped`: it left Q_valid), the displacements are only
  // measured.
  bool objectsInPlace(bool stopped = false) {
    const State q = world_.readState(data_);
    for (int i = 0; i < q.numObjects(); ++i) {
      const double d = std::hypot(q.object(i).x - start_.object(i).x, q.object(i).y - start_.object(i).y);
      report_.max_displacement_m = std::max(report_.max_displacement_m, d);
      if (!stopped && report_.displaced_object < 0 && d > tolerance_m_) {
        report_.displaced_object = i;
        report_.reason = fmt::format("transit moved object {} '{}' by {:.1f} mm (tolerance {:.1f} mm)", i,
                                     world_.scene().objects[i].id, 1000 * d, 1000 * tolerance_m_);
        report_.displacing_steps = touches_.stepsOf(i, t_s_, [&] { return stepOf(i); });
      }
    }
    return report_.displaced_object < 0;
  }
  // Where the arm came to: the straight distance from the tool's start.
  void finish(const Eigen::Vector3d& tool_end) { report_.tool_straight_m = (tool_end - tool_start_).norm(); }

 private:
  ExecutionReport::ContactStep stepOf(int i) const {
    const mjtNum* v = data_->qvel + world_.objectDof(i);
    return contactStep(t_s_, tool_velocity_, v[0], v[1], world_.objectContacts(data_, i));
  }

  const WorldT& world_;
  const mjData* data_;
  const State start_;
  const Eigen::Vector3d tool_start_;
  Eigen::Vector3d tool_;
  Eigen::Vector3d tool_velocity_ = Eigen::Vector3d::Zero();
  double t_s_ = 0;
  const double tolerance_m_;
  ExecutionReport& report_;
  TouchLog touches_;
};

}  // namespace kdrrf
