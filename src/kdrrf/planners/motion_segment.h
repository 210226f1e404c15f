// What a planning cycle hands to execution: the paired motion segment (transit path, controls) of
// the paper's Sec. III-B, with the states the planner's model predicts after each control.
#pragma once

#include <string>
#include <vector>

#include "kdrrf/planners/transit_planner.h"
#include "kdrrf/world/state.h"

namespace kdrrf {

// Why EvaluateProgress (Alg. 4) stopped growing the forest.
enum class SegmentReason { Goal, Progress, ForestLimit };
const char* toString(SegmentReason r);

struct MotionSegment {
  JointPath transit;             // from the current arm configuration to the tree's root; empty if none
  double transit_lift_m = 0;     // the lift of a lift-move-descend transit, 0 for any other path
  std::vector<Twist2> controls;  // rearranging action: twists applied for control_duration each
  double control_duration = 0;
  std::vector<State> predicted;  // the planner's prediction after each control
  State root;                    // the tree's root state (objects as observed, arm at the root)
  int tree = 0;
  SegmentReason reason = SegmentReason::Progress;
  double predicted_heuristic = 0;
};

}  // namespace kdrrf
