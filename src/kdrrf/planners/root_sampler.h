// Root sampling of SpawnForest (Alg. 2, Sec. IV-A): which object a new tree's root is placed near,
// uniformly (P(i) = 1/N) or task-oriented (P(i) = f(|grad_{q_i} h|) / Z with f(x) = e^x or x^k),
// and the end-effector pose near it.
#pragma once

#include <string>
#include <vector>

#include "kdrrf/model/random.h"
#include "kdrrf/tasks/task.h"

namespace kdrrf {

// Which object a root (or q_rand) is placed near: P(i) = 1/N, or task-oriented by the gradient.
enum class ObjectSelection { Uniform, Task };
// The stretching function f of task-oriented selection: e^x or x^k.
enum class Stretch { Exp, Power };
// Where around its object a root's tool is: a uniform bearing and yaw, or behind it along +grad h.
enum class RootBearing { Uniform, Behind };
// Which of a root's two equivalent yaws: the one nearest the tool's, or the one whose IK turns the
// wrist least.
enum class RootYaw { Tool, Wrist };

// The members of the planner's parameters that root sampling reads; their initialisers are the
// parameters' defaults (planners/planner_parameters.cpp declares them).
struct RootSamplingParams {
  ObjectSelection root_selection = ObjectSelection::Task;
  Stretch stretch = Stretch::Exp;
  double stretch_power = 2.0;       // k of the power stretch
  double root_min_distance = 0.05;  // m, tool centre to object centre
  double root_max_distance = 0.12;  // m
  // Behind: the tool on the side of +grad_{q_i} h, so that a push along -grad moves the object
  // downhill, with a bearing spread of +-behind_spread (not a parameter).
  RootBearing root_bearing = RootBearing::Uniform;
  double behind_spread = kPi / 6;  // rad
  // Wrist (ours): of the two equivalent yaws (nearestEquivalentYaw), also try the other where the
  // first's IK turns the wrist (joint 7) by more than a quarter turn or fails; keep the smaller turn.
  RootYaw root_yaw = RootYaw::Tool;
};

// P(i) for every object from grad_{q_i} h (`gradients`, one per object; unread when `selection` is
// uniform). With the power stretch and every gradient zero, Z = 0: the distribution falls back to
// uniform rather than being undefined, and so it does when Z is not finite.
std::vector<double> objectSelectionProbabilities(const std::vector<Eigen::Vector3d>& gradients,
                                                 ObjectSelection selection, const RootSamplingParams& params);

// Draws an index from a discrete distribution (probabilities summing to 1) by inverting its CDF.
int sampleIndex(const std::vector<double>& probabilities, Rng& rng);

// A tool pose at a random distance in [min, max] and a random bearing from `object`, random yaw.
Pose2 sampleToolPoseNear(const Pose2& object, const RootSamplingParams& params, Rng& rng);
// With root_bearing behind and a non-zero planar gradient: the bearing is grad's direction (the object's
// uphill side) plus a uniform spread, and the yaw puts the fingers in line with the push, the
// leading one facing the object; otherwise sampleToolPoseNear.
Pose2 sampleToolPoseBehind(const Pose2& object, const Eigen::Vector3d& gradient, const RootSamplingParams& params,
                           Rng& rng);
// The hand is symmetric under a half turn about its approach axis (palm and fingers, see
// models/panda_body.xml), so yaw and yaw + pi are the same tool: of the two, the one nearer
// `current_yaw`, which spares the wrist up to half a turn in the transit to the root.
double nearestEquivalentYaw(double yaw, double current_yaw);

}  // namespace kdrrf
