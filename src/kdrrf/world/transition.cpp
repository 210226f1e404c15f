#include "kdrrf/world/transition.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace kdrrf {

const char* toString(TransitionStatus s) {
  switch (s) {
    case TransitionStatus::Ok: return "ok";
    case TransitionStatus::Invalid: return "invalid state";
    case TransitionStatus::ProjectionFailed: return "projection failed";
    case TransitionStatus::SimulationFailed: return "simulation failed";
  }
  return "unknown";
}

TransitionFunction::TransitionFunction(const World& world, TransitionParams params)
    : world_(world), params_(params) {
  if (!(params_.max_linear_speed > 0) || !(params_.max_angular_speed > 0) || !(params_.min_manipulability >= 0))
    throw std::invalid_argument("TransitionParams: speed bounds must be positive, min_manipulability >= 0");
}

int TransitionFunction::stepsFor(double duration) const {
  const double dt = world_.model()->opt.timestep;
  const double n = duration / dt;
  const long steps = std::lround(n);
  if (!(duration > 0) || steps < 1 || std::abs(n - static_cast<double>(steps)) > 1e-6)
    throw std::invalid_argument(
        fmt::format("control duration {} s is not a positive multiple of the timestep {} s", duration, dt));
  return static_cast<int>(steps);
}

void TransitionFunction::checkTwist(const Twist2& v) const {
  const double lin = params_.max_linear_speed, ang = params_.max_angular_speed;
  if (!(std::abs(v.vx) <= lin) || !(std::abs(v.vy) <= lin) || !(std::abs(v.omega) <= ang))
    throw std::invalid_argument(fmt::format(
        "twist ({}, {}, {}) outside the bounds |vx|,|vy| <= {} m/s, |omega| <= {} rad/s", v.vx, v.vy, v.omega, lin, ang));
}

namespace {

// `what` names the state checked: "start is" or "the control ends".
std::string manifoldErrorAt(const TcpPose& pose, double height, const TransitionParams& params, const char* what) {
  const double dz = std::abs(pose.position.z() - height);
  if (dz > params.manifold_height_tolerance || pose.tilt() > params.manifold_tilt_tolerance)
    return fmt::format("{} off the manifold: height error {:.4f} m, tilt {:.4f} rad", what, dz, pose.tilt());
  return "";
}

}  // namespace

std::string TransitionFunction::startError(mjData* d, const State& q) const {
  setArm(world_, d, q.robot());
  if (std::string off = manifoldErrorAt(tcpPose(world_, d), world_.scene().robot.push_height, params_, "start is");
      !off.empty())
    return off;
  // The rollout's first projection reads J after the position stage; J needs only its com stage.
  mujocoCall(d, "mj_comPos", [&] { mj_comPos(world_.model(), d); });
  const double w = manipulability(tcpJacobian(world_, d));
  if (w < params_.min_manipulability)
    return fmt::format("manipulability {:.4g} below threshold {:.4g}", w, params_.min_manipulability);
  return "";
}

TransitionResult TransitionFunction::operator()(mjData* d, const State& q, const Twist2& v, double duration,
                                                const StepObserver& observer) const {
  world_.loadState(q, d);
  return rollout(d, v, duration, observer);
}

// The planner's projection: J and q from d's position stage; records the manipulability.
std::optional<JointVector> TransitionFunction::project(const mjData* d, const TcpPose& pose, const Twist2& v,
                                                       TransitionResult& result, std::string& failure) const {
  double w = 0;
  std::optional<JointVector> u = projectTwist(tcpJacobian(world_, d), pose, toVector(readArm(world_, d)), v,
                                              world_.scene().robot.push_height, params_, w, failure);
  result.min_manipulability = std::min(result.min_manipulability, w);
  return u;
}

std::optional<JointVector> projectTwist(const Jacobian& jac, const TcpPose& pose, const JointVector& q, const Twist2& v,
                                        double height, const TransitionParams& params, double& manipulability_out,
                                        std::string& failure) {
  const double w = manipulability(jac);
  manipulability_out = w;
  if (w < params.min_manipulability) {
    failure = fmt::format("manipulability {:.4g} below threshold", w);
    return std::nullopt;
  }
  const Eigen::Vector3d tilt_rate = params.tilt_gain * pose.rotation.col(2).cross(Eigen::Vector3d(0, 0, -1));
  Eigen::Matrix<double, 6, 1> twist;
  twist << v.vx, v.vy, params.height_gain * (height - pose.position.z()), tilt_rate.x(), tilt_rate.y(), v.omega;

  // J^+ = J^T (J J^T)^-1; the null-space term is z minus its projection onto the row space of J,
  // z pulling towards the middle of the joint ranges.
  JointVector joint_middle;
  for (int j = 0; j < panda::kDof; ++j) joint_middle[j] = 0.5 * (panda::kJointLower[j] + panda::kJointUpper[j]);
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> solver(jac * jac.transpose());
  JointVector u = jac.transpose() * solver.solve(twist);
  const JointVector z = params.nullspace_gain * (joint_middle - q);
  u += z - jac.transpose() * solver.solve(jac * z);
  for (int j = 0; j < panda::kDof; ++j)
    if (std::abs(u[j]) > panda::kJointVelocityLimit[j]) {
      failure = fmt::format("joint {} velocity {:.3f} rad/s exceeds its limit", j + 1, u[j]);
      return std::nullopt;
    }
  return u;
}

