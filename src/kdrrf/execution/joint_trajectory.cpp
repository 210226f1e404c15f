#include "kdrrf/execution/joint_trajectory.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace kdrrf {

TrajectoryLimits TrajectoryLimits::franka() {
  TrajectoryLimits l;
  l.velocity = toVector(panda::kJointVelocityLimit);
  l.acceleration = toVector(panda::kJointAccelerationLimit);
  l.jerk = toVector(panda::kJointJerkLimit);
  l.tool_speed = panda::kToolSpeedLimit, l.tool_acceleration = panda::kToolAccelerationLimit;
  l.tool_jerk = panda::kToolJerkLimit;
  l.tool_angular_speed = panda::kToolAngularSpeedLimit;
  l.tool_angular_acceleration = panda::kToolAngularAccelerationLimit;
  l.tool_angular_jerk = panda::kToolAngularJerkLimit;
  return l;
}

TrajectoryLimits TrajectoryLimits::scaled(double margin) const {
  const double s = 1 - margin;
  TrajectoryLimits l = *this;
  l.velocity *= s, l.acceleration *= s, l.jerk *= s;
  l.tool_speed *= s, l.tool_acceleration *= s, l.tool_jerk *= s;
  l.tool_angular_speed *= s, l.tool_angular_acceleration *= s, l.tool_angular_jerk *= s;
  return l;
}

ArmModel ArmModel::of(const World& world) {
  ArmModel a;
  a.model = world.model();
  a.tcp_site = world.tcpSite();
  for (int j = 0; j < panda::kDof; ++j) a.qpos[j] = world.robotQpos(j), a.dofs[j] = world.robotDof(j);
  return a;
}

ArmModel ArmModel::of(const FullWorld& world) {
  return {world.model(), world.tcpSite(), world.armQpos(), world.armDofs()};
}

std::vector<JointVector> JointTrajectory::derivative(int order) const {
  std::vector<JointVector> x = q;
  if (x.empty()) return x;
  const JointVector rest = x.front();
  for (int k = 0; k < order; ++k) {
    // The sample before the first is the previous order's rest value: q.front() for positions,
    // zero for every derivative.
    JointVector prev = k == 0 ? rest : JointVector::Zero();
    for (JointVector& v : x) {
      const JointVector cur = v;
      v = (cur - prev) * rate;
      prev = cur;
    }
  }
  return x;
}

void JointTrajectory::sample(double t, JointVector& position, JointVector& velocity) const {
  const double x = std::max(0.0, t * rate);
  const size_t k = static_cast<size_t>(x);
  if (k + 1 >= q.size()) {
    position = q.back(), velocity.setZero();
    return;
  }
  const double f = x - static_cast<double>(k);
  position = q[k] + f * (q[k + 1] - q[k]);
  velocity = (q[k + 1] - q[k]) * rate;
}

const char* toString(LimitKind k) {
  static const char* const names[] = {"joint position", "joint velocity", "joint acceleration", "joint jerk",
                                      "tool speed", "tool acceleration", "tool jerk",
                                      "tool angular speed", "tool angular acceleration", "tool angular jerk"};
  return names[static_cast<int>(k)];
}

const char* unitOf(LimitKind k) {
  static const char* const units[] = {"rad", "rad/s", "rad/s^2", "rad/s^3", "m/s", "m/s^2", "m/s^3", "rad/s", "rad/s^2", "rad/s^3"};
  return units[static_cast<int>(k)];
}

std::string LimitPeak::describe() const {
  const std::string what = joint >= 0 ? fmt::format("joint {} {}", joint + 1, toString(kind) + 6)  // drop "joint "
                                      : std::string(toString(kind));
  return fmt::format("{} {:.4g} {} at t = {:.3f} s {} its limit {:.4g} {}", what, value, unitOf(kind), time,
                     exceeded() ? "exceeds" : "is within", limit, unitOf(kind));
}

namespace {

// Backward differences of a sequence of 3-vectors, the one before the first equal to `before`.
std::vector<Eigen::Vector3d> differences(const std::vector<Eigen::Vector3d>& x, const Eigen::Vector3d& before,
                                         double rate) {
  std::vector<Eigen::Vector3d> out(x.size());
  Eigen::Vector3d prev = before;
  for (size_t k = 0; k < x.size(); ++k) out[k] = (x[k] - prev) * rate, prev = x[k];
  return out;
}

void notePeak(LimitPeak& peak, double value, double time, int joint) {
  if (value > peak.value) peak.value = value, peak.time = time, peak.joint = joint, peak.share = value / peak.limit;
}

}  // namespace

