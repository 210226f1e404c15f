#include "kdrrf/planners/forest_planner.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "kdrrf/world/kinematics.h"

namespace kdrrf {

const char* toString(SegmentReason r) {
  switch (r) {
    case SegmentReason::Goal: return "goal";
    case SegmentReason::Progress: return "progress";
    case SegmentReason::ForestLimit: return "forest-limit";
  }
  return "unknown";
}

ParamSet forestPlannerParams() {
  ParamSet p;
  p.declareInt("trees", 5, 1, 1000, "N_tree: trees in the forest, the current state's included");
  p.declareBool("transit", true, "spawn roots away from the current state, reached by transit motions");
  p.declareChoice("horizon", "dynamic", {"dynamic", "goal"},
                  "dynamic: stop at progress p or S_max nodes (dhRRT/kdRRF); goal: grow until the goal (kdRRT)");
  p.declareReal("progress", 0.05, 0.0, 1e6, "p: heuristic decrease that ends a cycle");
  p.declareReal("no_transit_progress", 1.0, 0.01, 1.0,
                "share of p that ends a cycle at a node of the tree that needs no transit (the current state's), "
                "so that a push from where the hand is wins over a transit's for a little less progress; ours, "
                "1 = the paper's single p");
  p.declareInt("max_forest_size", 200, 2, 10000000, "S_max: forest size that ends a cycle (dynamic horizon)");
  p.declareBool("replan", true, "observe and replan after executing (false: open loop)");
  p.declareInt("controls", 5, 1, 1000, "C: controls sampled per expansion");
  p.declareInt("steered_controls", 0, 0, 1000,
               "of the C controls, how many steer the tool straight at q_rand's tool (the rest are uniform)");
  p.declareReal("control_duration", 0.2, 1e-3, 10.0, "s, duration of one control (a multiple of the timestep)");
  p.declareReal("max_linear_speed", 0.2, 1e-3, 1.0, "m/s, bound on |vx| and |vy|");
  p.declareReal("max_angular_speed", 1.0, 1e-3, 10.0, "rad/s, bound on |omega|");
  p.declareReal("min_manipulability", 0.01, 0.0, 1.0, "Jacobian projection fails below sqrt(det(J J^T))");
  p.declareReal("joint_limit_margin", 0.05, 0.0, 0.2,
                "rad, a push that brings a joint this near its limit is outside Q_valid (a start nearer may move "
                "that joint away); the full executor's servo stops 0.02 rad short of each limit, and a push "
                "carried to the limit tilted the hand into the table; ours, 0 = off");
  p.declareChoice("root_selection", "task", {"uniform", "task"},
                  "which object a root is sampled near: uniform P(i) = 1/N or task-oriented (Sec. IV-A)");
  p.declareChoice("stretch", "exp", {"exp", "power"}, "f of task-oriented selection: e^x or x^k");
  p.declareReal("stretch_power", 2.0, 0.0, 100.0, "k of the power stretch");
  p.declareReal("root_min_distance", 0.05, 0.0, 1.0, "m, nearest a sampled root's tool is to its object");
  p.declareReal("root_max_distance", 0.12, 0.0, 1.0, "m, farthest a sampled root's tool is from its object");
  p.declareChoice("root_bearing", "uniform", {"uniform", "behind"},
                  "where around its object a root's tool is: uniform bearing and yaw, or behind the object along "
                  "+grad h, fingers in line with the push (ours)");
  p.declareChoice("root_yaw", "wrist", {"tool", "wrist"},
                  "which of a root's two equivalent yaws (the hand is symmetric under a half turn): the one "
                  "nearest the tool's yaw, or also the other where that one's IK turns the wrist more than a "
                  "quarter turn, keeping the smaller wrist turn (ours)");
  p.declareInt("root_attempts", 20, 1, 100000, "samples tried per root before giving up on it");
  p.declareInt("ik_restarts", 3, 0, 1000, "random restarts of the IK solver per root sample");
  p.declareReal("root_joint_margin", 1e-3, 1e-3, 1.0,
                "rad, how far inside every joint limit a sampled root's arm must be (ours; 0.001 is the IK "
                "solver's own margin, no more)");
  p.declareInt("transit_iterations", 2000, 1, 10000000, "RRT-Connect iterations per ExistsPath query");
  p.declareChoice("transit_execution", "natural", {"natural", "planned"},
                  "the chosen tree's executed transit: natural (lift, move across, descend; else a thoroughly "
                  "shortcut RRT-Connect path) or planned (the ExistsPath path as found)");
  p.declareReal("transit_lift", 0.08, 0.0, 1.0, "m, how high above the push height a natural transit moves across");
  p.declareReal("transit_clearance", 0.008, 0.0, 0.03,
                "m, how clear of objects beside the arm a transit starts (it backs off, up to 3 cm, until none is "
                "this near; rising at 45 degrees where one is this near under the palm) and ends (a root nearer "
                "one is rejected); ours, 0 = only free as the paper's Q^R_free");
  p.declareReal("transit_separation", 0.002, 0.0, 0.01,
                "m, how far a transit that starts touching objects first moves straight out of every contact "
                "(within 45 degrees of each normal) before it backs off; ours, 0 = off");
  p.declareChoice("transit_separation_axis", "widest", {"sum", "widest"},
                  "which way transit_separation moves: the unit sum of the contact normals (and up where an "
                  "object is near under the palm), or the direction that opens the least-opened of those "
                  "contacts fastest without closing on a near object, shorter where the gap asks (ours)");
  p.declareReal("transit_contact_margin", 0.008, 0.0, 0.01,
                "m, how far the executor's objects may be from the model's: a transit start this near an object "
                "separates from it as from a contact (with transit_separation), and one this near below the palm "
                "counts as under it; ours, 0 = off");
  p.declareInt("transit_line_refinement", 4, 0, 8,
               "times a transit's straight tool line may halve a step whose IK jumps too far (by the base, "
               "where the arm is folded, lifts and descents failed and fell back to RRT-Connect); ours, 0 = off");
  p.declareBool("transit_upright_recovery", true,
                "where a transit start touching objects can neither back off nor lift straight up (a hand left "
                "tilted by a push stopped at a joint limit), one joint-space line to the tool upright, 1-8 cm "
                "higher and up to 6 cm nearer the base, touching nothing new; ours, false = off");
  p.declareReal("object_sample_radius", 0.15, 0.0, 2.0, "m, how far q_rand moves its chosen object");
  p.declareChoice("rand_object_selection", "uniform", {"uniform", "task"},
                  "which object q_rand moves: uniform, or by the roots' task-oriented P(i) (ours)");
  p.declareReal("descent_bias", 0.0, 0.0, 1.0, "probability that q_rand moves its object along -grad h (ours)");
  p.declareReal("tool_near_object", 0.8, 0.0, 1.0, "probability that q_rand's tool is near its object");
  p.declareReal("yaw_weight", 0.05, 0.0, 10.0, "m/rad, weight of the tool yaw in the state distance");
  p.declareReal("object_weight", 1.0, 0.0, 100.0, "weight of object positions in the state distance");
  p.declareReal("contact_penalty", 0.0, 0.0, 1000.0,
                "contact-aware edges: metric units added per concurrent object contact pair when an expansion "
                "picks its rollout (the paper's Sec. VI future work; ours, 0 = off)");
  p.declareReal("max_penetration", 0.0, 0.0, 0.1,
                "m, a step whose contact involving an object penetrates deeper is outside Q_valid, so the "
                "planner avoids squeezing (ours, 0 = off)");
  p.declareChoice("forest_limit_node", "leaf", {"leaf", "best"},
                  "at S_max without progress p, the executed branch ends at the leaf with the best heuristic "
                  "(Alg. 4) or at the best node, leaf or not, a prefix where the branch got worse (ours)");
  p.declareBool("record_forest", false, "keep a per-cycle forest snapshot (node positions, edges) for pictures");
  return p;
}

ForestSettings ForestSettings::from(const ParamSet& p) {
  ForestSettings s;
  s.trees = static_cast<int>(p.integer("trees"));
  s.transit = p.boolean("transit");
  s.goal_horizon = p.choice("horizon") == "goal";
  s.replan = p.boolean("replan");
  s.progress = p.real("progress");
  s.no_transit_progress = p.real("no_transit_progress");
  s.max_forest_size = p.integer("max_forest_size");
  s.controls = p.integer("controls");
  s.steered_controls = std::min(p.integer("steered_controls"), s.controls);
  s.control_duration = p.real("control_duration");
  s.max_linear_speed = p.real("max_linear_speed");
  s.max_angular_speed = p.real("max_angular_speed");
  s.roots.selection = p.choice("root_selection");
  s.roots.stretch = p.choice("stretch");
  s.roots.power = p.real("stretch_power");
  s.roots.min_distance = p.real("root_min_distance");
  s.roots.max_distance = p.real("root_max_distance");
  s.roots.behind = p.choice("root_bearing") == "behind";
  s.roots.least_wrist_turn = p.choice("root_yaw") == "wrist";
  s.root_attempts = p.integer("root_attempts");
  s.ik_restarts = static_cast<int>(p.integer("ik_restarts"));
  s.root_joint_margin = p.real("root_joint_margin");
  s.guided_rand_object = p.choice("rand_object_selection") == "task";
  s.object_sample_radius = p.real("object_sample_radius");
  s.descent_bias = p.real("descent_bias");
  s.tool_near_object = p.real("tool_near_object");
  s.record_forest = p.boolean("record_forest");
  s.natural_transit = p.choice("transit_execution") == "natural";
  s.contact_penalty = p.real("contact_penalty");
  s.forest_limit_best_node = p.choice("forest_limit_node") == "best";
  if (s.roots.min_distance > s.roots.max_distance)
    throw ParamError("parameter 'root_min_distance' must not exceed 'root_max_distance'");
  if (!s.goal_horizon && s.max_forest_size <= s.trees) throw ParamError("parameter 'max_forest_size' must exceed 'trees'");
  return s;
}

bool ForestSettings::readsGradient() const {
  const bool roots_read = transit && trees > 1 && (roots.selection == "task" || roots.behind);
  return roots_read || guided_rand_object || descent_bias > 0;
}

namespace {

// Adds the wall time of its scope to a phase's total.
class PhaseTimer {
 public:
  explicit PhaseTimer(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~PhaseTimer() { total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  PhaseTimer(const PhaseTimer&) = delete;
  PhaseTimer& operator=(const PhaseTimer&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

TransitParams transitParams(const ParamSet& p) {
  TransitParams t;
  t.max_iterations = p.integer("transit_iterations");
  t.lift_height = p.real("transit_lift");
  t.backoff_clearance = p.real("transit_clearance");
  t.backoff_separation = p.real("transit_separation");
  t.separation_widest = p.choice("transit_separation_axis") == "widest";
  t.contact_margin = p.real("transit_contact_margin");
  t.line_refinement = p.integer("transit_line_refinement");
  t.upright_recovery = p.boolean("transit_upright_recovery");
  return t;
}

StateMetric metricParams(const ParamSet& p) {
  StateMetric m;
  m.yaw_weight = p.real("yaw_weight");
  m.object_weight = p.real("object_weight");
  return m;
}

}  // namespace

namespace {
TransitionParams transitionParams(const ForestSettings& s, const ParamSet& p) {
  TransitionParams t;
  t.max_linear_speed = s.max_linear_speed;
  t.max_angular_speed = s.max_angular_speed;
  t.min_manipulability = p.real("min_manipulability");
  t.max_penetration = p.real("max_penetration");
  t.joint_limit_margin = p.real("joint_limit_margin");
  return t;
}
}  // namespace

TransitionParams transitionParams(const ParamSet& p) { return transitionParams(ForestSettings::from(p), p); }

ForestPlanner::ForestPlanner(const World& world, const Task& task, ParamSet params, std::uint64_t seed, int threads)
    : world_(world),
      task_(task),
      params_(std::move(params)),
      settings_(ForestSettings::from(params_)),
      rng_(seed),
      data_(world.makeData()),
      gamma_(world, transitionParams(settings_, params_)),
      transit_(world, transitParams(params_), deriveSeed(seed, 1)),
      pool_(world, threads),
      forest_(metricParams(params_)) {
  for (int w = 0; w < pool_.threads(); ++w)
    root_transits_.push_back(std::make_unique<TransitPlanner>(world, transitParams(params_), 0));
  gamma_.stepsFor(controlDuration());  // throws if the duration is not a multiple of the timestep
}

Pose2 ForestPlanner::toolPose(const State& q) {
  setArm(world_, data_.get(), q.robot());
  const TcpPose p = tcpPose(world_, data_.get());
  return {p.position.x(), p.position.y(), p.yaw()};
}

std::optional<MotionSegment> ForestPlanner::plan(const State& current, const TerminationCondition& ptc) {
  stats_ = CycleStats{};
  const PhaseTimer whole(stats_.phases.total_s);
  return growAndChoose(current, ptc);
}

// Only the chosen tree's transit is executed, so only it is worth a dense check and a good path:
// the natural lift-move-descend primitive (transit_execution=natural) when it is free, else the
// ExistsPath witness, shortcut and densely re-checked.
bool ForestPlanner::executableTransit(const State& current, MotionSegment& segment, const TerminationCondition& ptc) {
  const PhaseTimer timer(stats_.phases.transit_s);
  double lift = 0;
  std::optional<JointPath> path;
  if (settings_.natural_transit) path = transit_.executedPath(current.robot(), segment.transit.back(), ptc, &lift);
  if (!path) path = transit_.refine(current.robot(), segment.transit, ptc);
  if (!path) return false;
  segment.transit = std::move(*path);
  segment.transit_lift_m = lift;
  return true;
}

std::optional<JointPath> ForestPlanner::transitTo(const State& current, const panda::Joints& to,
                                                 const TerminationCondition& ptc, double* lift_m,
                                                 std::string* why) {
  if (lift_m) *lift_m = 0;
  transit_.setObstacles(current);
  std::optional<JointPath> path;
  if (settings_.natural_transit) path = transit_.executedPath(current.robot(), to, ptc, lift_m);
  if (path) return path;
  if (lift_m) *lift_m = 0;
  if (const std::optional<JointPath> witness = transit_.plan(current.robot(), to, ptc))
    path = transit_.refine(current.robot(), *witness, ptc);
  if (!path && why) {
    // In the order plan() tests them; startOf is cached by then, so asking draws nothing from the
    // planner's random stream.
    if (!transit_.isFree(to))
      *why = "the configuration to move to touches an object, an obstacle or the table";
    else if (transit_.startOf(current.robot()).empty())
      *why = "the arm cannot leave the contact it is in (no back-off, no retreat)";
    else
      *why = "no free path found before the budget or the iteration limit";
  }
  return path;
}

panda::Joints ForestPlanner::lookoutFor(const State& current, const panda::Joints& start) {
  transit_.setObstacles(current);
  if (transit_.isFree(start)) return start;
  const double lift = transit_.params().lift_height;
  for (const double height : {lift, 2 * lift})
    if (const std::optional<panda::Joints> raised = transit_.raisedFree(start, height)) return *raised;
  return start;
}

std::optional<JointPath> ForestPlanner::leaveStaticContact(const State& current) {
  transit_.setObstacles(current);
  return transit_.leaveStaticContact(current.robot(), !settings_.transit);
}

std::optional<MotionSegment> ForestPlanner::growAndChoose(const State& current, const TerminationCondition& ptc) {
  // Without transit motions every node descends from the current state, so it must be on M.
  if (!settings_.transit) {
    const std::string off = gamma_.manifoldError(data_.get(), current);
    if (!off.empty())
      throw std::invalid_argument("planner without transit motions (transit=false): " + off +
                                  "; give the scene initial joints at the pushing height");
  }
  current_ = current;
  const Pose2 tcp = toolPose(current);
  current_h_ = task_.heuristic(current, tcp);
  stats_.heuristic_start = current_h_;
  stats_.heuristic_best = current_h_;
  rand_state_ = current;
  // The gradient is read only by the choices that use it: a planner whose roots and q_rand ignore
  // the heuristic's gradient (dhRRT) never evaluates it.
  const int n = current.numObjects();
  gradients_.assign(n, Eigen::Vector3d::Zero());
  if (settings_.readsGradient()) gradients_ = task_.objectGradients(current, tcp);
  root_probabilities_ = objectSelectionProbabilities(gradients_, settings_.roots);
  RootSamplingParams rand_choice = settings_.roots;
  rand_choice.selection = settings_.guided_rand_object ? "task" : "uniform";
  rand_probabilities_ = objectSelectionProbabilities(gradients_, rand_choice);

  spawnForest(current, tcp, ptc);
  std::optional<MotionSegment> segment;
  while (!segment && !ptc()) {
    if (expandForest()) segment = evaluateProgress(forest_.latest());
  }
  // The forest as the cycle leaves it, whether a segment was chosen or the budget ran out.
  stats_.forest_size = forest_.size();
  stats_.forest_bytes = forest_.memoryBytes();
  for (int t = 0; t < forest_.numTrees(); ++t) stats_.tree_sizes.push_back(forest_.treeSize(t));
  if (segment) {
    stats_.chosen_tree = segment->tree;
    if (segment->transit.size() >= 2 && !executableTransit(current, *segment, ptc)) {
      if (ptc()) {
        stats_.timed_out = true;
        return std::nullopt;
      }
      // The chosen root is reachable at the planning resolution only: a thin contact lies between
      // two of the witness path's checked states, and no dense path was found. Rare; the cycle
      // starts over with a new forest rather than execute a path that touches something.
      ++stats_.transits_unexecutable;
      return growAndChoose(current, ptc);
    }
  } else {
    stats_.timed_out = true;
    recordSnapshot(-1);
  }
  return segment;
}

// Alg. 2: the current state's root, then N_tree - 1 roots near objects that IK reaches, that are
// collision-free and that a transit path connects to the current configuration. The paper's
// "while True" is bounded by root_attempts per root so that a crowded scene cannot hang a cycle.
// A root's attempts are independent draws (each from its own stream, derived from the cycle's seed,
// the tree and the attempt's number), so they run on every thread at once, in order: the first
// attempt that succeeds is the root, the later ones still running are stopped, and the result is
// the same at any thread count.
void ForestPlanner::spawnForest(const State& current, const Pose2& tcp, const TerminationCondition& ptc) {
  forest_.clear();
  forest_.addRoot(current, tcp, current_h_, {});
  if (!settings_.transit) return;

  const std::uint64_t cycle_seed = rng_();
  {
    const PhaseTimer timer(stats_.phases.transit_s);
    transit_.setObstacles(current);
    transit_.startOf(current.robot());
    for (auto& worker : root_transits_) {
      worker->setObstacles(current);
      worker->adoptStart(transit_);
    }
  }
  // OMPL and the IK poll the termination condition from every worker: one at a time, since a
  // condition need not be thread-safe (a test's poll-counting clock is not).
  std::mutex poll;
  const auto polled = [&] {
    const std::lock_guard<std::mutex> lock(poll);
    return ptc();
  };
  const long n = settings_.root_attempts;
  for (int t = 1; t < settings_.trees && !ptc(); ++t) {
    attempts_.assign(n, RootAttempt{});
    std::atomic<long> winner{n};
    const auto before = std::chrono::steady_clock::now();
    pool_.run(static_cast<int>(n), [&](int k, int worker, mjData* d) {
      const auto superseded = [&] { return winner.load() < k; };
      if (superseded() || polled()) return;
      Rng rng(deriveSeed(deriveSeed(cycle_seed, static_cast<std::uint64_t>(t)), static_cast<std::uint64_t>(k)));
      attempts_[k] = attemptRoot(current, tcp, rng, *root_transits_[worker], d,
                                 [&] { return superseded() || polled(); });
      if (attempts_[k].outcome != RootAttempt::Outcome::Found) return;
      long w = winner.load();
      while (k < w && !winner.compare_exchange_weak(w, k)) {
      }
    });
    // The attempts up to the root (or all, when none succeeded) as if made one after another; the
    // batch's wall time split between IK and transit checks as the attempts' own times split.
    double ik_s = 0, transit_s = 0;
    const long last = std::min(winner.load(), n - 1);
    for (long k = 0; k <= last; ++k) {
      const RootAttempt& a = attempts_[k];
      if (a.outcome == RootAttempt::Outcome::Skipped) continue;
      ++stats_.root_attempts;
      ik_s += a.ik_s, transit_s += a.transit_s;
      switch (a.outcome) {
        case RootAttempt::Outcome::NoIk: ++stats_.roots_rejected_ik; break;
        case RootAttempt::Outcome::Collision: ++stats_.roots_rejected_collision; break;
        case RootAttempt::Outcome::NoPath: ++stats_.roots_rejected_path; break;
        default: break;
      }
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - before).count();
    const double measured = ik_s + transit_s;
    stats_.phases.ik_s += measured > 0 ? wall * ik_s / measured : 0;
    stats_.phases.transit_s += measured > 0 ? wall * transit_s / measured : wall;
    if (winner.load() >= n) continue;
    RootAttempt& found = attempts_[winner.load()];
    // The objects are where they were observed; after the transit they have settled.
    State root = current;
    root.setRobot(found.joints);
    root.clearVelocities();
    const Pose2 root_tcp = toolPose(root);
    forest_.addRoot(std::move(root), root_tcp, task_.heuristic(current, root_tcp), std::move(found.path));
  }
}

// One root attempt: an object by P(i), a tool pose near it, the arm by IK, a free configuration and
// an ExistsPath witness from the current one, with `transit`'s obstacles and start already set.
ForestPlanner::RootAttempt ForestPlanner::attemptRoot(const State& current, const Pose2& tcp, Rng& rng,
                                                      TransitPlanner& transit, mjData* d,
                                                      const TerminationCondition& stop) const {
  RootAttempt a;
  const int object = sampleIndex(root_probabilities_, rng);
  Pose2 pose = sampleToolPoseBehind(current.object(object), gradients_[object], settings_.roots, rng);
  pose.yaw = nearestEquivalentYaw(pose.yaw, tcp.yaw);
  if (!world_.onTable(pose.x, pose.y)) {
    a.outcome = RootAttempt::Outcome::NoIk;
    return a;
  }
  PlanarIkOptions ik;
  ik.random_restarts = settings_.ik_restarts;
  ik.limit_margin = settings_.root_joint_margin;
  std::optional<panda::Joints> joints;
  {
    const PhaseTimer timer(a.ik_s);
    const double height = world_.scene().robot.push_height;
    joints = solvePlanarIk(world_, d, pose, height, current.robot(), rng, ik);
    // Joint 7's range (±2.90 rad) cannot always turn the short way to the nearer yaw; then the
    // solution winds the wrist most of a turn the other way, which the transit must then do too
    // (4-5 s at half speed). The other yaw is the same hand, half a turn apart.
    const auto wrist_turn = [&](const panda::Joints& q) { return std::abs(q[6] - current.robot()[6]); };
    if (settings_.roots.least_wrist_turn && (!joints || wrist_turn(*joints) > kPi / 2)) {
      const Pose2 flipped{pose.x, pose.y, wrapAngle(pose.yaw + kPi)};
      const auto other = solvePlanarIk(world_, d, flipped, height, current.robot(), rng, ik);
      if (other && (!joints || wrist_turn(*other) < wrist_turn(*joints))) joints = other;
    }
  }
  if (!joints) {
    a.outcome = RootAttempt::Outcome::NoIk;
    return a;
  }
  {
    // Scoped, so that the time is in `a` before it is returned.
    const PhaseTimer timer(a.transit_s);
    transit.reseed(rng());
    // With transit_clearance, a root must be that clear of objects too.
    if (!transit.isClear(*joints)) {
      a.outcome = RootAttempt::Outcome::Collision;
    } else if (auto path = transit.plan(current.robot(), *joints, stop)) {
      a.outcome = RootAttempt::Outcome::Found;
      a.joints = *joints;
      a.path = std::move(*path);
    } else {
      a.outcome = RootAttempt::Outcome::NoPath;
    }
  }
  return a;
}

// SampleState of Alg. 3 (left open by the paper). q_rand keeps the objects where they are now except
// one, chosen uniformly (or, guided, as roots choose theirs by P(i)), which is displaced up to
// object_sample_radius in a random direction (guided: with probability descent_bias along
// -grad_{q_i} h, towards the goal).
// The tool is sampled near that object with probability tool_near_object, otherwise anywhere over
// the table. Sampling every object's pose would make q_rand meaningless in clutter; sampling only
// the tool would rarely ask the trees to move an object.
void ForestPlanner::sampleRandomState() {
  const TableSpec& t = world_.scene().table;
  for (int i = 0; i < current_.numObjects(); ++i) rand_state_.setObject(i, current_.object(i));
  rand_tcp_ = {uniform(rng_, t.center_x - t.size_x / 2, t.center_x + t.size_x / 2),
               uniform(rng_, t.center_y - t.size_y / 2, t.center_y + t.size_y / 2), uniform(rng_, -kPi, kPi)};
  if (current_.numObjects() == 0) return;

  const int i = sampleIndex(rand_probabilities_, rng_);
  Pose2 p = current_.object(i);
  const double r = settings_.object_sample_radius * std::sqrt(uniform(rng_, 0, 1));
  double a = uniform(rng_, -kPi, kPi);
  if (settings_.descent_bias > 0) {
    const Eigen::Vector2d g = gradients_[i].head<2>();
    if (g.norm() > 1e-12 && uniform(rng_, 0, 1) < settings_.descent_bias) a = std::atan2(-g.y(), -g.x());
  }
  p.x += r * std::cos(a), p.y += r * std::sin(a);
  rand_state_.setObject(i, p);
  if (uniform(rng_, 0, 1) < settings_.tool_near_object) {
    const double rt = settings_.object_sample_radius * std::sqrt(uniform(rng_, 0, 1));
    const double at = uniform(rng_, -kPi, kPi);
    rand_tcp_.x = p.x + rt * std::cos(at), rand_tcp_.y = p.y + rt * std::sin(at);
  }
}

// Alg. 3: nearest node to q_rand, C sampled twists propagated by Gamma, keep the outcome nearest
// q_rand among those whose rollout stayed valid and projectable (the paper picks the nearest, then
// checks the projection; checking first never keeps a control the paper would discard).
bool ForestPlanner::expandForest() {
  ++stats_.expansions;
  sampleRandomState();
  int near = -1;
  {
    const PhaseTimer timer(stats_.phases.nearest_s);
    near = forest_.nearest(rand_state_, rand_tcp_);
  }
  const StateMetric& metric = forest_.metric();
  const double vmax = settings_.max_linear_speed, wmax = settings_.max_angular_speed;

  // The C twists first, on the one stream (steered ones draw for their spread too), then their
  // rollouts, on as many threads as there are, then the choice in the order they were drawn.
  const long controls = settings_.controls;
  controls_.resize(controls);
  outcomes_.resize(controls);
  for (long c = 0; c < controls; ++c)
    controls_[c] = c < settings_.steered_controls
                       ? steerTowards(forest_.node(near).tcp, rand_tcp_, c > 0)
                       : Twist2{uniform(rng_, -vmax, vmax), uniform(rng_, -vmax, vmax), uniform(rng_, -wmax, wmax)};
  {
    const PhaseTimer timer(stats_.phases.rollout_s);
    const State& from = forest_.node(near).state;
    pool_.run(static_cast<int>(controls), [&](int c, int, mjData* d) {
      outcomes_[c] = gamma_(d, from, controls_[c], settings_.control_duration);
    });
  }
  std::optional<TransitionResult> best;
  Twist2 best_control;
  double best_distance = std::numeric_limits<double>::infinity();
  for (long c = 0; c < controls; ++c) {
    TransitionResult& r = outcomes_[c];
    ++stats_.rollouts;
    stats_.max_contacts = std::max(stats_.max_contacts, r.max_contacts);
    stats_.max_constraint_rows = std::max(stats_.max_constraint_rows, r.max_constraint_rows);
    if (!r.ok()) continue;
    double dist = metric.distance(r.tcp, r.state, rand_tcp_, rand_state_);
    if (settings_.contact_penalty > 0) dist += settings_.contact_penalty * r.max_object_contact_pairs;
    if (dist < best_distance) best_distance = dist, best_control = controls_[c], best = std::move(r);
  }
  if (!best) {
    ++stats_.failed_expansions;
    return false;
  }
  const double h = task_.heuristic(best->state, best->tcp);
  stats_.heuristic_best = std::min(stats_.heuristic_best, h);
  stats_.edge_contact_pairs += best->max_object_contact_pairs;
  const PhaseTimer timer(stats_.phases.nearest_s);  // the insertion into the index
  forest_.addNode(near, std::move(best->state), best->tcp, best_control, h);
  return true;
}

// The twist that would carry the tool from `from` to `to` in one control, scaled down as a whole
// into the speed bounds so that its direction is kept. Steered controls after the first add a
// little random spread so that they are not all the same rollout.
Twist2 ForestPlanner::steerTowards(const Pose2& from, const Pose2& to, bool spread) {
  const double duration = settings_.control_duration;
  const double vmax = settings_.max_linear_speed, wmax = settings_.max_angular_speed;
  Twist2 v{(to.x - from.x) / duration, (to.y - from.y) / duration, wrapAngle(to.yaw - from.yaw) / duration};
  if (spread) {
    v.vx += uniform(rng_, -vmax, vmax) * 0.3, v.vy += uniform(rng_, -vmax, vmax) * 0.3;
  }
  const double scale = std::max({1.0, std::abs(v.vx) / vmax, std::abs(v.vy) / vmax});
  // Clamped after scaling too: the division can land one ulp past the bound.
  v.vx = std::clamp(v.vx / scale, -vmax, vmax), v.vy = std::clamp(v.vy / scale, -vmax, vmax);
  v.omega = std::clamp(v.omega, -wmax, wmax);
  return v;
}

// Alg. 4.
std::optional<MotionSegment> ForestPlanner::evaluateProgress(int node) {
  const ForestNode& n = forest_.node(node);
  int chosen = -1;
  SegmentReason reason = SegmentReason::Progress;
  if (task_.goal(n.state, n.tcp)) {
    chosen = node, reason = SegmentReason::Goal;
  } else if (!settings_.goal_horizon) {
    const double p = forest_.transit(n.tree).size() < 2 ? settings_.no_transit_progress * settings_.progress
                                                       : settings_.progress;
    if (current_h_ - n.heuristic > p)
      chosen = node, reason = SegmentReason::Progress;
    else if (forest_.size() >= settings_.max_forest_size)
      chosen = settings_.forest_limit_best_node ? forest_.bestNode() : forest_.bestLeaf(),
      reason = SegmentReason::ForestLimit;
  }
  if (chosen < 0) return std::nullopt;
  recordSnapshot(chosen);
  return extract(chosen, reason);
}

MotionSegment ForestPlanner::extract(int node, SegmentReason reason) const {
  MotionSegment s;
  const std::vector<int> branch = forest_.branch(node);
  const ForestNode& root = forest_.node(branch.front());
  s.tree = root.tree;
  s.reason = reason;
  s.root = root.state;
  s.transit = forest_.transit(root.tree);
  s.control_duration = controlDuration();
  for (size_t k = 1; k < branch.size(); ++k) {
    const ForestNode& n = forest_.node(branch[k]);
    s.controls.push_back(n.control);
    s.predicted.push_back(n.state);
  }
  s.predicted_heuristic = forest_.node(node).heuristic;
  return s;
}

void ForestPlanner::recordSnapshot(int chosen) {
  if (!settings_.record_forest) return;
  for (int i = 0; i < forest_.size(); ++i) {
    const ForestNode& n = forest_.node(i);
    stats_.node_xy.push_back({static_cast<float>(n.tcp.x), static_cast<float>(n.tcp.y)});
    stats_.node_parent.push_back(n.parent);
    stats_.node_tree.push_back(n.tree);
  }
  if (chosen >= 0) stats_.chosen_branch = forest_.branch(chosen);
}

}  // namespace kdrrf