namespace {

// mj_step for the Euler integrator, split at the position stage: mj_checkPos and mj_fwdPosition
// (kinematics, com positions, contacts) have run for this step already, the caller has read J from
// them and set the arm's velocities; this runs the rest (mj_checkVel, the velocity, actuation and
// acceleration stages, mj_checkAcc, mj_Euler). The position stage is run once per step instead of
// once for J and once more inside mj_step, with the same numbers.
void finishStep(const mjModel* m, mjData* d) {
  mujocoCall(d, "the step after the position stage", [&] {
    mj_checkVel(m, d);
    mj_forwardSkip(m, d, mjSTAGE_POS, 0);
    mj_checkAcc(m, d);
    mj_Euler(m, d);
  });
}

}  // namespace

void TransitionFunction::noteObjectContacts(ContactSummary& contacts, double bound, TransitionResult& result) const {
  result.max_object_contact_pairs = std::max(result.max_object_contact_pairs, contacts.object_contact_pairs);
  result.max_object_penetration = std::max(result.max_object_penetration, contacts.deepest_object_penetration);
  if (bound > 0 && contacts.validity == Validity::Valid && contacts.deepest_object_penetration > bound)
    contacts.validity = Validity::Squeezed;
}

namespace {

// With joint_limit_margin, each joint's range a rollout keeps to: the margin inside the limits,
// widened to the start where the start is nearer a limit already.
class JointMarginRange {
 public:
  JointMarginRange(const World& world, const mjData* d, double margin) : world_(world), margin_(margin) {
    if (margin_ <= 0) return;
    const JointVector q0 = toVector(readArm(world_, d));
    for (int j = 0; j < panda::kDof; ++j) {
      low_[j] = std::min(panda::kJointLower[j] + margin_, q0[j]);
      high_[j] = std::max(panda::kJointUpper[j] - margin_, q0[j]);
    }
  }
  bool outside(const mjData* d) const {
    if (margin_ <= 0) return false;
    const JointVector q = toVector(readArm(world_, d));
    for (int j = 0; j < panda::kDof; ++j)
      if (q[j] < low_[j] || q[j] > high_[j]) return true;
    return false;
  }

 private:
  const World& world_;
  const double margin_;
  JointVector low_, high_;
};

}  // namespace

TransitionResult TransitionFunction::rollout(mjData* d, const Twist2& v, double duration,
                                             const StepObserver& observer) const {
  checkTwist(v);
  return rolloutOn(world_.model(), d, v, duration, observer, nullptr, nullptr);
}

TransitionResult TransitionFunction::operator()(mjData* d, ObjectFreeze& freeze, const State& q, const Twist2& v,
                                                double duration) const {
  checkTwist(v);
  world_.loadState(q, d);
  if (!params_.freeze_unreachable) return rolloutOn(world_.model(), d, v, duration, {}, nullptr, nullptr);
  freeze.freezeUnreachable(d, v, duration);
  for (int redo = 0;; ++redo) {
    TransitionResult r;
    if (freeze.frozenCount() == 0) {
      r = rolloutOn(world_.model(), d, v, duration, {}, nullptr, nullptr);
    } else {
      std::vector<int> threatened;
      r = rolloutOn(freeze.model(), d, v, duration, {}, &freeze, &threatened);
      if (!threatened.empty()) {
        // A live geom came within contact distance of a frozen object: again from the start, with
        // those objects live (every object after kMaxFreezeRedos tries).
        if (redo + 1 >= kMaxFreezeRedos) freeze.thawAll();
        else freeze.thaw(threatened);
        world_.loadState(q, d);
        continue;
      }
    }
    r.frozen_objects = freeze.frozenCount();
    r.freeze_redos = redo;
    return r;
  }
}

