#include "kdrrf/execution/full_executor.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "kdrrf/execution/transit_guard.h"
#include "kdrrf/execution/transit_timing.h"
#include "kdrrf/model/mjcf_builder.h"

namespace kdrrf {

FullExecutor::FullExecutor(const Scene& scene, const State& initial, TransitionParams projection,
                           ExecutorPerturbation perturbation, std::uint64_t seed, double record_period)
    : rng_(seed), tips_(scene.objects.size()), perturbation_(perturbation), projection_(projection), record_period_(record_period) {
  // The same draws, in the same order, as SimulatedExecutor's: one seed perturbs both alike.
  world_ = std::make_unique<FullWorld>(perturbScene(scene, perturbation_, rng_));
  data_ = world_->makeData();
  world_->loadState(initial, data_.get());
  dt_ = world_->model()->opt.timestep;
  hold();
  tau_ext_.setZero();
  next_disturbance_ = perturbation_.disturbance_period;
  record(TrajectoryFrame::Phase::Start);
}

JointVector FullExecutor::armQ() const {
  JointVector q;
  for (int j = 0; j < panda::kDof; ++j) q[j] = data_->qpos[world_->armQpos()[j]];
  return q;
}

JointVector FullExecutor::armQd() const {
  JointVector v;
  for (int j = 0; j < panda::kDof; ++j) v[j] = data_->qvel[world_->armDofs()[j]];
  return v;
}

void FullExecutor::hold() {
  q_ref_ = armQ();
  qd_ref_.setZero();
}

State FullExecutor::observe() {
  State q = world_->readState(data_.get());
  addObservationNoise(q, perturbation_, rng_);
  return q;
}

void FullExecutor::record(TrajectoryFrame::Phase phase) {
  const mjModel* m = world_->model();
  mujocoCall(data_.get(), "mj_kinematics", [&] { mj_kinematics(m, data_.get()); });
  TrajectoryFrame f;
  f.time = time_;
  f.phase = phase;
  f.cycle = cycle_;
  f.action = action_;
  const State q = world_->readState(data_.get());
  f.robot = q.robot();
  for (int i = 0; i < q.numObjects(); ++i) {
    f.objects.push_back(q.object(i));
    f.objects_3d.push_back(world_->objectPose(data_.get(), i));
  }
  const TcpPose p = tcpPoseAt(data_.get(), world_->tcpSite());
  f.tcp[0] = p.position.x(), f.tcp[1] = p.position.y(), f.tcp[2] = p.position.z(), f.tcp[3] = p.yaw();
  frames_.push_back(std::move(f));
  last_record_ = time_;
}

void FullExecutor::maybeRecord(TrajectoryFrame::Phase phase) {
  if (time_ - last_record_ >= record_period_ - 1e-9) record(phase);
}

void FullExecutor::maybeDisturb() {
  if (perturbation_.disturbance_period <= 0 || world_->numObjects() == 0) return;
  while (time_ + 1e-9 >= next_disturbance_) {
    const int i = uniformIndex(rng_, world_->numObjects());
    const double a = uniform(rng_, -kPi, kPi);
    mjtNum* qv = data_->qvel + world_->objectDof(i);  // a free joint's linear velocity, world frame
    qv[0] = perturbation_.disturbance_speed * std::cos(a);
    qv[1] = perturbation_.disturbance_speed * std::sin(a);
    next_disturbance_ += perturbation_.disturbance_period;
  }
}

// The servo: tau = M_arm (w^2 (q_ref - q) + 2 w (qd_ref - qd)) + the arm's gravity and Coriolis
// torques (as the robot compensates them itself), clamped to the torque limits; M_arm is the arm's
// block of the joint-space inertia (armature included). mj_step1 runs the position and velocity
// stages (contacts, J, qM, qfrc_bias); mj_step2 the rest with these torques.
FullExecutor::StepOutcome FullExecutor::step(const std::function<std::string()>& reference) {
  const mjModel* m = world_->model();
  mjData* d = data_.get();
  StepOutcome out;
  mujocoCall(d, "mj_step1", [&] { mj_step1(m, d); });
  if (reference) {
    out.stop = reference();
    if (!out.stop.empty()) return out;
  }
  for (int j = 0; j < panda::kDof; ++j) {
    const double lo = panda::kJointLower[j] + kReferenceLimitMargin, hi = panda::kJointUpper[j] - kReferenceLimitMargin;
    if (q_ref_[j] < lo || q_ref_[j] > hi) q_ref_[j] = std::clamp(q_ref_[j], lo, hi), qd_ref_[j] = 0;  // it waits there
  }
  const JointVector q = armQ(), qd = armQd();
  const JointVector accel = kBandwidth * kBandwidth * (q_ref_ - q) + 2 * kBandwidth * (qd_ref_ - qd);
  // M a with a zero outside the arm's dofs: its arm entries are M_arm accel (one sparse product).
  thread_local std::vector<mjtNum> padded, ma;
  padded.assign(m->nv, 0.0), ma.resize(m->nv);
  for (int j = 0; j < panda::kDof; ++j) padded[world_->armDofs()[j]] = accel[j];
  mj_mulM(m, d, ma.data(), padded.data());
  for (int j = 0; j < panda::kDof; ++j) {
    const int dof = world_->armDofs()[j];
    d->ctrl[j] = std::clamp(ma[dof] + d->qfrc_bias[dof], -kPandaTorqueLimit[j], kPandaTorqueLimit[j]);
  }
  mujocoCall(d, "mj_step2", [&] { mj_step2(m, d); });
  checkSimulationWarnings(d);
  time_ += dt_;

  // The reflex, on filtered estimates of the external joint torques and the arm's contact force.
  const double a = dt_ / (reflex_.filter_time + dt_);
  const Eigen::Vector3d force = world_->armContactForce(d);
  force_ext_ += a * (force - force_ext_);
  for (int j = 0; j < panda::kDof; ++j) {
    tau_ext_[j] += a * (d->qfrc_constraint[world_->armDofs()[j]] - tau_ext_[j]);
    if (std::abs(tau_ext_[j]) > reflex_.joint_torque[j]) {
      out.stop = fmt::format("collision reflex: joint {} external torque {:.1f} Nm > {:.0f} Nm", j + 1, tau_ext_[j],
                             reflex_.joint_torque[j]);
      break;
    }
    if (std::abs(q_ref_[j] - armQ()[j]) > reflex_.tracking_error) {
      out.stop = fmt::format("collision reflex: joint {} tracking error {:.3f} rad > {:.3f} rad", j + 1,
                             q_ref_[j] - armQ()[j], reflex_.tracking_error);
      break;
    }
  }
  for (int k = 0; k < 3 && out.stop.empty(); ++k)
    if (std::abs(force_ext_[k]) > reflex_.force)
      out.stop = fmt::format("collision reflex: contact force {:.1f} N along {} > {:.0f} N", force_ext_[k], "xyz"[k],
                             reflex_.force);
  out.reflex = !out.stop.empty();

  FullStepCheck c = world_->checkStep(d);
  for (const int i : c.off_table) world_->releaseFromTable(i);
  const int tipped = tips_.update(c.tilted, time_);
  if (c.object_lost < 0 && tipped >= 0) c.object_lost = tipped, c.lost = world_->describeTip(d, tipped);
  if (c.object_lost >= 0) {
    if (lost_.empty()) lost_ = c.lost;
    out.stop = c.lost, out.reflex = false;
  } else if (!out.reflex && c.validity != Validity::Valid) {
    out.stop = toString(c.validity), out.invalid = true, out.validity = c.validity;
  }
  return out;
}

// The arm follows the path stroke by stroke (transit_timing.h): each from rest to rest on one
// minimum-jerk profile within half the joint velocity and acceleration limits, then it holds the
// path's last configuration until it has settled there (at most kConvergeS). At a constant speed
// (the simple executor's timing, where the arm is set kinematically) the reference's velocity
// would jump at every waypoint, and the servo's response to a jump of v carries the arm about
// v / (omega e) on: 7-9 mm at the end of a 0.6 m/s descent, onto the table.
ExecutionReport FullExecutor::follow(const JointPath& path) {
  ExecutionReport report;
  if (path.size() < 2) return report;
  static constexpr double kConvergeS = 0.5, kConvergeQ = 1e-3, kConvergeQd = 1e-2;
  mujocoCall(data_.get(), "mj_kinematics", [&] { mj_kinematics(world_->model(), data_.get()); });
  TransitGuard guard(*world_, data_.get(), tcpPoseAt(data_.get(), world_->tcpSite()).position, transit_tolerance_,
                     report);
  const double start_time = time_;
  tau_ext_.setZero(), force_ext_.setZero();
  bool stopped = false;
  // A path may touch the table or an obstacle from its first step until it is first clear of them:
  // one that starts against them (a push stopped there; the loop leaves the contact,
  // ContactExit::leaveStaticContact) leaves them that way. (The contacts of the last step are
  // no test of where the arm starts: the servo holding it may have eased off by a hair, onto the
  // contact margin's other side.)
  bool leaving = true;
  // One step towards the reference; false when the transit stops there.
  const auto advance = [&] {
    StepOutcome o = step({});
    if (leaving && o.invalid && (o.validity == Validity::RobotObstacle || o.validity == Validity::RobotTable))
      o.stop.clear();
    else if (o.stop.empty())
      leaving = false;
    guard.stepped(time_ - start_time, tcpPoseAt(data_.get(), world_->tcpSite()).position, dt_);
    if (world_->checkStep(data_.get()).robot_touches_object) guard.touched(world_->armTouchedObjects(data_.get()));
    if (!o.stop.empty()) {
      report.reason = "transit: " + o.stop;
      report.reflex = o.reflex;
      report.ok = o.reflex;  // the reflex stops the arm; a collision or a lost object fails the run
      return false;
    }
    if (!guard.objectsInPlace()) return false;
    maybeRecord(TrajectoryFrame::Phase::Transit);
    return true;
  };
  if (smoother_) {
    // The smoothed trajectory (time_parametrization.h), from the path's start, sampled at each step.
    // Its waypoints are kept kReferenceLimitMargin inside the joint limits first, where the raw
    // reference would wait: the trajectory then slows to rest there instead of being stopped dead
    // at speed, which the servo would overshoot into the limit.
    JointPath inside = path;
    for (panda::Joints& w : inside)
      for (int j = 0; j < panda::kDof; ++j)
        w[j] = std::clamp(w[j], panda::kJointLower[j] + kReferenceLimitMargin, panda::kJointUpper[j] - kReferenceLimitMargin);
    SmoothSegment smooth;
    try {
      smooth = smoother_->transit(inside);
    } catch (const TrajectoryError& e) {
      report.ok = false, report.reason = std::string("transit: ") + e.what();
      return report;
    }
    const int steps = static_cast<int>(std::ceil(smooth.trajectory.duration() / dt_ - 1e-9));
    for (int s = 1; s <= steps && !stopped; ++s) {
      smooth.trajectory.sample(s * dt_, q_ref_, qd_ref_);
      stopped = !advance();
    }
  } else {
    for (const TransitStroke& stroke : transitStrokes(path)) {
      if (stopped) break;
      const int steps = std::max(1, static_cast<int>(std::ceil(stroke.duration() / dt_ - 1e-9)));
      for (int s = 1; s <= steps && !stopped; ++s) {
        stroke.sample(static_cast<double>(s) / steps, steps * dt_, q_ref_, qd_ref_);
        stopped = !advance();
      }
    }
  }
  if (!stopped) {
    q_ref_ = toVector(path.back());
    qd_ref_.setZero();
    for (double t = 0; t < kConvergeS && !stopped; t += dt_) {
      if ((armQ() - q_ref_).cwiseAbs().maxCoeff() < kConvergeQ && armQd().cwiseAbs().maxCoeff() < kConvergeQd) break;
      stopped = !advance();
    }
  }
  if (stopped) hold();  // the robot halts where it was stopped
  report.duration_s = time_ - start_time;
  record(TrajectoryFrame::Phase::Transit);
  guard.finish(tcpPoseAt(data_.get(), world_->tcpSite()).position);
  return report;
}

// Each twist is projected at every step with the planner's J^+ (and its manifold feedback) on the
// arm's measured state; the joint velocities are integrated into the servo's reference, which
// starts from the measured joints at the segment's start and runs on through its controls as a
// motion generator's does: an arm held back by a jam falls behind it until the reflex stops it.
ExecutionReport FullExecutor::execute(const std::vector<Twist2>& controls, double duration) {
  if (smoother_) return executeSmoothed(controls, duration);
  ExecutionReport report;
  const int steps = std::max(1, static_cast<int>(std::lround(duration / dt_)));
  const mjModel* m = world_->model();
  const double height = world_->scene().robot.push_height;
  tau_ext_.setZero(), force_ext_.setZero();
  hold();
  for (const Twist2& v : controls) {
    maybeDisturb();
    const auto reference = [&]() -> std::string {
      const Jacobian jac = tcpJacobianAt(m, data_.get(), world_->tcpSite(), world_->armDofs());
      const TcpPose pose = tcpPoseAt(data_.get(), world_->tcpSite());
      double w = 0;
      std::string failure;
      const std::optional<JointVector> u = projectTwist(jac, pose, armQ(), v, height, projection_, w, failure);
      if (!u) return "projection failed: " + failure;
      qd_ref_ = *u;
      q_ref_ += dt_ * *u;
      return "";
    };
    std::string stop;
    bool reflex = false;
    for (int s = 0; s < steps && stop.empty(); ++s) {
      const StepOutcome o = step(reference);
      stop = o.stop, reflex = o.reflex;
      maybeRecord(TrajectoryFrame::Phase::Rearrange);
    }
    if (!stop.empty()) {
      hold();
      report.aborted = true;
      report.reflex = reflex;
      report.reason = fmt::format("rearranging action {} stopped: {}", action_ + 1, stop);
      if (!lost_.empty()) report.ok = false, report.reason = lost_;
      break;
    }
    ++action_;
    ++report.executed_controls;
  }
  hold();
  record(TrajectoryFrame::Phase::Rearrange);
  return report;
}

// The pushes as one smoothed trajectory (time_parametrization.h) from the arm's measured joints:
// the servo follows it; a control counts as executed once the trajectory has passed its end.
ExecutionReport FullExecutor::executeSmoothed(const std::vector<Twist2>& controls, double duration) {
  ExecutionReport report;
  tau_ext_.setZero(), force_ext_.setZero();
  hold();
  SmoothSegment smooth;
  try {
    smooth = smoother_->pushes(toJoints(armQ()), controls, duration);
  } catch (const TrajectoryError& e) {
    report.aborted = true;
    report.reason = fmt::format("rearranging action {} refused: {}", action_ + 1, e.what());
    record(TrajectoryFrame::Phase::Rearrange);
    return report;
  }
  const JointTrajectory& t = smooth.trajectory;
  const double start = time_;
  size_t next = 0;  // the control under way
  std::string stop;
  bool reflex = false;
  if (!controls.empty()) maybeDisturb();
  while (stop.empty() && next < controls.size()) {
    const StepOutcome o = step([&]() -> std::string {
      t.sample(time_ + dt_ - start, q_ref_, qd_ref_);
      return "";
    });
    stop = o.stop, reflex = o.reflex;
    maybeRecord(TrajectoryFrame::Phase::Rearrange);
    while (stop.empty() && next < controls.size() && (time_ - start) * t.rate >= smooth.control_ends[next] - 1e-6) {
      ++action_, ++report.executed_controls, ++next;
      if (next < controls.size()) maybeDisturb();
    }
  }
  if (!stop.empty()) {
    report.aborted = true;
    report.reflex = reflex;
    report.reason = fmt::format("rearranging action {} stopped: {}", action_ + 1, stop);
    if (!lost_.empty()) report.ok = false, report.reason = lost_;
  }
  hold();
  record(TrajectoryFrame::Phase::Rearrange);
  return report;
}

void FullExecutor::smoothWith(const SmoothingOptions& options) {
  smoother_.emplace(ArmModel::of(*world_), world_->scene().robot.push_height, projection_, options);
}

// As SimulatedExecutor::settle, on the free bodies' full velocities; an object that falls or tips
// meanwhile is lost() (the first one lost is the one named).
void FullExecutor::settle() {
  hold();
  const auto at_rest = [this] {
    for (int i = 0; i < world_->numObjects(); ++i) {
      const mjtNum* v = data_->qvel + world_->objectDof(i);
      if (std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) > kRestSpeed ||
          std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5]) > kRestYawRate)
        return false;
    }
    return true;
  };
  const double until = time_ + kSettleMaxS;
  bool waited = false;
  // A lost object goes on falling meanwhile (the trajectory shows it), until the wait's cap.
  while (!at_rest() && time_ < until) {
    step({});  // the arm holds
    waited = true;
    maybeRecord(TrajectoryFrame::Phase::Rearrange);
  }
  if (waited && last_record_ < time_) record(TrajectoryFrame::Phase::Rearrange);
}

}  // namespace kdrrf
