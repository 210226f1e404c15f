#include "kdrrf/planners/tool_line.h"

#include <functional>

#include "kdrrf/world/kinematics.h"

namespace kdrrf {

bool appendToolLine(const World& world, mjData* data, Rng& rng, int refinement, JointPath& path, const Pose2& target,
                    double height, int steps) {
  setArm(world, data, path.back());
  const TcpPose start = tcpPose(world, data);
  PlanarIkOptions ik;
  ik.random_restarts = 0;  // continuity: only the previous waypoint seeds the next
  const double dyaw = wrapAngle(target.yaw - start.yaw());
  // The waypoint at fraction t of the line, seeded by the last one; a jump past kMaxWaypointJump
  // is taken for the other IK branch, unless halving the step (transit_line_refinement times) brings it
  // within: near the folded arm's singularity, by the base, a 2 cm step of the tool turned the
  // joints by 0.30-0.52 rad, which a step of a few millimetres turns by less.
  const std::function<bool(double, double, int)> reach = [&](double from_t, double to_t, int halvings) {
    const Pose2 p{start.position.x() + to_t * (target.x - start.position.x()),
                  start.position.y() + to_t * (target.y - start.position.y()), start.yaw() + to_t * dyaw};
    const double z = start.position.z() + to_t * (height - start.position.z());
    const auto q = solvePlanarIk(world, data, p, z, path.back(), rng, ik);
    if (q && jointDistance(*q, path.back()) <= kMaxWaypointJump) {
      path.push_back(*q);
      return true;
    }
    if (halvings <= 0) return false;
    const double mid = 0.5 * (from_t + to_t);
    return reach(from_t, mid, halvings - 1) && reach(mid, to_t, halvings - 1);
  };
  for (int k = 1; k <= steps; ++k)
    if (!reach(static_cast<double>(k - 1) / steps, static_cast<double>(k) / steps, refinement)) return false;
  return true;
}

}  // namespace kdrrf
