#include "kdrrf/planners/forest_planner.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include <fmt/format.h>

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

TransitionParams transitionParams(const ParamSet& p) { return ForestSettings::from(p).gamma; }

ForestPlanner::ForestPlanner(const World& world, const Task& task, ParamSet params, std::uint64_t seed, int threads)
    : world_(world),
      task_(task),
      params_(std::move(params)),
      settings_(ForestSettings::from(params_)),
      rng_(seed),
      data_(world.makeData()),
      gamma_(world, settings_.gamma),
      transit_(world, settings_.transit_paths, deriveSeed(seed, 1)),
      pool_(world, threads),
      forest_(settings_.metric) {
  for (int w = 0; w < pool_.threads(); ++w) {
    root_transits_.push_back(std::make_unique<TransitPlanner>(world, settings_.transit_paths, 0));
    freezes_.push_back(
        std::make_unique<ObjectFreeze>(world, settings_.gamma.freeze_reach_margin, settings_.gamma.freeze_chain));
  }
  gamma_.stepsFor(controlDuration());  // throws if the duration is not a multiple of the timestep
  now_ = std::make_unique<Expansion>();
  ahead_ = std::make_unique<Expansion>();
}

ForestPlanner::~ForestPlanner() {
  // Rollouts still queued or running refer to the expansions: they end first.
  pool_.cancel(now_->rollouts);
  pool_.cancel(ahead_->rollouts);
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
  if (settings_.transit_execution == TransitExecution::Natural) path = transit_.executedPath(current.robot(), segment.transit.back(), ptc, &lift);
  if (!path) path = transit_.refine(current.robot(), segment.transit, ptc);
  if (!path) return false;
  segment.transit = std::move(*path);
  segment.transit_lift_m = lift;
  return true;
}

