// One tree/forest engine for kdRRF and its baselines (configurations, not forks):
//   kdRRF    N_tree roots, transit motions, dynamic horizon (p, S_max), replanning   (Alg. 1-4)
//   dhRRT    one tree at the current state, no transit, dynamic horizon, replanning
//   kdRRT    one tree grown until a node reaches the goal, executed open loop
//   r-kdRRT  kdRRT that replans when the goal does not hold after execution
// The planner computes one motion segment per call to plan(); the closed loop of Alg. 1 lives in
// execution/closed_loop.h. Planners poll a termination condition and never read a clock.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "kdrrf/planners/forest.h"
#include "kdrrf/planners/motion_segment.h"
#include "kdrrf/planners/params.h"
#include "kdrrf/planners/planner_parameters.h"
#include "kdrrf/planners/root_sampler.h"
#include "kdrrf/planners/termination.h"
#include "kdrrf/planners/transit_planner.h"
#include "kdrrf/planners/worker_pool.h"
#include "kdrrf/tasks/task.h"
#include "kdrrf/world/transition.h"

namespace kdrrf {

// Wall time of one planning cycle by phase, in seconds: transit queries (Q^R_free checks and
// ExistsPath), IK of sampled roots, rollouts of Gamma, nearest-neighbour search and insertion, and
// the cycle as a whole (the rest is total minus the parts). Measured only: no outcome reads them.
struct PhaseTimes {
  double transit_s = 0, ik_s = 0, rollout_s = 0, nearest_s = 0, total_s = 0;
  double rest_s() const { return total_s - transit_s - ik_s - rollout_s - nearest_s; }
  PhaseTimes& operator+=(const PhaseTimes& o) {
    transit_s += o.transit_s, ik_s += o.ik_s, rollout_s += o.rollout_s, nearest_s += o.nearest_s,
        total_s += o.total_s;
    return *this;
  }
};

// Gamma's rollouts over cycles or trials: how many, the objects frozen in them (summed), and how
// many were redone because a frozen object was reached (TransitionParams::freeze_unreachable).
struct RolloutTally {
  long rollouts = 0, frozen_objects = 0, freeze_redos = 0;
  RolloutTally& operator+=(const RolloutTally& o) {
    rollouts += o.rollouts, frozen_objects += o.frozen_objects, freeze_redos += o.freeze_redos;
    return *this;
  }
};

// What one planning cycle did (reported per cycle in the run results).
struct CycleStats {
  int forest_size = 0;
  std::vector<int> tree_sizes;
  int expansions = 0;         // ExpandForest calls
  int failed_expansions = 0;  // no sampled control gave a valid, projectable outcome
  int rollouts = 0;           // calls of Gamma
  // The active set (TransitionParams::freeze_unreachable): objects frozen, summed over the
  // rollouts, and rollouts redone because the arm or a moving object reached a frozen one.
  long frozen_objects = 0;
  int freeze_redos = 0;
  int root_attempts = 0;
  int roots_rejected_ik = 0, roots_rejected_collision = 0, roots_rejected_path = 0;
  // Chosen segments whose root was reachable at the planning resolution only (the cycle then
  // grew a new forest); see ForestPlanner::executableTransit.
  int transits_unexecutable = 0;
  // Forests sampled again because no push could start from the current state and no root was found.
  int root_respawns = 0;
  double heuristic_start = 0;
  double heuristic_best = 0;  // lowest h in the forest
  bool timed_out = false;
  int chosen_tree = -1;
  size_t forest_bytes = 0;
  int max_contacts = 0, max_constraint_rows = 0;  // peak use of MuJoCo's buffers in the rollouts
  // Summed over the nodes the expansions added: each edge's concurrent object contact pairs
  // (TransitionResult::max_object_contact_pairs), what contact_penalty weighs.
  long edge_contact_pairs = 0;
  PhaseTimes phases;
  RolloutTally rolloutTally() const { return {rollouts, frozen_objects, freeze_redos}; }
  // Forest snapshot for pictures (only when record_forest is on): tool x, y per node, parents.
  std::vector<std::array<float, 2>> node_xy;
  std::vector<int> node_parent, node_tree, chosen_branch;
};

// The bounds of Gamma a planner with these parameters plans with (an executor executes with them).
TransitionParams transitionParams(const ParamSet& params);

// Thrown by ForestPlanner::plan when its forest can hold no tree but the current state's (no
// transit motions, or trees = 1) and no rollout can start from that state: no node could be added.
class UnstartableState : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class ForestPlanner {
 public:
  // `threads` roll out the C controls of an expansion at once; the result is the same for every
  // number of threads (the controls are drawn first, on one stream, and compared in order).
  ForestPlanner(const World& world, const Task& task, ParamSet params, std::uint64_t seed, int threads = 1);
  ~ForestPlanner();
  ForestPlanner(const ForestPlanner&) = delete;
  ForestPlanner& operator=(const ForestPlanner&) = delete;

