#include "kdrrf/execution/simulated_executor.h"

#include <cmath>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "kdrrf/execution/transit_guard.h"
#include "kdrrf/model/footprint.h"
#include "kdrrf/world/kinematics.h"

namespace kdrrf {

const char* toString(TrajectoryFrame::Phase p) {
  switch (p) {
    case TrajectoryFrame::Phase::Start: return "start";
    case TrajectoryFrame::Phase::Transit: return "transit";
    case TrajectoryFrame::Phase::Rearrange: return "rearrange";
  }
  return "unknown";
}

Scene perturbScene(const Scene& scene, const ExecutorPerturbation& p, Rng& rng) {
  Scene s = scene;
  const auto factor = [&rng](double spread) { return spread > 0 ? uniform(rng, 1 - spread, 1 + spread) : 1.0; };
  std::vector<double> size(s.objects.size(), 1.0);
  for (size_t i = 0; i < s.objects.size(); ++i) {
    ObjectSpec& o = s.objects[i];
    o.friction *= factor(p.friction_spread);
    o.mass *= factor(p.mass_spread);
    size[i] = factor(p.size_spread);
  }
  // Real boxes do not interpenetrate: a grown box that would overlap a neighbour or an obstacle at
  // its start pose (a packed scene) grows less. Each such pair halves the larger growth until they
  // clear; the draws are unchanged, and boxes no larger than drawn in the scene (factor <= 1) never
  // overlap, as the scene's own footprints do not (scene validation).
  const auto grown = [&](size_t i) {
    ObjectSpec o = scene.objects[i];
    o.size_x *= size[i], o.size_y *= size[i];
    return footprint(o);
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (size_t i = 0; i < size.size(); ++i) {
      if (size[i] <= 1.0) continue;
      bool clear = true;
      for (size_t j = 0; j < size.size() && clear; ++j)
        if (j != i && overlaps(grown(i), grown(j)) && size[i] >= size[j]) clear = false;
      for (const ObstacleSpec& w : scene.obstacles)
        if (clear && overlaps(grown(i), footprint(w))) clear = false;
      if (!clear) {
        // Below 1e-6 of growth the footprint is the scene's own (within kFootprintTolerance).
        size[i] = size[i] - 1.0 < 1e-6 ? 1.0 : 1.0 + (size[i] - 1.0) / 2;
        changed = true;
      }
    }
  }
  for (size_t i = 0; i < size.size(); ++i) {
    ObjectSpec& o = s.objects[i];
    o.size_x *= size[i], o.size_y *= size[i], o.size_z *= size[i];
  }
  return s;
}

SimulatedExecutor::SimulatedExecutor(const Scene& scene, const State& initial, TransitionParams gamma_params,
                                     ExecutorPerturbation perturbation, std::uint64_t seed, double record_period)
    : rng_(seed), perturbation_(perturbation), record_period_(record_period) {
  world_ = std::make_unique<World>(perturbScene(scene, perturbation_, rng_));
  data_ = world_->makeData();
  gamma_ = std::make_unique<TransitionFunction>(*world_, gamma_params);
  world_->loadState(initial, data_.get());
  next_disturbance_ = perturbation_.disturbance_period;
  record(TrajectoryFrame::Phase::Start);
}

State SimulatedExecutor::trueState() const { return world_->readState(data_.get()); }

namespace {

// Box-Muller on our own uniform draws (std::normal_distribution's output is library-defined).
double gaussian(Rng& rng) {
  const double u1 = uniform(rng, 0.0, 1.0), u2 = uniform(rng, 0.0, 1.0);
  return std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(2 * kPi * u2);
}

}  // namespace

void addObservationNoise(State& q, const ExecutorPerturbation& perturbation, Rng& rng) {
  if (perturbation.position_noise <= 0 && perturbation.yaw_noise <= 0) return;
  for (int i = 0; i < q.numObjects(); ++i) {
    Pose2 p = q.object(i);
    p.x += perturbation.position_noise * gaussian(rng);
    p.y += perturbation.position_noise * gaussian(rng);
    p.yaw = wrapAngle(p.yaw + perturbation.yaw_noise * gaussian(rng));
    q.setObject(i, p);
  }
}

State SimulatedExecutor::observe() {
  State q = trueState();
  addObservationNoise(q, perturbation_, rng_);
  return q;
}

void SimulatedExecutor::record(TrajectoryFrame::Phase phase) {
  TrajectoryFrame f;
  f.time = time_;
  f.phase = phase;
  f.cycle = cycle_;
  f.action = action_;
  const State q = trueState();
  f.robot = q.robot();
  for (int i = 0; i < q.numObjects(); ++i) f.objects.push_back(q.object(i));
  mujocoCall(data_.get(), "mj_kinematics", [&] { mj_kinematics(world_->model(), data_.get()); });
  const TcpPose p = tcpPose(*world_, data_.get());
  f.tcp[0] = p.position.x(), f.tcp[1] = p.position.y(), f.tcp[2] = p.position.z(), f.tcp[3] = p.yaw();
  frames_.push_back(std::move(f));
  last_record_ = time_;
}

void SimulatedExecutor::maybeDisturb() {
  if (perturbation_.disturbance_period <= 0 || world_->numObjects() == 0) return;
  while (time_ + 1e-9 >= next_disturbance_) {  // time_ sums steps: allow for rounding
    const int i = uniformIndex(rng_, world_->numObjects());
    const double a = uniform(rng_, -kPi, kPi);
    mjtNum* qv = data_->qvel + world_->objectDof(i);
    qv[0] = perturbation_.disturbance_speed * std::cos(a);
    qv[1] = perturbation_.disturbance_speed * std::sin(a);
    next_disturbance_ += perturbation_.disturbance_period;
  }
}

// The arm follows the path at half its joint-velocity limits, driven kinematically (qpos and qvel
// set every step); objects keep their own physics meanwhile. Every step is checked: the transit
// stops at the first that leaves Q_valid or moves an object too far, and the trajectory keeps
// that step so that pictures show where it happened.
ExecutionReport SimulatedExecutor::follow(const JointPath& path) {
  ExecutionReport report;
  if (path.size() < 2) return report;
  const mjModel* m = world_->model();
  const double dt = m->opt.timestep;
  mujocoCall(data_.get(), "mj_kinematics", [&] { mj_kinematics(m, data_.get()); });
  TransitGuard guard(*world_, data_.get(), tcpPose(*world_, data_.get()).position, transit_tolerance_, report);
  const double start_time = time_;
  bool stopped = false;
  for (size_t k = 1; k < path.size() && !stopped; ++k) {
    const panda::Joints& a = path[k - 1];
    const panda::Joints& b = path[k];
    const int steps = std::max(1, static_cast<int>(std::ceil(halfSpeedSeconds(a, b) / dt)));
    for (int s = 1; s <= steps && !stopped; ++s) {
      const double t = static_cast<double>(s) / steps;
      for (int j = 0; j < panda::kDof; ++j) {
        data_->qpos[world_->robotQpos(j)] = a[j] + (t - 1.0 / steps) * (b[j] - a[j]);
        data_->qvel[world_->robotDof(j)] = (b[j] - a[j]) / (steps * dt);
      }
      mujocoCall(data_.get(), "mj_step", [&] { mj_step(m, data_.get()); });
      checkSimulationWarnings(data_.get());
      time_ += dt;
      // mj_step left the frames of the step's start.
      mujocoCall(data_.get(), "mj_kinematics", [&] { mj_kinematics(m, data_.get()); });
      guard.stepped(time_ - start_time, tcpPose(*world_, data_.get()).position, dt);
      // Positions too: the retreat may slide along objects, and one swept off the table is gone.
      const ContactSummary c = world_->summarizeStep(data_.get());
      guard.touched(c.touched_objects);
      if (c.validity != Validity::Valid) {
        report.ok = false;
        report.reason = fmt::format("transit: {}", toString(c.validity));
        if (c.validity == Validity::ObjectOffTable) report.reason += ": " + world_->describeOffTable(trueState());
        stopped = true;
      }
      if (!guard.objectsInPlace(stopped)) stopped = true;
      if (!stopped && time_ - last_record_ >= record_period_ - 1e-9) record(TrajectoryFrame::Phase::Transit);
    }
  }
  report.duration_s = time_ - start_time;
  if (!stopped) {
    // End exactly at the path's last configuration, at rest.
    for (int j = 0; j < panda::kDof; ++j) {
      data_->qpos[world_->robotQpos(j)] = path.back()[j];
      data_->qvel[world_->robotDof(j)] = 0;
    }
    mujocoCall(data_.get(), "mj_kinematics", [&] { mj_kinematics(m, data_.get()); });
  } else {
    for (int j = 0; j < panda::kDof; ++j) data_->qvel[world_->robotDof(j)] = 0;  // the guard halts the arm
  }
  record(TrajectoryFrame::Phase::Transit);
  guard.finish(tcpPose(*world_, data_.get()).position);
  return report;
}

void SimulatedExecutor::holdArmStep(const panda::Joints& arm) {
  for (int j = 0; j < panda::kDof; ++j) {
    data_->qpos[world_->robotQpos(j)] = arm[j];
    data_->qvel[world_->robotDof(j)] = 0;
  }
  mujocoCall(data_.get(), "mj_step", [&] { mj_step(world_->model(), data_.get()); });
  checkSimulationWarnings(data_.get());
  time_ += world_->model()->opt.timestep;
}

// Objects slide on after a push until friction stops them (0 to 0.3 s in generated sim scenes;
// squeezed clusters can take longer, hence the cap). A transit
// that starts meanwhile is planned against poses that no longer hold, and an object that slides
// into the arm's path is pushed by it: so the arm waits.
void SimulatedExecutor::settle() {
  const panda::Joints arm = trueState().robot();
  const auto at_rest = [this] {
    for (int i = 0; i < world_->numObjects(); ++i) {
      const mjtNum* v = data_->qvel + world_->objectDof(i);
      if (std::hypot(v[0], v[1]) > kRestSpeed || std::abs(v[2]) > kRestYawRate) return false;
    }
    return true;
  };
  const double until = time_ + kSettleMaxS;
  bool waited = false;
  while (!at_rest() && time_ < until) {
    holdArmStep(arm);
    waited = true;
    if (time_ - last_record_ >= record_period_ - 1e-9) record(TrajectoryFrame::Phase::Rearrange);
  }
  if (waited && last_record_ < time_) record(TrajectoryFrame::Phase::Rearrange);  // where they came to rest
}

ExecutionReport SimulatedExecutor::execute(const std::vector<Twist2>& controls, double duration) {
  ExecutionReport report;
  const double dt = world_->model()->opt.timestep;
  const int steps_per_record = std::max(1, static_cast<int>(std::lround(record_period_ / dt)));
  for (const Twist2& v : controls) {
    maybeDisturb();
    const double start = time_;
    const SimSnapshot before = SimSnapshot::capture(world_->model(), data_.get());
    const size_t frames_before = frames_.size();
    const TransitionResult r = gamma_->rollout(data_.get(), v, duration, [&](int step, const mjData*) {
      time_ = start + (step + 1) * dt;
      if ((step + 1) % steps_per_record == 0) record(TrajectoryFrame::Phase::Rearrange);
    });
    if (!r.ok()) {
      // The robot's guard refuses a control that would leave Q_valid (touch an obstacle or the table,
      // push an object off, lose the projection): the world returns to where the control started
      // and the rest of the segment is dropped, so the closed loop observes and replans.
      before.restore(world_->model(), data_.get());
      frames_.resize(frames_before);
      time_ = start;
      report.aborted = true;
      report.reason = fmt::format("rearranging action {} refused: {}", action_ + 1, r.reason);
      break;
    }
    time_ = start + r.steps * dt;
    ++action_;
    ++report.executed_controls;
  }
  record(TrajectoryFrame::Phase::Rearrange);
  return report;
}

}  // namespace kdrrf
