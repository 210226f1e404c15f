// How far apart two oriented boxes are along the axis that separates them best: the separating
// axis test's 15 axes (each box's 3 face normals and the 9 cross products of their edges), each
// scored by the gap between the boxes' projections onto it. The best score is the true distance
// when a face meets a face (the common case of a finger beside a box) and a lower bound on it
// otherwise (edge to edge, corner to corner: at least 1/sqrt(3) of it); negative when the boxes
// overlap (then minus the smallest depth that would separate them along one of the axes).
#pragma once

#include <array>

#include <mujoco/mujoco.h>

namespace kdrrf {

struct BoxSeparation {
  double gap = 0;                  // m, the largest projection gap (negative: overlap)
  std::array<double, 3> axis{};    // unit, the axis it is found on, pointing from box 2 to box 1
};

// Boxes given as MuJoCo geoms are: centre, row-major rotation (columns are the box's axes), half sizes.
BoxSeparation boxSeparation(const mjtNum* pos1, const mjtNum* mat1, const mjtNum* half1, const mjtNum* pos2,
                            const mjtNum* mat2, const mjtNum* half2);

}  // namespace kdrrf