std::vector<LimitPeak> measurePeaks(const JointTrajectory& t, const TrajectoryLimits& limits, const ArmModel& arm) {
  std::vector<LimitPeak> peaks(kNumLimitKinds);
  for (int i = 0; i < kNumLimitKinds; ++i) peaks[i].kind = static_cast<LimitKind>(i);
  if (t.q.empty()) return peaks;
  // Three samples of rest after the last close the trajectory, as the robot holds it there.
  JointTrajectory held = t;
  for (int k = 0; k < 3; ++k) held.q.push_back(t.q.back());
  const auto time_of = [&](size_t k) { return static_cast<double>(k) / t.rate; };
  LimitPeak& range = peaks[static_cast<int>(LimitKind::JointPosition)];
  range.share = -1;
  for (size_t k = 0; k < t.q.size(); ++k)
    for (int j = 0; j < panda::kDof; ++j) {
      const double lo = panda::kJointLower[j], hi = panda::kJointUpper[j], x = t.q[k][j];
      const double share = std::abs(x - 0.5 * (lo + hi)) / (0.5 * (hi - lo));
      if (share > range.share)
        range.share = share, range.value = x, range.limit = x < 0.5 * (lo + hi) ? lo : hi,
        range.time = time_of(k), range.joint = j;
    }
  const JointVector* bounds[] = {&limits.velocity, &limits.acceleration, &limits.jerk};
  for (int order = 1; order <= 3; ++order) {
    LimitPeak& peak = peaks[order];
    peak.share = -1;
    const std::vector<JointVector> x = held.derivative(order);
    for (size_t k = 0; k < x.size(); ++k)
      for (int j = 0; j < panda::kDof; ++j) {
        const double f = std::abs(x[k][j]) / (*bounds[order - 1])[j];
        if (f > peak.share)
          peak.share = f, peak.value = std::abs(x[k][j]), peak.limit = (*bounds[order - 1])[j], peak.time = time_of(k),
          peak.joint = j;
      }
  }

  // The tool: positions and the rotation between consecutive samples, from forward kinematics.
  MjDataPtr d = makeDataFor(arm.model);
  std::vector<Eigen::Vector3d> position(held.q.size()), omega(held.q.size());
  Eigen::Matrix3d prev_rotation;
  for (size_t k = 0; k < held.q.size(); ++k) {
    for (int j = 0; j < panda::kDof; ++j) d->qpos[arm.qpos[j]] = held.q[k][j];
    mujocoCall(d.get(), "mj_kinematics", [&] { mj_kinematics(arm.model, d.get()); });
    const TcpPose p = tcpPoseAt(d.get(), arm.tcp_site);
    position[k] = p.position;
    if (k == 0) prev_rotation = p.rotation;
    const Eigen::AngleAxisd turn(prev_rotation.transpose() * p.rotation);
    omega[k] = prev_rotation * turn.axis() * turn.angle() * t.rate;  // world frame
    prev_rotation = p.rotation;
  }
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> v = differences(position, position.front(), t.rate);
  const double linear[] = {limits.tool_speed, limits.tool_acceleration, limits.tool_jerk};
  const double angular[] = {limits.tool_angular_speed, limits.tool_angular_acceleration, limits.tool_angular_jerk};
  for (int order = 0; order < 3; ++order) {
    LimitPeak& lin = peaks[4 + order];
    LimitPeak& ang = peaks[7 + order];
    lin.limit = linear[order], ang.limit = angular[order];
    for (size_t k = 0; k < v.size(); ++k) notePeak(lin, v[k].norm(), time_of(k), -1), notePeak(ang, omega[k].norm(), time_of(k), -1);
    if (order < 2) v = differences(v, zero, t.rate), omega = differences(omega, zero, t.rate);
  }
  return peaks;
}

std::optional<LimitPeak> worstViolation(const std::vector<LimitPeak>& peaks) {
  std::optional<LimitPeak> worst;
  for (const LimitPeak& p : peaks)
    if (p.exceeded() && (!worst || p.fraction() > worst->fraction())) worst = p;
  return worst;
}

}  // namespace kdrrf
