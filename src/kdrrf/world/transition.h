// The transition function Gamma of the paper (Sec. III-A, IV-C): a twist v = (vx, vy, omega) in
// se(2) applied to the tool centre point for a duration. At every physics step the twist is
// projected to joint velocities u = J^+(q_R) v and the world is stepped in MuJoCo; objects move
// only through contact. The tool stays on the task manifold M (fixed height, tool pointing down).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "kdrrf/world/kinematics.h"
#include "kdrrf/world/object_freeze.h"
#include "kdrrf/world/world.h"

namespace kdrrf {

// The bounds of Gamma. The first two and the last three are planner parameters (declared in
// planners/planner_parameters.cpp), whose defaults are these initialisers; the rest are fixed.
struct TransitionParams {
  double max_linear_speed = 0.2;      // |vx|, |vy| bound (m/s); the paper's real-robot set-up uses 0.1
  double max_angular_speed = 1.0;     // |omega| bound (rad/s)
  double min_manipulability = 0.01;   // projection fails below this sqrt(det(J J^T))
  // The commanded 6-D twist adds feedback that pulls the tool back onto M, cancelling the drift of
  // integrating J^+ v in discrete steps: vz = k_h (h - z) and a tilt rate k_t (a x down).
  double height_gain = 20.0;          // 1/s
  double tilt_gain = 20.0;            // 1/s
  // Null-space motion towards the middle of the joint ranges, so that the redundant joint does
  // not drift into a limit over long pushes.
  double nullspace_gain = 0.5;        // 1/s
  // A start state farther than this from M is refused (it was not produced on M), and so is a
  // control that ends farther than this from M.
  double manifold_height_tolerance = 0.005;  // m
  double manifold_tilt_tolerance = 0.035;    // rad (2 deg)
  // m, 0 = off: a step in which a contact involving an object (with the robot, another object or
  // an obstacle) penetrates deeper than this, and deeper than the deepest such contact at the
  // rollout's start, is outside Q_valid (Validity::Squeezed): the model lets a jammed object be
  // squeezed where a real one would stop the arm. A start squeezed already may be left, not
  // squeezed further.
  double max_penetration = 0;
  // rad, 0 = off (the paper's Q_valid, within the joint bounds); ours: a step that brings a joint within this of its limit is outside Q_valid
  // (Validity::JointLimit); a start already that near may move that joint away, not nearer. A
  // robot's controller keeps its references short of the hardware limits, so a push planned to the
  // very limit stalls that joint there while the others go on and tilts the tool.
  double joint_limit_margin = 0;
  // The active set (world/object_freeze.h): a rollout from a stored state freezes the objects it
  // cannot reach, and redoes itself with them live where the arm or a moving object came within
  // contact distance of one. The same outcome at a lower cost; false: every object live.
  bool freeze_unreachable = true;
  double freeze_reach_margin = 0.02;  // m beyond the tool's sweep within which an object stays live
  double freeze_chain = 0;            // share of its travel left a pushed object passes on (0: none)
};

enum class TransitionStatus {
  Ok,                // every step valid, projection succeeded throughout
  Invalid,           // a step left Q_valid (see TransitionResult::validity)
  ProjectionFailed,  // singular Jacobian, joint-velocity limit, or a start or an end off the manifold
  SimulationFailed,  // a full contact or constraint buffer, or a diverged step (bad qacc)
};
const char* toString(TransitionStatus s);

struct TransitionResult {
  State state;                          // the state after the last step taken
  Pose2 tcp;                            // planar pose of the tool centre point in that state
  TransitionStatus status = TransitionStatus::Ok;
  Validity validity = Validity::Valid;  // when status == Invalid
  std::string reason;                   // human-readable cause when status != Ok
  double min_manipulability = 0;
  int steps = 0;                        // physics steps taken
  int max_contacts = 0;                 // most contacts / constraint rows in one step (buffer use)
  int max_constraint_rows = 0;
  std::vector<int> touched_objects;     // objects the robot touched, ascending
  int max_object_contact_pairs = 0;     // most concurrent contacts involving an object in one step
  double max_object_penetration = 0;    // deepest such contact over the steps (m)
  int frozen_objects = 0;               // objects frozen in the rollout that gave this result
  int freeze_redos = 0;                 // rollouts redone because a frozen object was reached
  bool ok() const { return status == TransitionStatus::Ok; }
};

// The joint velocities u = J^+ v that realize the planar twist v with the tool at `pose` and the arm
// at q (Sec. IV-C), with feedback onto the manifold M at `height` and the null-space pull of
// `params`; nullopt with `failure` set when J is near-singular or a joint would exceed its
// velocity limit. `manipulability` receives sqrt(det(J J^T)). Gamma uses it on the planner's model,
// the full-physics executor on its own arm's state.
std::optional<JointVector> projectTwist(const Jacobian& jac, const TcpPose& pose, const JointVector& q, const Twist2& v,
                                        double height, const TransitionParams& params, double& manipulability,
                                        std::string& failure);

// Called after every physics step with the step index and the mjData (read-only use).
using StepObserver = std::function<void(int step, const mjData* d)>;

class TransitionFunction {
 public:
  TransitionFunction(const World& world, TransitionParams params = {});