TransitionResult TransitionFunction::rolloutOn(const mjModel* m, mjData* d, const Twist2& v, double duration,
                                               const StepObserver& observer, const ObjectFreeze* freeze,
                                               std::vector<int>* threatened) const {
  const int steps = stepsFor(duration);
  if (m->opt.integrator != mjINT_EULER) throw std::logic_error("the rollout's step is written for the Euler integrator");

  TransitionResult result;
  result.min_manipulability = std::numeric_limits<double>::infinity();
  // d's kinematics are current whenever this is called.
  auto finish = [&](TransitionStatus status, std::string reason) {
    result.status = status;
    result.reason = std::move(reason);
    result.state = world_.readState(d);
    const TcpPose p = tcpPose(world_, d);
    result.tcp = {p.position.x(), p.position.y(), p.yaw()};
    return result;
  };
  // Whether a frozen object may be touched at d's current kinematics: the rollout is void then.
  const auto frozenTouched = [&] {
    if (!freeze) return false;
    *threatened = freeze->threatened(d);
    return !threatened->empty();
  };

  double squeeze_bound = 0;  // set at the first step when max_penetration is
  const JointMarginRange joint_range(world_, d, params_.joint_limit_margin);
  mju_zero(d->qacc_warmstart, m->nv);
  // The warnings read below are this rollout's own.
  std::memset(d->warning, 0, sizeof(d->warning));
  for (int step = 0; step < steps; ++step) {
    // The position stage at the current configuration: J, the manifold error, the contacts.
    mujocoCall(d, "the position stage", [&] {
      mj_checkPos(m, d);
      mj_fwdPosition(m, d);
    });
    if (frozenTouched()) return result;
    const TcpPose pose = tcpPose(world_, d);
    if (step == 0) {
      std::string off = manifoldErrorAt(pose, world_.scene().robot.push_height, params_, "start is");
      if (!off.empty()) return finish(TransitionStatus::ProjectionFailed, std::move(off));
      // The squeeze bound of this rollout: no deeper than the bound, or than the start already is.
      if (params_.max_penetration > 0)
        squeeze_bound = std::max(params_.max_penetration, world_.summarizeContacts(d).deepest_object_penetration);
    }
    std::string failure;
    const std::optional<JointVector> u = project(d, pose, v, result, failure);
    if (!u) return finish(TransitionStatus::ProjectionFailed, std::move(failure));
    for (int j = 0; j < panda::kDof; ++j) d->qvel[world_.robotDof(j)] = (*u)[j];

    finishStep(m, d);
    // A full buffer or a diverged step fails this rollout only: the planner drops the control,
    // the executor refuses it (mj_checkAcc has reset d then, so the state is not the step's).
    if (std::string problem = simulationProblem(d); !problem.empty())
      return finish(TransitionStatus::SimulationFailed, std::move(problem));
    ++result.steps;
    result.max_contacts = std::max(result.max_contacts, d->ncon);
    result.max_constraint_rows = std::max(result.max_constraint_rows, d->nefc);
    if (observer) observer(step, d);

    // The step collided the configuration it started from; positions are checked after the step.
    ContactSummary contacts = world_.summarizeStep(d);
    for (int i : contacts.touched_objects) result.touched_objects.push_back(i);
    noteObjectContacts(contacts, squeeze_bound, result);
    if (contacts.validity == Validity::Valid && joint_range.outside(d)) contacts.validity = Validity::JointLimit;
    if (contacts.validity != Validity::Valid) {
      result.validity = contacts.validity;
      mujocoCall(d, "mj_kinematics", [&] { mj_kinematics(m, d); });
      return finish(TransitionStatus::Invalid, toString(contacts.validity));
    }
  }

  // The final configuration has not been collided yet.
  mujocoCall(d, "the final collision", [&] {
    mj_kinematics(m, d);
    mj_collision(m, d);
  });
  if (frozenTouched()) return result;
  if (std::string problem = simulationProblem(d); !problem.empty())
    return finish(TransitionStatus::SimulationFailed, std::move(problem));
  ContactSummary last = world_.summarizeContacts(d);
  for (int i : last.touched_objects) result.touched_objects.push_back(i);
  noteObjectContacts(last, squeeze_bound, result);
  std::sort(result.touched_objects.begin(), result.touched_objects.end());
  result.touched_objects.erase(std::unique(result.touched_objects.begin(), result.touched_objects.end()),
                               result.touched_objects.end());
  if (last.validity != Validity::Valid) {
    result.validity = last.validity;
    return finish(TransitionStatus::Invalid, toString(last.validity));
  }
  // Gamma's states lie on M. The feedback holds the tool there while it moves freely, but a jammed
  // push can press it up or tilt it for as long as the contact lasts (the arm's velocities are set,
  // the contact forces still act through the integrator). A control that ends off M would leave a
  // node, and in execution a state, from which no further control starts: a planner without
  // transits could not go on (sim relocating, dhrrt seed 7: 6.3 mm, 1.2 degrees).
  if (std::string off = manifoldErrorAt(tcpPose(world_, d), world_.scene().robot.push_height, params_,
                                        "the control ends");
      !off.empty())
    return finish(TransitionStatus::ProjectionFailed, std::move(off));
  return finish(TransitionStatus::Ok, "");
}

}  // namespace kdrrf
