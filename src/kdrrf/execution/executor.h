// Where plans are carried out (Alg. 1, lines 7-8): follow a transit path, execute controls, observe
// the state. The simulated executor stands in for the real robot; a hardware driver would
// implement the same interface.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "kdrrf/planners/motion_segment.h"
#include "kdrrf/planners/transit_planner.h"
#include "kdrrf/world/state.h"
#include "kdrrf/world/world.h"

namespace kdrrf {

// The time a straight joint-space segment from a to b takes with no joint moving faster than half
// its velocity limit: the simple executor's transit speed, where the arm is set kinematically (the
// full executor's servo needs the acceleration bounded too: transit_timing.h).
inline double halfSpeedSeconds(const panda::Joints& a, const panda::Joints& b) {
  double seconds = 0;
  for (int j = 0; j < panda::kDof; ++j)
    seconds = std::max(seconds, std::abs(b[j] - a[j]) / (0.5 * panda::kJointVelocityLimit[j]));
  return seconds;
}

// One recorded instant of the executed trajectory.
struct TrajectoryFrame {
  double time = 0;            // s of executed (simulated) time
  enum class Phase { Start, Transit, Rearrange } phase = Phase::Start;
  int cycle = 0;              // planning cycle that produced the motion
  int action = 0;             // rearranging actions executed so far
  panda::Joints robot{};
  double tcp[4] = {0, 0, 0, 0};  // x, y, z, yaw of the tool centre point
  std::vector<Pose2> objects;
  // Each object's full pose [x, y, z, qw, qx, qy, qz], from an executor whose objects leave the
  // plane (the full-physics one); empty otherwise.
  std::vector<std::array<double, 7>> objects_3d;
};
const char* toString(TrajectoryFrame::Phase p);

struct ExecutionReport {
  bool ok = true;             // false: the motion hit something it must not (the run stops)
  bool aborted = false;       // a control was refused before it left Q_valid; the rest was dropped
  std::string reason;
  int executed_controls = 0;
  // Transit only: what the motion did, measured at every physics step.
  int robot_object_contacts = 0;   // steps in which the arm touched an object
  double duration_s = 0;           // executed time
  double tool_path_m = 0;          // tool centre point travel
  double tool_straight_m = 0;      // straight-line distance between the tool's first and last point
  double max_displacement_m = 0;   // largest object displacement since the transit began
  // The object that moved farther than the transit tolerance; the transit stopped there (ok stays
  // true: nothing invalid happened, but the segment's controls no longer fit) and the loop replans.
  int displaced_object = -1;
  // Where displaced_object >= 0 (either executor): the transit's steps in which the arm
  // touched that object, and the step that stopped the transit, each with the tool's and the
  // object's speed after it and the object's contacts in it: what kicked or dragged the object.
  struct ContactStep {
    double t_s = 0;  // since the transit began
    double tool_speed_mps = 0, object_speed_mps = 0;
    std::array<double, 3> tool_velocity_mps{};  // over the step, world frame
    std::vector<ObjectContact> contacts;
  };
  std::vector<ContactStep> displacing_steps;
  // The collision reflex stopped the motion (the full-physics executor): an external joint torque
  // or contact force above the robot's thresholds, or a tracking error above its bound. ok stays
  // true and the loop replans from the observed state.
  bool reflex = false;
};

// One step of a transit's contact account: `t_s` since the transit began, the tool's velocity over
// the step, the object's planar speed after it (its x, y velocity), its contacts in the step.
inline ExecutionReport::ContactStep contactStep(double t_s, const Eigen::Vector3d& tool_velocity, double object_vx,
                                               double object_vy, std::vector<ObjectContact> contacts) {
  return {t_s, tool_velocity.norm(), std::hypot(object_vx, object_vy),
          {tool_velocity.x(), tool_velocity.y(), tool_velocity.z()}, std::move(contacts)};
}

// A transit's steps in which the arm touched objects (a handful in a transit, if any), kept so that
// a transit stopped by a displaced object can say what moved it (displacing_steps). At most
// kMaxSteps: a long drag past that loses its later steps, never the stopping one.
class TouchLog {
 public:
  static constexpr size_t kMaxSteps = 64;
  void add(int object, ExecutionReport::ContactStep step) {
    if (steps_.size() < kMaxSteps) steps_.emplace_back(object, std::move(step));
  }
  // The logged steps that touched `object`, in order, then `stop` (the step that stopped the
  // transit, made only when it is not the last of them already).
  template <class MakeStop>
  std::vector<ExecutionReport::ContactStep> stepsOf(int object, double stop_t_s, MakeStop make_stop) const {
    std::vector<ExecutionReport::ContactStep> out;
    for (const auto& [i, step] : steps_)
      if (i == object) out.push_back(step);
    if (out.empty() || out.back().t_s != stop_t_s) out.push_back(make_stop());
    return out;
  }

 private:
  std::vector<std::pair<int, ExecutionReport::ContactStep>> steps_;
};

class Executor {
 public:
  virtual ~Executor() = default;
  // The state as perceived: arm joints from proprioception, objects from (noisy) perception.
  virtual State observe() = 0;
  // The closed loop hands over the whole segment before it calls follow() and execute() on its
  // parts, for an executor that carries a segment out as one (the Python module's bridge gives a
  // robot driver the transit, the controls and the states the planner predicts after each).
  virtual void beginSegment(const MotionSegment& /*segment*/) {}
  // Moves the arm along a joint path in free space (Q^R_free), objects as physics has them. Stops
  // at the first step that leaves Q_valid (ok = false) or moves an object farther than
  // transitTolerance() from where the transit found it (displaced_object >= 0). A path that starts
  // against the table or an obstacle (the loop's leave-contact move, where a push was stopped
  // there) may touch them until the arm is first clear of them; an executor whose arm can end a
  // push in such a contact (the full-physics one) allows that.
  virtual ExecutionReport follow(const JointPath& path) = 0;
  // Applies each twist for `duration` seconds through the Jacobian projection.
  virtual ExecutionReport execute(const std::vector<Twist2>& controls, double duration) = 0;
  // Holds the arm still until the objects have come to rest, so that the next observation (and a
  // transit planned on it) sees where they stay. The closed loop calls it after every segment.
  virtual void settle() {}
  // Whether the goal seen on the last observation should be looked at again before the run ends
  // on it: some objects were not seen (camera+confirm: their tags were missed, their poses are
  // stale). The loop then moves the arm back to where the run started and observes again.
  virtual bool confirmGoal() const { return false; }
  // Why the world can no longer be rearranged (an object left the table or tipped over, naming
  // it), or "": the loop stops there. Executors whose objects cannot leave the plane return "".
  virtual std::string lost() const { return ""; }
  // "simple" or "full": the kind of world the plan is carried out in, for the run file.
  virtual const char* kind() const { return "simple"; }
  // m: how far a transit may move an object before it is stopped; infinity: never stopped.
  virtual double transitTolerance() const { return std::numeric_limits<double>::infinity(); }
  // The frames recorded so far, and the labels for the next ones.
  virtual const std::vector<TrajectoryFrame>& trajectory() const = 0;
  virtual void setLabels(int cycle, int action) = 0;
  // The state as it really is, where the executor can know it (a simulation); nullopt for a real
  // robot, whose only knowledge is observe().
  virtual std::optional<State> groundTruth() const { return std::nullopt; }
};

}  // namespace kdrrf
