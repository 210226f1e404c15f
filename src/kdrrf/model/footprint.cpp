#include "kdrrf/model/footprint.h"

#include <cmath>

namespace kdrrf {
namespace {

// The rectangle's own x and y axes in the world frame.
Eigen::Vector2d axisX(const Footprint& r) { return {std::cos(r.pose.yaw), std::sin(r.pose.yaw)}; }
Eigen::Vector2d axisY(const Footprint& r) { return {-std::sin(r.pose.yaw), std::cos(r.pose.yaw)}; }

// Half the length of the rectangle's projection onto the unit vector u.
double projectedHalfExtent(const Footprint& r, const Eigen::Vector2d& u) {
  return 0.5 * r.size_x * std::abs(axisX(r).dot(u)) + 0.5 * r.size_y * std::abs(axisY(r).dot(u));
}

}  // namespace

std::array<Eigen::Vector2d, 4> corners(const Footprint& r) {
  const Eigen::Vector2d c(r.pose.x, r.pose.y);
  const Eigen::Vector2d hx = 0.5 * r.size_x * axisX(r);
  const Eigen::Vector2d hy = 0.5 * r.size_y * axisY(r);
  return {c - hx - hy, c + hx - hy, c + hx + hy, c - hx + hy};
}

// Two convex polygons are disjoint exactly when some edge normal separates their projections; a
// rectangle's edge normals are its two axes, so four axes decide it.
bool overlaps(const Footprint& a, const Footprint& b) {
  const Eigen::Vector2d d(b.pose.x - a.pose.x, b.pose.y - a.pose.y);
  for (const Eigen::Vector2d& u : {axisX(a), axisY(a), axisX(b), axisY(b)}) {
    const double gap = std::abs(d.dot(u)) - projectedHalfExtent(a, u) - projectedHalfExtent(b, u);
    if (gap >= -kFootprintTolerance) return false;
  }
  return true;
}

bool contains(const Footprint& r, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d(p.x() - r.pose.x, p.y() - r.pose.y);
  return std::abs(d.dot(axisX(r))) <= 0.5 * r.size_x + kFootprintTolerance &&
         std::abs(d.dot(axisY(r))) <= 0.5 * r.size_y + kFootprintTolerance;
}

bool containsFootprint(const Footprint& outer, const Footprint& inner) {
  for (const Eigen::Vector2d& c : corners(inner))
    if (!contains(outer, c)) return false;
  return true;
}

Footprint footprint(const ObjectSpec& o) { return {o.pose, o.size_x, o.size_y}; }
Footprint footprint(const ObstacleSpec& o) { return {o.pose, o.size_x, o.size_y}; }
Footprint footprint(const TableSpec& t) { return {{t.center_x, t.center_y, 0}, t.size_x, t.size_y}; }
Footprint footprint(const GoalRegion& g) { return {{g.center_x, g.center_y, 0}, g.size_x, g.size_y}; }

}  // namespace kdrrf
