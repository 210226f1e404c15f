// How the full executor times a transit path for its servo: the path is cut into strokes, runs of
// waypoints along which the joint-space direction turns little, and each stroke is followed from
// rest to rest on one minimum-jerk profile along its polyline, slow enough that no joint exceeds
// half its velocity limit or half its acceleration limit (the Franka's published ones).
//
// Why: a servo whose torques are bounded cannot follow a reference that accelerates faster than
// the arm can. With the profile sized by velocity alone, a 5 mm step of a Cartesian descent took
// 17 ms and asked some 200 rad/s^2 of joint 2 (its limit is 7.5); stretched out at the table's far
// edge, where gravity already takes most of joint 2's 87 Nm, the arm could not brake and ran 6 mm
// below the pushing height or past a joint limit (real suite, full executor, build e487232248:
// 5 of its first 108 trials failed so). Rest to rest at every waypoint would double a transit's
// time (median 2.3 s to 4.9 s over 290 transit paths of those runs); in strokes (4 a path, median)
// it is 2.9 s, the stops kept at the path's corners.
#pragma once

#include <vector>

#include "kdrrf/model/panda.h"
#include "kdrrf/world/kinematics.h"

namespace kdrrf {

class TransitStroke {
 public:
  // Waypoints of a path (at least two, consecutive ones distinct); the duration is computed.
  explicit TransitStroke(std::vector<JointVector> waypoints);

  double duration() const { return duration_; }  // the shortest within the limits
  const std::vector<JointVector>& waypoints() const { return waypoints_; }
  // The reference at `fraction` (0 to 1) of a traversal that takes `seconds` (at least duration(),
  // e.g. rounded up to whole physics steps): position and velocity.
  void sample(double fraction, double seconds, JointVector& q, JointVector& qd) const;

 private:
  std::vector<JointVector> waypoints_;
  std::vector<double> arc_;  // cumulative joint-space length at each waypoint, normalised to [0, 1]
  double duration_;
};

// A stroke ends at a waypoint where the direction turns by more than this (rad, ours): there the
// reference stops, as the path's corner asks; smaller turns (the IK steps of a Cartesian line) are
// passed at speed: the joint-space speed is the same on both sides, and the velocity turns by at
// most this angle.
inline constexpr double kStrokeTurn = 0.175;
// The minimum-jerk profile s(t) = 10 t^3 - 15 t^4 + 6 t^5 on [0, 1]: its peak speed and its peak
// acceleration, per unit length and duration.
inline constexpr double kMinimumJerkPeakSpeed = 1.875;
inline constexpr double kMinimumJerkPeakAcceleration = 5.773502691896258;  // 10 / sqrt(3)

// The path's strokes in order; zero-length segments are dropped. An empty result: nothing moves.
std::vector<TransitStroke> transitStrokes(const std::vector<panda::Joints>& path);

}  // namespace kdrrf
