// A picture's legend: one swatch and label per thing drawn (and a scale bar), laid out left to
// right in rows that fit the picture's width. Sizes scale with `unit` (1 for a 1000 px picture).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kdrrf/viz/canvas.h"

namespace kdrrf::viz {

struct LegendEntry {
  enum class Swatch {
    Box,       // a filled, outlined rectangle (objects, regions)
    Line,      // a stroked line (paths, edges)
    Disc,      // a dot of radius size_px (nodes, markers)
    ScaleBar,  // a bar size_px long: the length in the label at the picture's scale
  };
  Swatch swatch = Swatch::Box;
  std::optional<Rgba> fill;
  std::optional<Stroke> stroke;
  double size_px = 0;
  std::string label;
};

class Legend {
 public:
  Legend(std::vector<LegendEntry> entries, double width_px, double unit);

  double height() const;
  void draw(Canvas& canvas, const Eigen::Vector2d& top_left) const;

 private:
  struct Placement {
    double x = 0;  // from the legend's left edge
    int row = 0;
  };
  double swatchWidth(const LegendEntry& e) const;

  std::vector<LegendEntry> entries_;
  std::vector<Placement> placements_;
  double unit_;
  int rows_ = 0;
};

}  // namespace kdrrf::viz
