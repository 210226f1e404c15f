// The AprilTag printed on each object (family tag36h11, id = the object's index): libapriltag's
// own image of the code, with its one-cell white quiet zone, scaled up by whole pixels.
#pragma once

#include "kdrrf/perception/image.h"

namespace kdrrf {

// tag36h11 has 587 codes; a scene has at most kMaxObjects (64) objects.
inline constexpr int kTagFamilyCodes = 587;
// Cells across the image (black border included, quiet zone included) and across the black border.
inline constexpr int kTagTotalCells = 10, kTagBorderCells = 8;

// Tag `id` as an RGB image of kTagTotalCells * pixels_per_cell px square. Throws
// std::invalid_argument for an id outside the family.
Image tagImage(int id, int pixels_per_cell);

// The edge (m) of the black square of a tag whose image covers a square of `square` m.
inline double tagCodeEdge(double square) { return square * kTagBorderCells / kTagTotalCells; }

}  // namespace kdrrf
