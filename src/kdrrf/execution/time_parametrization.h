// Jerk-limited time parametrisation of what the closed loop executes, for a robot commanded at a
// fixed rate (the Franka at 1 kHz): a transit path, or a cycle's sequence of pushes, becomes a
// JointTrajectory from rest to rest whose velocity, acceleration and jerk (joints and tool) stay
// within TrajectoryLimits.
//
// How: the motion is first written as joint velocities held for one sample each (a transit's
// lines; the pushes' twists projected through J^+ at every sample, as the executors do), then
// passed through three moving averages. A moving average of n samples bounds the next derivative
// by the largest change of the signal over n samples, divided by n; each length is the shortest
// that keeps that within the bound (the first for acceleration, the second for jerk, the third as
// long as the second, so that the jerk is continuous too), lengthened where the tool's limits ask.
// The averages keep the sum of the velocities, so the trajectory ends exactly where the motion
// does. A transit stops at rest at each corner of its path (where its direction turns by more than
// kStrokeTurn), so that it moves along the checked lines, and passes the small turns of a
// Cartesian line at speed within `transit_tolerance` of them (it stops at such a turn too where
// it would not be); each stroke from rest to rest has its own averages and the speed that makes it
// shortest. Pushes keep their planned speed (slower only where a limit asks) and pass from one
// control to the next at speed where the tool stays within `push_tolerance_*` of the planned
// path, stopping between the two where it would not.
#pragma once

#include <stdexcept>
#include <vector>

#include "kdrrf/execution/joint_trajectory.h"
#include "kdrrf/planners/joint_path.h"
#include "kdrrf/world/transition.h"

namespace kdrrf {

// A motion that cannot be made within the limits, or whose pushes cannot be projected.
class TrajectoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SmoothingOptions {
  double rate = 1000;               // samples per second
  double margin = 0.1;              // the trajectory stays within the limits times (1 - margin)
  double transit_tolerance = 5e-4;  // rad: a transit's farthest sample from its path's lines
  // Where the pushes pass from one control to the next at speed, the smoothed tool stays within
  // this of the planned path; it stops between them where it would not.
  double push_tolerance_m = 0.001;
  double push_tolerance_deg = 1.0;
  TrajectoryLimits limits = TrajectoryLimits::franka();
};

// How far a smoothed motion leaves the planned one: position (mm) and orientation (degrees) of the
// tool, the largest and the 99th percentile over the samples.
struct ToolDeviation {
  double max_mm = 0, p99_mm = 0, max_deg = 0, p99_deg = 0;
};

struct SmoothSegment {
  enum class Kind { Transit, Pushes };
  Kind kind = Kind::Transit;
  JointTrajectory trajectory;
  std::vector<LimitPeak> peaks;   // measurePeaks of the trajectory, against the limits with margin
  // Pushes: the controls' planned time; transits: the lines at the velocity bounds, without ramps.
  double planned_s = 0;
  // Pushes: < 1 where the limits made them slower than planned; transits: the slowest stroke's
  // share of the velocity bounds (a short stroke is quickest below them).
  double speed_scale = 1;
  ToolDeviation deviation;        // pushes: from the planned tool path; transits: from the path's
  double path_deviation_rad = 0;  // transits: the farthest sample from the path's lines (joint space)
  int rests = 0;                  // inner waypoints (transits) or control boundaries (pushes) it stops at
  int filter_samples[3] = {0, 0, 0};  // the three moving averages' lengths (the longest run's)
  // Pushes: the sample at which each control is done (its planned end, delayed by the averages).
  std::vector<int> control_ends;
};
const char* toString(SmoothSegment::Kind k);  // "transit", "pushes"

class TrajectoryGenerator {
 public:
  // `projection` and `push_height` are the planner's (Gamma's J^+ with its manifold feedback).
  TrajectoryGenerator(ArmModel arm, double push_height, TransitionParams projection, SmoothingOptions options = {});

  const SmoothingOptions& options() const { return options_; }
  TrajectoryLimits limits() const { return options_.limits.scaled(options_.margin); }

  // A transit path (at least one waypoint) from rest at its first waypoint to rest at its last.
  SmoothSegment transit(const JointPath& path) const;
  // Pushes from rest at `start`: each twist for `duration` s (a whole number of samples).
  SmoothSegment pushes(const panda::Joints& start, const std::vector<Twist2>& controls, double duration) const;
  // The planned motion of those pushes, unsmoothed: the twists projected at every sample from
  // `start`, their joint velocities held for one sample each (a velocity jump at every sample).
  JointTrajectory pushReference(const panda::Joints& start, const std::vector<Twist2>& controls, double duration,
                                double speed_scale = 1) const;

 private:
  ArmModel arm_;
  double push_height_;
  TransitionParams projection_;
  SmoothingOptions options_;
};

}  // namespace kdrrf
