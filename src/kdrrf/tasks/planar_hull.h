// Planar geometry for the tasks layer: oriented-rectangle footprints, 2-D convex hulls (Andrew's
// monotone chain) and the minimum distance between convex polygons. The sorting goal (paper Sec. V,
// after Ren et al. IROS 2022) compares the convex hulls of the classes' footprints; the scene
// generator uses the footprint distance to place objects without overlap.
// (model/footprint.h on another branch has an oriented-rectangle overlap test; to be unified.)
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "kdrrf/model/geometry.h"

namespace kdrrf {

using Point2 = Eigen::Vector2d;
using Polygon2 = std::vector<Point2>;

// The four corners of a rectangle with full edge lengths size_x, size_y centred at pose, in
// counter-clockwise order.
std::array<Point2, 4> rectangleCorners(const Pose2& pose, double size_x, double size_y);

// The convex hull of the points, counter-clockwise from the lowest (x, then y) point, without
// repeated or collinear vertices. Fewer than three distinct or only collinear points give the
// distinct extreme points (1 or 2 vertices); no points give an empty polygon.
Polygon2 convexHull(std::vector<Point2> points);

// Minimum Euclidean distance between two convex polygons given by their vertices in order (either
// orientation; one or two vertices stand for a point or a segment). 0 when the polygons touch,
// cross or one contains the other. O(n m): meant for hulls of a few dozen vertices.
double convexPolygonDistance(const Polygon2& a, const Polygon2& b);

// Distance between two rectangular footprints (0 when they overlap).
double rectangleDistance(const Pose2& a, double a_size_x, double a_size_y, const Pose2& b, double b_size_x,
                         double b_size_y);

// Distance from point p to the segment [s0, s1] (a point when s0 == s1).
double pointSegmentDistance(const Point2& p, const Point2& s0, const Point2& s1);

}  // namespace kdrrf
