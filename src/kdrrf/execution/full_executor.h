// An executor in a world that differs from the planner's in kind: FullWorld's free
// boxes on a table under gravity and a torque-limited arm. The arm is driven as a Franka is under
// joint-velocity control: the commanded joint velocities (a transit path's, or a control's twist
// projected with the planner's J^+ on this arm's own state) are integrated into a reference that
// a joint impedance servo tracks with torques clamped to the published limits. Nothing is
// overwritten: a jammed object slows or deflects the arm and the tool can leave the manifold.
//
// The collision reflex (the Franka's: franka_ros2's default collision behaviour, upper nominal
// thresholds): it stops the motion when an external joint torque (MuJoCo's constraint force on an
// arm joint, low-pass filtered as the robot's estimate is) exceeds 35, 35, 32, 30, 29, 27, 24 Nm
// on joints 1-7, when the summed contact force on the arm exceeds 40 N along x, y or z, or when a
// joint lags its reference by more than kMaxTrackingError (ours: a servo saturated against
// something). The loop then observes and replans. An object that leaves the table or tips over
// stops the run with its name (lost()).
//
// Perturbations (mu, mass, size, observation noise, disturbances) are those of SimulatedExecutor.
#pragma once

#include <cstdint>
#include <memory>

#include "kdrrf/execution/simulated_executor.h"
#include "kdrrf/execution/time_parametrization.h"
#include "kdrrf/world/full_world.h"

namespace kdrrf {

struct ReflexThresholds {
  double joint_torque[7] = {35, 35, 32, 30, 29, 27, 24};  // Nm, franka_ros2 upper nominal defaults
  double force = 40;                                     // N per axis, the same source
  double filter_time = 0.01;                             // s, ours: the estimate's low-pass
  double tracking_error = 0.05;                          // rad, ours
};

class FullExecutor : public Executor {
 public:
  FullExecutor(const Scene& scene, const State& initial, TransitionParams projection, ExecutorPerturbation perturbation,
               std::uint64_t seed, double record_period = 0.04);

  State observe() override;
  ExecutionReport follow(const JointPath& path) override;
  ExecutionReport execute(const std::vector<Twist2>& controls, double duration) override;
  void settle() override;
  std::string lost() const override { return lost_; }
  const char* kind() const override { return "full"; }
  double transitTolerance() const override { return transit_tolerance_; }
  const std::vector<TrajectoryFrame>& trajectory() const override { return frames_; }
  void setLabels(int cycle, int action) override { cycle_ = cycle, action_ = action; }
  std::optional<State> groundTruth() const override { return world_->readState(data_.get()); }

  const FullWorld& world() const { return *world_; }
  const mjData* data() const { return data_.get(); }
  double time() const { return time_; }
  ReflexThresholds& reflex() { return reflex_; }
  // Follow jerk-limited trajectories (time_parametrization.h) made from each transit path and each
  // segment's pushes, as a robot commanded at 1 kHz would, instead of the raw segments.
  void smoothWith(const SmoothingOptions& options);
  bool smooth() const { return smoother_.has_value(); }

  // The servo's bandwidth (rad/s, ours): the joint errors are shaped by the arm's own inertia
  // matrix into a critically damped response at this rate on every joint (computed-torque PD), so
  // that heavy and light joints track alike and path corners do not overshoot. At the start pose
  // it gives joint 1 a stiffness of the order of libfranka's joint impedance example (600 Nm/rad).
  static constexpr double kBandwidth = 30;
  // The servo's reference stays this far inside the joint limits (rad, ours), as the Franka's
  // controller refuses commands past them, and waits there: a transit planned along a limit then
  // cannot carry the arm over it. A critically damped servo whose reference stops dead at speed v
  // overshoots by v / (e kBandwidth): at half the fastest joint's limit (2.61 rad/s) 0.016 rad,
  // inside this margin. The arm's true limits are still checked at every step.
  static constexpr double kReferenceLimitMargin = 0.02;

 private:
  // What a step did: "" when nothing stopped it, else why; `reflex` when the reflex did.
  struct StepOutcome {
    std::string stop;
    bool reflex = false;
    bool invalid = false;  // the arm left Q_valid (touched the table, an obstacle, itself, a limit)
    Validity validity = Validity::Valid;  // how, when invalid
  };
  // One physics step towards the reference (q_ref_, qd_ref_), which `reference` may update from
  // the step's position stage (J, the tool pose) before the torques are computed; then the reflex
  // and the validity checks. A failed reference returns its reason.
  StepOutcome step(const std::function<std::string()>& reference);
  ExecutionReport executeSmoothed(const std::vector<Twist2>& controls, double duration);
  void hold();  // reference: the arm where it is, at rest
  void record(TrajectoryFrame::Phase phase);
  void maybeRecord(TrajectoryFrame::Phase phase);
  void maybeDisturb();
  JointVector armQ() const;
  JointVector armQd() const;

  Rng rng_;
  TipWatch tips_;  // which tilts are tips
  ExecutorPerturbation perturbation_;
  TransitionParams projection_;
  ReflexThresholds reflex_;
  std::unique_ptr<FullWorld> world_;
  MjDataPtr data_;
  JointVector q_ref_, qd_ref_, tau_ext_;
  Eigen::Vector3d force_ext_ = Eigen::Vector3d::Zero();
  std::optional<TrajectoryGenerator> smoother_;
  std::vector<TrajectoryFrame> frames_;
  std::string lost_;
  double record_period_, dt_;
  double transit_tolerance_ = 0.002;
  static constexpr double kRestSpeed = 1e-3, kRestYawRate = 1e-2, kSettleMaxS = 1.0;
  double time_ = 0, last_record_ = -1, next_disturbance_ = 0;
  int cycle_ = 0, action_ = 0;
};

}  // namespace kdrrf
