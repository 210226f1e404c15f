// A joint trajectory as a robot controller takes it: positions sampled at a fixed rate (1 kHz for
// the Franka), at rest before the first sample and after the last. Velocity, acceleration and jerk
// are the backward differences of the positions, as the robot's controller computes them, so a
// trajectory is within the limits exactly when its samples are.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "kdrrf/model/panda.h"
#include "kdrrf/world/full_world.h"
#include "kdrrf/world/kinematics.h"

namespace kdrrf {

// Velocity, acceleration and jerk bounds of the joints and of the tool centre point.
struct TrajectoryLimits {
  JointVector velocity, acceleration, jerk;  // rad/s, rad/s^2, rad/s^3 per joint
  double tool_speed = 0, tool_acceleration = 0, tool_jerk = 0;                      // m/s, m/s^2, m/s^3
  double tool_angular_speed = 0, tool_angular_acceleration = 0, tool_angular_jerk = 0;  // rad/s, ...

  // The Franka's published limits (model/panda.h).
  static TrajectoryLimits franka();
  // Every bound times (1 - margin); margin in [0, 1).
  TrajectoryLimits scaled(double margin) const;
};

// The arm of a MuJoCo model (the planner's World or the full executor's FullWorld): the tool site
// and the arm's qpos and dof addresses, for forward kinematics and the Jacobian.
struct ArmModel {
  const mjModel* model = nullptr;
  int tcp_site = -1;
  ArmIndices qpos{}, dofs{};
  static ArmModel of(const World& world);
  static ArmModel of(const FullWorld& world);
};

struct JointTrajectory {
  double rate = 1000;              // samples per second
  std::vector<JointVector> q;      // positions (rad); at rest before q.front() and after q.back()
  double duration() const { return q.empty() ? 0 : static_cast<double>(q.size() - 1) / rate; }
  // The order-th backward difference of the positions (1: velocity, 2: acceleration, 3: jerk), one
  // per sample, the rest before the first sample included.
  std::vector<JointVector> derivative(int order) const;
  // The position at `t` s (linear between samples, held after the last) and the velocity of the
  // sample interval that holds it: a reference for a servo running at another rate.
  void sample(double t, JointVector& position, JointVector& velocity) const;
};

// Which bound a trajectory comes closest to or exceeds.
enum class LimitKind {
  JointPosition, JointVelocity, JointAcceleration, JointJerk,
  ToolSpeed, ToolAcceleration, ToolJerk,
  ToolAngularSpeed, ToolAngularAcceleration, ToolAngularJerk,
};
inline constexpr int kNumLimitKinds = 10;
const char* toString(LimitKind k);  // "joint position", ..., "tool angular jerk"
const char* unitOf(LimitKind k);    // "rad/s", ...

// The largest value of one quantity over a trajectory (the rest around it included).
struct LimitPeak {
  LimitKind kind = LimitKind::JointVelocity;
  // Absolute value (norm for the tool's); a joint position as it is, against the nearer of its
  // two limits.
  double value = 0;
  double limit = 0;
  int joint = -1;    // 0-6 for a joint's, -1 for the tool's
  double time = 0;   // s from the first sample
  // value / limit; for a position, its distance from the middle of the joint's range over half
  // the range. Above 1: beyond the limit.
  double share = 0;
  double fraction() const { return share; }
  bool exceeded() const { return share > 1; }
  // "joint 2 acceleration 8.1 rad/s^2 at t = 0.412 s exceeds its limit 6.75 rad/s^2".
  std::string describe() const;
};

// The peak of every LimitKind (indexed by it): joints from the positions (within the published
// position limits, model/panda.h), the tool's from the forward kinematics of each sample on `arm`.
std::vector<LimitPeak> measurePeaks(const JointTrajectory& t, const TrajectoryLimits& limits, const ArmModel& arm);
// The peak over its limit with the largest fraction, or nullopt when every one is within.
std::optional<LimitPeak> worstViolation(const std::vector<LimitPeak>& peaks);

}  // namespace kdrrf
