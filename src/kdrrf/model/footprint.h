// Footprints: the oriented rectangles that cuboids standing on the table cover on the plane z = 0.
// Scene validation, the scene generator and the renderer share these tests, so that "overlaps" and
// "on the table" mean the same thing everywhere.
#pragma once

#include <array>

#include <Eigen/Core>

#include "kdrrf/model/geometry.h"
#include "kdrrf/model/scene.h"

namespace kdrrf {

// An oriented rectangle: centre and yaw, and full edge lengths along its own x and y axes (m).
struct Footprint {
  Pose2 pose;
  double size_x = 0;
  double size_y = 0;
};

// How far two footprints may interpenetrate, or a point may lie outside one, and still count as
// touching: boxes placed edge to edge, or flush with the table's edge, must not be reported as
// overlapping or off the table because of the rounding in a rotated corner.
inline constexpr double kFootprintTolerance = 1e-9;  // m

// The corners in counter-clockwise order, starting at the rectangle's local (-x, -y) corner.
std::array<Eigen::Vector2d, 4> corners(const Footprint& r);

// Whether the two rectangles share area (separating axis test); touching edges do not count.
bool overlaps(const Footprint& a, const Footprint& b);

// Whether the point lies inside the rectangle or on its boundary.
bool contains(const Footprint& r, const Eigen::Vector2d& p);

// Whether every corner of `inner` lies inside `outer`; as both are convex, `inner` then lies inside.
bool containsFootprint(const Footprint& outer, const Footprint& inner);

// The footprints of the scene's parts. The table and goal regions are axis-aligned.
Footprint footprint(const ObjectSpec& o);
Footprint footprint(const ObstacleSpec& o);
Footprint footprint(const TableSpec& t);
Footprint footprint(const GoalRegion& g);

}  // namespace kdrrf
