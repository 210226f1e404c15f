// The forest engine's settings: one member per planner parameter, named as the parameter, whose
// initialiser is that parameter's default. planner_parameters.cpp declares each parameter once
// (range, unit, help, source, the member it sets); nothing else gives a default.
#pragma once

#include "kdrrf/planners/params.h"
#include "kdrrf/planners/root_sampler.h"
#include "kdrrf/planners/state_metric.h"
#include "kdrrf/planners/transit_planner.h"
#include "kdrrf/world/transition.h"

namespace kdrrf {

// When a cycle ends: at progress p or S_max nodes (dhRRT, kdRRF), or only at the goal (kdRRT).
enum class Horizon { Dynamic, Goal };
// The chosen tree's executed transit: lift, move across, descend (else a shortcut RRT-Connect
// path), or the ExistsPath witness as found.
enum class TransitExecution { Natural, Planned };
// At S_max without progress, where the executed branch ends: the best leaf (Alg. 4) or best node.
enum class ForestLimitNode { Leaf, Best };

struct ForestSettings {
  // Forest shape and horizon (Alg. 1, 2, 4).
  int trees = 5;
  bool transit = true;
  Horizon horizon = Horizon::Dynamic;
  bool replan = true;
  double progress = 0.05;
  // The share of p that ends a cycle at a node of the tree that needs no transit (the current
  // state's): below 1 a push from where the hand is wins over a transit's for a little less progress.
  double no_transit_progress = 1.0;
  long max_forest_size = 200;
  // Controls (Alg. 3) and Gamma's bounds.
  long controls = 5;
  long steered_controls = 0;  // of the C controls, how many steer at q_rand (at most C count)
  double control_duration = 0.2;
  TransitionParams gamma;
  // Roots (Alg. 2, Sec. IV-A).
  RootSamplingParams roots;
  long root_attempts = 20;
  int ik_restarts = 3;
  double root_joint_margin = 1e-3;  // rad: roots' IK solutions stay this far inside every limit
  // Transit motions.
  TransitParams transit_paths;
  TransitExecution transit_execution = TransitExecution::Natural;
  // SampleState and Distance of Alg. 3.
  ObjectSelection rand_object_selection = ObjectSelection::Uniform;
  double object_sample_radius = 0.15;
  double descent_bias = 0;
  double tool_near_object = 0.8;
  StateMetric metric;
  double contact_penalty = 0;
  ForestLimitNode forest_limit_node = ForestLimitNode::Leaf;
  bool record_forest = false;
  // With more than one thread, the next expansion is drawn and its rollouts started before this one
  // ends (ForestPlanner::Expansion): the same expansions, the threads busier.
  bool expand_ahead = true;

  // The settings that `params` (declared by forestPlannerParams) holds. Throws ParamError for
  // combinations that no single range can refuse.
  static ForestSettings from(const ParamSet& params);
  // Whether any choice reads the task's gradient (task-oriented roots or a guided q_rand).
  bool readsGradient() const;
};

}  // namespace kdrrf