  const World& world() const { return world_; }
  const TransitionParams& params() const { return params_; }
  int stepsFor(double duration) const;

  // Gamma(q, v, duration) on the caller's mjData: loads q (a cold solver, see World::loadState),
  // rolls out, and stops at the first invalid step. Throws std::invalid_argument for a twist
  // outside the bounds or a duration that is not a positive multiple of the timestep.
  TransitionResult operator()(mjData* d, const State& q, const Twist2& v, double duration,
                              const StepObserver& observer = {}) const;

  // The same rollout with the objects it cannot reach frozen in `freeze` (the calling thread's), when
  // TransitionParams::freeze_unreachable: the same outcome, its cost only that of the live objects.
  // `d` must be an mjData of the world's model.
  TransitionResult operator()(mjData* d, ObjectFreeze& freeze, const State& q, const Twist2& v, double duration) const;

  // Why no rollout can start at q, whatever its control: the tool is off the manifold M by more
  // than the start tolerances, or J is nearer a singularity than min_manipulability; "" when one can.
  std::string startError(mjData* d, const State& q) const;

  // The same rollout continuing from whatever d holds (the executor's world between controls).
  // The solver starts cold here too, so that it matches a rollout from a stored State exactly.
  TransitionResult rollout(mjData* d, const Twist2& v, double duration, const StepObserver& observer = {}) const;

 private:
  // How many times a rollout is redone with more objects live before it is redone with all.
  static constexpr int kMaxFreezeRedos = 3;
  void checkTwist(const Twist2& v) const;
  // The rollout on model m (the world's, or a freeze's copy of it); with `freeze`, it stops where a
  // frozen object may be touched, with those objects in `threatened` (the result is void then).
  TransitionResult rolloutOn(const mjModel* m, mjData* d, const Twist2& v, double duration, const StepObserver& observer,
                             const ObjectFreeze* freeze, std::vector<int>* threatened) const;
  // The joint velocities u = J^+ v (with the manifold feedback and null-space pull) at d's current
  // position stage, or nullopt with `failure` set; records the manipulability in `result`.
  std::optional<JointVector> project(const mjData* d, const TcpPose& pose, const Twist2& v, TransitionResult& result,
                                     std::string& failure) const;
  // Adds a step's object contacts to the result's maxima; a contact deeper than `bound` (> 0)
  // makes the step Squeezed (contacts.validity), unless it is already invalid.
  void noteObjectContacts(ContactSummary& contacts, double bound, TransitionResult& result) const;

  const World& world_;
  TransitionParams params_;
};

}  // namespace kdrrf
