// Projections of an oriented box onto a direction, the one primitive of the separating axis test.
// Both the physics (box_contact_guard.cpp: which box-box contacts are real) and the transit
// planner's clearance (world/box_separation.cpp: how far a finger is from a box) project boxes this
// way.
#pragma once

#include <cmath>

#include <mujoco/mujoco.h>

namespace kdrrf {

// Box axis k's share of the box's half extent along the unit direction n: h_k |n . axis_k|.
// `mat` is the box's row-major rotation (column k is its axis k, as in mjData::geom_xmat), `half`
// its half sizes. Each caller sums the shares in its own order (the guard box by box, the
// separating axis test both boxes axis by axis), which fixes its rounding, and so its runs.
inline double boxAxisReach(const mjtNum* mat, const mjtNum* half, int k, const mjtNum* n) {
  return half[k] * std::abs(n[0] * mat[k] + n[1] * mat[3 + k] + n[2] * mat[6 + k]);
}

// Half the extent of a box along the unit direction n: sum_k h_k |n . axis_k|.
inline double boxHalfExtentAlong(const mjtNum* mat, const mjtNum* half, const mjtNum* n) {
  double e = 0;
  for (int k = 0; k < 3; ++k) e += boxAxisReach(mat, half, k, n);
  return e;
}

// How far two boxes' projections onto the unit direction n overlap (negative: the gap between
// them): no pair of their points is deeper than this along n.
inline double boxProjectionOverlap(const mjtNum* pos1, const mjtNum* mat1, const mjtNum* half1, const mjtNum* pos2,
                                   const mjtNum* mat2, const mjtNum* half2, const mjtNum* n) {
  const double centres =
      std::abs(n[0] * (pos2[0] - pos1[0]) + n[1] * (pos2[1] - pos1[1]) + n[2] * (pos2[2] - pos1[2]));
  return boxHalfExtentAlong(mat1, half1, n) + boxHalfExtentAlong(mat2, half2, n) - centres;
}

}  // namespace kdrrf
