// An executor that is a second MuJoCo world, standing in for the real robot. Its physics and
// perception may differ from the planner's model (all seeded per trial):
//  - physics mismatch: each object's friction, mass and size scaled by a factor drawn uniformly
//    in [1 - spread, 1 + spread];
//  - observation noise: Gaussian noise on each object's observed position and yaw;
//  - disturbances: every `disturbance_period` seconds of execution, one random object is given a
//    planar velocity of `disturbance_speed` in a random direction (the dhRRT paper's
//    non-deterministic physics test), applied at the next control boundary.
// With every perturbation at zero it reproduces the planner's prediction exactly. A control that
// would leave Q_valid (arm on an obstacle or the table, an object off the table, a failed
// projection) is refused as a real arm's guard would: the world returns to where that control
// started and the rest of the segment is dropped, so that the closed loop replans. A transit is
// watched at every physics step: it stops where it leaves Q_valid or moves an object more than
// the transit tolerance (2 mm by default).
#pragma once

#include <cstdint>
#include <memory>

#include "kdrrf/execution/executor.h"
#include "kdrrf/model/random.h"
#include "kdrrf/world/kinematics.h"
#include "kdrrf/world/transition.h"

namespace kdrrf {

struct ExecutorPerturbation {
  double friction_spread = 0;    // relative
  double mass_spread = 0;        // relative
  double size_spread = 0;        // relative
  double position_noise = 0;     // m, standard deviation
  double yaw_noise = 0;          // rad, standard deviation
  double disturbance_period = 0;  // s; 0 = off
  double disturbance_speed = 0.4;  // m/s
  bool any() const {
    return friction_spread > 0 || mass_spread > 0 || size_spread > 0 || position_noise > 0 || yaw_noise > 0 ||
           disturbance_period > 0;
  }
};

// The scene with each object's friction, mass and size drawn as the perturbation says. A box whose
// drawn growth would make it overlap a neighbour or an obstacle at its start pose grows less.
Scene perturbScene(const Scene& scene, const ExecutorPerturbation& p, Rng& rng);
// Perception: Gaussian noise on each object's observed position and yaw, drawn from rng.
void addObservationNoise(State& q, const ExecutorPerturbation& p, Rng& rng);

class SimulatedExecutor : public Executor {
 public:
  // `initial` is the true start state (the planner's first observation is observe()).
  SimulatedExecutor(const Scene& scene, const State& initial, TransitionParams gamma_params,
                    ExecutorPerturbation perturbation, std::uint64_t seed, double record_period = 0.04);

  State observe() override;
  ExecutionReport follow(const JointPath& path) override;
  ExecutionReport execute(const std::vector<Twist2>& controls, double duration) override;
  const std::vector<TrajectoryFrame>& trajectory() const override { return frames_; }
  // Until every object is slower than kRestSpeed (and kRestYawRate), at most kSettleMaxS.
  void settle() override;
  double transitTolerance() const override { return transit_tolerance_; }
  void setTransitTolerance(double metres) { transit_tolerance_ = metres; }
  void setLabels(int cycle, int action) override { cycle_ = cycle, action_ = action; }

  // The true state of the executor's world (no noise).
  State trueState() const;
  std::optional<State> groundTruth() const override { return trueState(); }
  const World& world() const { return *world_; }
  const mjData* data() const { return data_.get(); }
  double time() const { return time_; }

 private:
  void record(TrajectoryFrame::Phase phase);
  void maybeDisturb();
  // One physics step with the arm held at its joints, at rest.
  void holdArmStep(const panda::Joints& arm);

  Rng rng_;
  ExecutorPerturbation perturbation_;
  std::unique_ptr<World> world_;
  MjDataPtr data_;
  std::unique_ptr<TransitionFunction> gamma_;
  std::vector<TrajectoryFrame> frames_;
  double record_period_;
  double transit_tolerance_ = 0.002;  // m (a transit should move nothing)
  // At rest: every object slower than this (m/s, and rad/s for yaw), checked each step.
  static constexpr double kRestSpeed = 1e-3, kRestYawRate = 1e-2, kSettleMaxS = 1.0;
  double time_ = 0, last_record_ = -1, next_disturbance_ = 0;
  int cycle_ = 0, action_ = 0;
};

}  // namespace kdrrf