std::optional<MotionSegment> ForestPlanner::growAndChoose(const State& current, const TerminationCondition& ptc) {
  // With no root but the current state every node descends from it, so a push must start there.
  if (!settings_.transit || settings_.trees == 1) {
    if (const std::string why = gamma_.startError(data_.get(), current); !why.empty())
      throw UnstartableState(fmt::format("no push can start from the current state ({}), and the planner has no "
                                         "other root (transit={}, trees={})",
                                         why, settings_.transit, settings_.trees));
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
  root_probabilities_ = objectSelectionProbabilities(gradients_, settings_.roots.root_selection, settings_.roots);
  rand_probabilities_ = objectSelectionProbabilities(gradients_, settings_.rand_object_selection, settings_.roots);

  spawnForest(current, tcp, ptc);
  // Where no push can start from the current state and no other root was found, nothing can grow:
  // sample roots again, as the paper's unbounded "while True" would, rather than spin to the budget.
  if (forest_.numTrees() == 1 && settings_.trees > 1 && !ptc() && !gamma_.startError(data_.get(), current).empty()) {
    while (forest_.numTrees() == 1 && !ptc()) {
      ++stats_.root_respawns;
      spawnForest(current, tcp, ptc);
    }
  }
  std::optional<MotionSegment> segment;
  while (!segment && !ptc()) {
    if (expandForest()) segment = evaluateProgress(forest_.latest());
  }
  dropExpansionAhead();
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
    if (settings_.roots.root_yaw == RootYaw::Wrist && (!joints || wrist_turn(*joints) > kPi / 2)) {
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
void ForestPlanner::sampleRandomState(State& rand_state, Pose2& rand_tcp) {
  const TableSpec& t = world_.scene().table;
  for (int i = 0; i < current_.numObjects(); ++i) rand_state.setObject(i, current_.object(i));
  rand_tcp = {uniform(rng_, t.center_x - t.size_x / 2, t.center_x + t.size_x / 2),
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
  rand_state.setObject(i, p);
  if (uniform(rng_, 0, 1) < settings_.tool_near_object) {
    const double rt = settings_.object_sample_radius * std::sqrt(uniform(rng_, 0, 1));
    const double at = uniform(rng_, -kPi, kPi);
    rand_tcp.x = p.x + rt * std::cos(at), rand_tcp.y = p.y + rt * std::sin(at);
  }
}

// Alg. 3: nearest node to q_rand, C sampled twists propagated by Gamma, keep the outcome nearest
// q_rand among those whose rollout stayed valid and projectable (the paper picks the nearest, then
// checks the projection; checking first never keeps a control the paper would discard).
bool ForestPlanner::expandForest() {
  ++stats_.expansions;
  Expansion& e = *now_;
  if (drawn_ahead_) {
    // Drawn before the last node went in: the nearest node may be that one now.
    drawn_ahead_ = false;
    const int near = nearestNode(e);
    if (near != e.near) {
      pool_.cancel(e.rollouts);
      e.rollouts.reset();
      aimExpansion(e, near);
    }
  } else {
    drawExpansion(e);
    aimExpansion(e, nearestNode(e));
  }
  if (!e.rollouts) queueRollouts(e);
  if (settings_.expand_ahead && pool_.threads() > 1) {
    Expansion& next = *ahead_;
    next.rng_before = rng_;
    drawExpansion(next);
    aimExpansion(next, nearestNode(next));
    queueRollouts(next);
    drawn_ahead_ = true;
    std::swap(now_, ahead_);  // the next call's expansion; e stays valid, as expansions do not move
  }
  {
    const PhaseTimer timer(stats_.phases.rollout_s);
    pool_.wait(e.rollouts);
    e.rollouts.reset();
  }

  const StateMetric& metric = forest_.metric();
  std::optional<TransitionResult> best;
  Twist2 best_control;
  double best_distance = std::numeric_limits<double>::infinity();
  for (size_t c = 0; c < e.controls.size(); ++c) {
    TransitionResult& r = e.outcomes[c];
    ++stats_.rollouts;
    stats_.frozen_objects += r.frozen_objects;
    stats_.freeze_redos += r.freeze_redos;
    stats_.max_contacts = std::max(stats_.max_contacts, r.max_contacts);
    stats_.max_constraint_rows = std::max(stats_.max_constraint_rows, r.max_constraint_rows);
    if (!r.ok()) continue;
    double dist = metric.distance(r.tcp, r.state, e.rand_tcp, e.rand_state);
    if (settings_.contact_penalty > 0) dist += settings_.contact_penalty * r.max_object_contact_pairs;
    if (dist < best_distance) best_distance = dist, best_control = e.controls[c], best = std::move(r);
  }
  if (!best) {
    ++stats_.failed_expansions;
    return false;
  }
  const double h = task_.heuristic(best->state, best->tcp);
  stats_.heuristic_best = std::min(stats_.heuristic_best, h);
  stats_.edge_contact_pairs += best->max_object_contact_pairs;
  const PhaseTimer timer(stats_.phases.nearest_s);  // the insertion into the index
  forest_.addNode(e.near, std::move(best->state), best->tcp, best_control, h);
  return true;
}

// q_rand, then the twists' random numbers: the steered twists after the first draw their spread,
// the others their three components.
void ForestPlanner::drawExpansion(Expansion& e) {
  e.rand_state = rand_state_;
  sampleRandomState(e.rand_state, e.rand_tcp);
  const double vmax = settings_.gamma.max_linear_speed, wmax = settings_.gamma.max_angular_speed;
  e.draws.clear();
  for (long c = 0; c < settings_.controls; ++c) {
    if (c < settings_.steered_controls) {
      if (c == 0) continue;
      e.draws.push_back(uniform(rng_, -vmax, vmax));
      e.draws.push_back(uniform(rng_, -vmax, vmax));
    } else {
      e.draws.push_back(uniform(rng_, -vmax, vmax));
      e.draws.push_back(uniform(rng_, -vmax, vmax));
      e.draws.push_back(uniform(rng_, -wmax, wmax));
    }
  }
}

int ForestPlanner::nearestNode(const Expansion& e) {
  const PhaseTimer timer(stats_.phases.nearest_s);
  return forest_.nearest(e.rand_state, e.rand_tcp);
}

void ForestPlanner::aimExpansion(Expansion& e, int near) {
  e.near = near;
  const ForestNode& node = forest_.node(near);
  e.from = node.state;
  e.controls.resize(settings_.controls);
  size_t k = 0;
  for (long c = 0; c < settings_.controls; ++c) {
    if (c < settings_.steered_controls) {
      e.controls[c] = steerTowards(node.tcp, e.rand_tcp, c > 0 ? &e.draws[k] : nullptr);
      if (c > 0) k += 2;
    } else {
      e.controls[c] = Twist2{e.draws[k], e.draws[k + 1], e.draws[k + 2]};
      k += 3;
    }
  }
}

void ForestPlanner::queueRollouts(Expansion& e) {
  e.outcomes.assign(e.controls.size(), TransitionResult{});
  e.rollouts = pool_.post(static_cast<int>(e.controls.size()), [this, &e](int c, int worker, mjData* d) {
    e.outcomes[c] = gamma_(d, *freezes_[worker], e.from, e.controls[c], settings_.control_duration);
  });
}

void ForestPlanner::dropExpansionAhead() {
  if (!drawn_ahead_) return;
  pool_.cancel(now_->rollouts);
  now_->rollouts.reset();
  rng_ = now_->rng_before;
  drawn_ahead_ = false;
}

// The twist that would carry the tool from `from` to `to` in one control, scaled down as a whole
// into the speed bounds so that its direction is kept. Steered controls after the first add a
// little random spread so that they are not all the same rollout.
Twist2 ForestPlanner::steerTowards(const Pose2& from, const Pose2& to, const double* spread) const {
  const double duration = settings_.control_duration;
  const double vmax = settings_.gamma.max_linear_speed, wmax = settings_.gamma.max_angular_speed;
  Twist2 v{(to.x - from.x) / duration, (to.y - from.y) / duration, wrapAngle(to.yaw - from.yaw) / duration};
  if (spread) {
    v.vx += spread[0] * 0.3, v.vy += spread[1] * 0.3;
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
  } else if (settings_.horizon == Horizon::Dynamic) {
    const double p = forest_.transit(n.tree).size() < 2 ? settings_.no_transit_progress * settings_.progress
                                                       : settings_.progress;
    if (current_h_ - n.heuristic > p)
      chosen = node, reason = SegmentReason::Progress;
    else if (forest_.size() >= settings_.max_forest_size)
      chosen = settings_.forest_limit_node == ForestLimitNode::Best ? forest_.bestNode() : forest_.bestLeaf(),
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
