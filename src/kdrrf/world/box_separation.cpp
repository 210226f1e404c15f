#include "kdrrf/world/box_separation.h"

#include <cmath>
#include <limits>

#include "kdrrf/model/box_projection.h"

namespace kdrrf {
namespace {

// Scalar on purpose: the order of these sums fixes the rounding of every transit's clearance, and
// so which path a run takes.
using Vec = std::array<double, 3>;

double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// Column k of a row-major 3x3 rotation: the box's axis k in the world frame.
Vec column(const mjtNum* mat, int k) { return {mat[k], mat[3 + k], mat[6 + k]}; }

}  // namespace

BoxSeparation boxSeparation(const mjtNum* pos1, const mjtNum* mat1, const mjtNum* half1, const mjtNum* pos2,
                            const mjtNum* mat2, const mjtNum* half2) {
  const Vec a[3] = {column(mat1, 0), column(mat1, 1), column(mat1, 2)};
  const Vec b[3] = {column(mat2, 0), column(mat2, 1), column(mat2, 2)};
  const Vec centres{pos1[0] - pos2[0], pos1[1] - pos2[1], pos1[2] - pos2[2]};
  BoxSeparation best;
  best.gap = -std::numeric_limits<double>::infinity();
  const auto score = [&](Vec axis) {
    const double norm = std::sqrt(dot(axis, axis));
    if (norm < 1e-9) return;  // parallel edges: their cross product is no axis
    for (double& x : axis) x /= norm;
    double reach = 0;
    for (int k = 0; k < 3; ++k) reach += boxAxisReach(mat1, half1, k, axis.data()) + boxAxisReach(mat2, half2, k, axis.data());
    const double along = dot(axis, centres);
    const double gap = std::abs(along) - reach;
    if (gap > best.gap) {
      best.gap = gap;
      if (along < 0)
        for (double& x : axis) x = -x;
      best.axis = axis;
    }
  };
  for (int k = 0; k < 3; ++k) score(a[k]), score(b[k]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) score(cross(a[i], b[j]));
  return best;
}

}  // namespace kdrrf