  // One cycle: SpawnForest from `current`, then ExpandForest / EvaluateProgress until a segment is
  // chosen (returned) or `ptc` fires (nullopt). Throws UnstartableState where nothing can grow.
  std::optional<MotionSegment> plan(const State& current, const TerminationCondition& ptc);

  const CycleStats& stats() const { return stats_; }
  const ParamSet& params() const { return params_; }
  const World& world() const { return world_; }
  const Forest& forest() const { return forest_; }
  const TransitionFunction& transition() const { return gamma_; }
  // Whether the closed loop replans after executing a segment (false for kdRRT).
  bool replans() const { return settings_.replan; }
  const ForestSettings& settings() const { return settings_; }
  int threads() const { return pool_.threads(); }
  // The twist that carries the tool from `from` to `to` in one control, in the speed bounds;
  // `spread` (two draws within the linear speed bounds, or null) adds 0.3 of each to vx, vy.
  Twist2 steerTowards(const Pose2& from, const Pose2& to, const double* spread) const;
  double controlDuration() const { return settings_.control_duration; }

  // The transit planner of the chosen trees' executed paths, with its random stream: the closed
  // loop's arm moves outside a forest (execution/recovery.h) plan with it too, after setObstacles.
  TransitPlanner& transitPlanner() { return transit_; }

  // The tool's planar pose at the arm joints of q (forward kinematics in the planner's model).
  Pose2 toolPose(const State& q);

 private:
  // What one root attempt of SpawnForest found.
  struct RootAttempt {
    enum class Outcome { Skipped, NoIk, Collision, NoPath, Found } outcome = Outcome::Skipped;
    panda::Joints joints{};
    JointPath path;  // the ExistsPath witness, when Found
    double ik_s = 0, transit_s = 0;
  };
  RootAttempt attemptRoot(const State& current, const Pose2& tcp, Rng& rng, TransitPlanner& transit, mjData* d,
                          const TerminationCondition& stop) const;
  // One forest for the current state, grown until a node is chosen (plan() without the stats reset).
  std::optional<MotionSegment> growAndChoose(const State& current, const TerminationCondition& ptc);
  // Replaces the chosen segment's ExistsPath witness by the path to execute; false when there is none.
  bool executableTransit(const State& current, MotionSegment& segment, const TerminationCondition& ptc);
  void spawnForest(const State& current, const Pose2& tcp, const TerminationCondition& ptc);
  // One expansion of Alg. 3: its random draws, the nearest node, the C twists and their rollouts.
  // With more than one thread, the next expansion is drawn and its rollouts queued before this one
  // ends (against the forest without this one's node), so that the threads go on with them while
  // this one's node is chosen and inserted; its nearest node is looked up again when its turn
  // comes, and its twists made and rolled out anew where that changed. The draws come from the one
  // stream in the same order either way, so every expansion is the same at any thread count.
  struct Expansion {
    Rng rng_before;  // the planner's stream before this expansion's draws
    State rand_state;
    Pose2 rand_tcp;
    std::vector<double> draws;  // the twists' random numbers, in the order they were drawn
    int near = -1;
    State from;  // the nearest node's state: a copy, as the forest grows while rollouts run
    std::vector<Twist2> controls;
    std::vector<TransitionResult> outcomes;
    WorkerPool::Ticket rollouts;  // null until queued
  };
  bool expandForest();
  void drawExpansion(Expansion& e);
  int nearestNode(const Expansion& e);            // to e's q_rand, in the forest as it is now
  void aimExpansion(Expansion& e, int near);      // from that node: its state and the twists
  void queueRollouts(Expansion& e);
  // Drops an expansion drawn ahead that will not be used, and gives the stream back its draws.
  void dropExpansionAhead();
  std::optional<MotionSegment> evaluateProgress(int node);
  MotionSegment extract(int node, SegmentReason reason) const;
  void sampleRandomState(State& rand_state, Pose2& rand_tcp);
  void recordSnapshot(int chosen);

  const World& world_;
  const Task& task_;
  ParamSet params_;
  ForestSettings settings_;
  Rng rng_;
  MjDataPtr data_;
  TransitionFunction gamma_;
  TransitPlanner transit_;  // the chosen tree's executed path
  WorkerPool pool_;
  std::vector<std::unique_ptr<TransitPlanner>> root_transits_;  // one per pool worker: root attempts
  std::vector<RootAttempt> attempts_;
  Forest forest_;
  CycleStats stats_;

  State current_;
  double current_h_ = 0;
  std::vector<double> root_probabilities_;  // P(i) of Sec. IV-A at the current state
  std::vector<double> rand_probabilities_;  // q_rand's object choice: uniform, or P(i) when guided
  std::vector<Eigen::Vector3d> gradients_;  // grad_{q_i} h at the current state, when a choice reads it
  State rand_state_;                  // q_rand's template: the current state
  std::unique_ptr<Expansion> now_, ahead_;  // this expansion, and the next one when drawn ahead
  bool drawn_ahead_ = false;
  std::vector<std::unique_ptr<ObjectFreeze>> freezes_;  // one per pool thread
};

}  // namespace kdrrf
