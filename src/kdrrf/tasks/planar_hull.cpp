#include "kdrrf/tasks/planar_hull.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace kdrrf {
namespace {

// z of (b - a) x (c - a): > 0 when a, b, c turn counter-clockwise.
double cross(const Point2& a, const Point2& b, const Point2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// Whether q, known to be collinear with [a, b], lies within the segment's bounding box.
bool onSegment(const Point2& a, const Point2& b, const Point2& q) {
  return std::min(a.x(), b.x()) <= q.x() && q.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= q.y() &&
         q.y() <= std::max(a.y(), b.y());
}

// Whether the closed segments [p0, p1] and [q0, q1] share a point (orientation tests).
bool segmentsIntersect(const Point2& p0, const Point2& p1, const Point2& q0, const Point2& q1) {
  const double d1 = cross(q0, q1, p0), d2 = cross(q0, q1, p1);
  const double d3 = cross(p0, p1, q0), d4 = cross(p0, p1, q1);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  if (d1 == 0 && onSegment(q0, q1, p0)) return true;
  if (d2 == 0 && onSegment(q0, q1, p1)) return true;
  if (d3 == 0 && onSegment(p0, p1, q0)) return true;
  if (d4 == 0 && onSegment(p0, p1, q1)) return true;
  return false;
}

double segmentDistance(const Point2& p0, const Point2& p1, const Point2& q0, const Point2& q1) {
  if (segmentsIntersect(p0, p1, q0, q1)) return 0.0;
  return std::min({pointSegmentDistance(p0, q0, q1), pointSegmentDistance(p1, q0, q1), pointSegmentDistance(q0, p0, p1),
                   pointSegmentDistance(q1, p0, p1)});
}

// Whether p lies inside or on a convex polygon of at least three vertices, either orientation.
bool insideConvex(const Polygon2& poly, const Point2& p) {
  bool pos = false, neg = false;
  for (size_t k = 0; k < poly.size(); ++k) {
    const double c = cross(poly[k], poly[(k + 1) % poly.size()], p);
    pos = pos || c > 0;
    neg = neg || c < 0;
    if (pos && neg) return false;
  }
  return true;
}

}  // namespace

std::array<Point2, 4> rectangleCorners(const Pose2& pose, double size_x, double size_y) {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double hx = size_x / 2, hy = size_y / 2;
  const auto corner = [&](double u, double v) { return Point2(pose.x + c * u - s * v, pose.y + s * u + c * v); };
  return {corner(-hx, -hy), corner(hx, -hy), corner(hx, hy), corner(-hx, hy)};
}

Polygon2 convexHull(std::vector<Point2> points) {
  const auto less = [](const Point2& a, const Point2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); };
  std::sort(points.begin(), points.end(), less);
  points.erase(std::unique(points.begin(), points.end()), points.end());
  const size_t n = points.size();
  if (n < 3) return points;

  // Lower chain left to right, then upper chain right to left; a non-left turn pops the middle
  // point, which drops collinear vertices as well.
  Polygon2 hull(2 * n);
  size_t k = 0;
  for (size_t i = 0; i < n; ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (size_t i = n - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

double pointSegmentDistance(const Point2& p, const Point2& s0, const Point2& s1) {
  const Point2 d = s1 - s0;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - s0).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (p - (s0 + t * d)).norm();
}

double convexPolygonDistance(const Polygon2& a, const Polygon2& b) {
  if (a.empty() || b.empty()) return std::numeric_limits<double>::infinity();
  // Containment leaves the boundaries apart: test one vertex of each against the other.
  if (a.size() >= 3 && insideConvex(a, b.front())) return 0.0;
  if (b.size() >= 3 && insideConvex(b, a.front())) return 0.0;
  // Otherwise the polygons meet iff their boundaries do, and when apart the closest points lie on
  // the boundaries: the minimum over edge pairs. A 1- or 2-vertex polygon has one edge.
  const size_t na = a.size() < 3 ? 1 : a.size(), nb = b.size() < 3 ? 1 : b.size();
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < na; ++i) {
    const Point2& a0 = a[i];
    const Point2& a1 = a[(i + 1) % a.size()];
    for (size_t j = 0; j < nb; ++j) {
      best = std::min(best, segmentDistance(a0, a1, b[j], b[(j + 1) % b.size()]));
      if (best == 0.0) return 0.0;
    }
  }
  return best;
}

double rectangleDistance(const Pose2& a, double a_size_x, double a_size_y, const Pose2& b, double b_size_x,
                         double b_size_y) {
  const auto ca = rectangleCorners(a, a_size_x, a_size_y);
  const auto cb = rectangleCorners(b, b_size_x, b_size_y);
  return convexPolygonDistance(Polygon2(ca.begin(), ca.end()), Polygon2(cb.begin(), cb.end()));
}

}  // namespace kdrrf
