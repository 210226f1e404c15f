// The tool's straight Cartesian line, pointing down, as joint waypoints: the primitive that
// transit paths (lift, move, descend) and the moves out of a contact are made of.
#pragma once

#include <mujoco/mujoco.h>

#include "kdrrf/model/geometry.h"
#include "kdrrf/model/random.h"
#include "kdrrf/planners/joint_path.h"
#include "kdrrf/world/world.h"

namespace kdrrf {

// rad: a larger step between consecutive IK waypoints means the solver jumped to another branch.
constexpr double kMaxWaypointJump = 0.3;

// Appends to `path` the configurations along the tool's straight line from path.back() to
// `target` at `height`, in `steps` equal steps, each solved by IK seeded at the one before (so
// the arm moves continuously); a step whose solution jumps past kMaxWaypointJump is halved up to
// `refinement` times (transit_line_refinement). False when IK fails or jumps branch; `path` then
// holds the waypoints reached. `data` is scratch; `rng` feeds the IK.
bool appendToolLine(const World& world, mjData* data, Rng& rng, int refinement, JointPath& path, const Pose2& target,
                    double height, int steps);

}  // namespace kdrrf
