// Root sampling of SpawnForest (Alg. 2, Sec. IV-A): which object a new tree's root is placed near,
// uniformly (P(i) = 1/N) or task-oriented (P(i) = f(|grad_{q_i} h|) / Z with f(x) = e^x or x^k),
// and the end-effector pose near it.
#pragma once

#include <string>
#include <vector>

#include "kdrrf/model/random.h"
#include "kdrrf/tasks/task.h"

namespace kdrrf {

struct RootSamplingParams {
  std::string selection = "task";  // "uniform" or "task"
  std::string stretch = "exp";     // f for task-oriented selection: "exp" (e^x) or "power" (x^k)
  double power = 2.0;              // k of the power stretch
  double min_distance = 0.05;      // m, tool centre to object centre
  double max_distance = 0.12;      // m
  // Pushing-aware roots (ours, in kdrrf-guided but for relocating): the tool behind the object, on the side of
  // +grad_{q_i} h, so that a push along -grad moves it downhill; bearing spread +-behind_spread.
  bool behind = false;
  double behind_spread = kPi / 6;  // rad
  // Of the two equivalent yaws (nearestEquivalentYaw), also try the other where the first's IK
  // turns the wrist (joint 7) by more than a quarter turn or fails, and keep the smaller turn
  // (ours, `root_yaw=wrist`, the default of every forest preset).
  bool least_wrist_turn = false;
};

// P(i) for every object from grad_{q_i} h (`gradients`, one per object; unread when the selection is
// uniform). With the power stretch and every gradient zero, Z = 0: the distribution falls back to
// uniform rather than being undefined, and so it does when Z is not finite.
std::vector<double> objectSelectionProbabilities(const std::vector<Eigen::Vector3d>& gradients,
                                                 const RootSamplingParams& params);

// Draws an index from a discrete distribution (probabilities summing to 1) by inverting its CDF.
int sampleIndex(const std::vector<double>& probabilities, Rng& rng);

// A tool pose at a random distance in [min, max] and a random bearing from `object`, random yaw.
Pose2 sampleToolPoseNear(const Pose2& object, const RootSamplingParams& params, Rng& rng);
// With params.behind and a non-zero planar gradient: the bearing is grad's direction (the object's
// uphill side) plus a uniform spread, and the yaw puts the fingers in line with the push, the
// leading one facing the object; otherwise sampleToolPoseNear.
Pose2 sampleToolPoseBehind(const Pose2& object, const Eigen::Vector3d& gradient, const RootSamplingParams& params,
                           Rng& rng);
// The hand is symmetric under a half turn about its approach axis (palm and fingers, see
// models/panda_body.xml), so yaw and yaw + pi are the same tool: of the two, the one nearer
// `current_yaw`, which spares the wrist up to half a turn in the transit to the root.
double nearestEquivalentYaw(double yaw, double current_yaw);

}  // namespace kdrrf
