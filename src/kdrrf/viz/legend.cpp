#include "kdrrf/viz/legend.h"

#include <algorithm>

#include "kdrrf/viz/palette.h"

namespace kdrrf::viz {
namespace {

// Sizes at unit 1 (px).
constexpr double kFontSize = 15;
constexpr double kRowHeight = 28;
constexpr double kSwatchWidth = 30;
constexpr double kSwatchHeight = 16;
constexpr double kLabelGap = 8;
constexpr double kEntryGap = 26;

Font labelFont(double unit) { return {kFontSize * unit, false}; }

}  // namespace

Legend::Legend(std::vector<LegendEntry> entries, double width_px, double unit)
    : entries_(std::move(entries)), unit_(unit) {
  // Greedy rows: an entry that does not fit on the current row starts the next one.
  double x = 0;
  int row = 0;
  for (const LegendEntry& e : entries_) {
    const double w = swatchWidth(e) + kLabelGap * unit_ + measureText(e.label, labelFont(unit_));
    if (x > 0 && x + w > width_px) x = 0, ++row;
    placements_.push_back({x, row});
    x += w + kEntryGap * unit_;
  }
  rows_ = entries_.empty() ? 0 : row + 1;
}

double Legend::height() const { return rows_ * kRowHeight * unit_; }

double Legend::swatchWidth(const LegendEntry& e) const {
  return e.swatch == LegendEntry::Swatch::ScaleBar ? e.size_px : kSwatchWidth * unit_;
}

void Legend::draw(Canvas& canvas, const Eigen::Vector2d& top_left) const {
  const double u = unit_;
  for (size_t i = 0; i < entries_.size(); ++i) {
    const LegendEntry& e = entries_[i];
    const double x = top_left.x() + placements_[i].x;
    const double mid = top_left.y() + (placements_[i].row + 0.5) * kRowHeight * u;  // the row's centre line
    const double w = swatchWidth(e);
    switch (e.swatch) {
      case LegendEntry::Swatch::Box:
        canvas.rectPx({x + 0.1 * w, mid - 0.5 * kSwatchHeight * u, 0.8 * w, kSwatchHeight * u}, e.fill, e.stroke);
        break;
      case LegendEntry::Swatch::Line:
        if (e.stroke) canvas.polylinePx({{x, mid}, {x + w, mid}}, *e.stroke);
        break;
      case LegendEntry::Swatch::Disc:
        canvas.circlePx({x + 0.5 * w, mid}, e.size_px, e.fill, e.stroke);
        break;
      case LegendEntry::Swatch::ScaleBar: {
        // A bar with end ticks, like a map's.
        const Stroke bar{palette::kText, 2.5 * u, {}};
        const Stroke tick{palette::kText, 1.5 * u, {}};
        canvas.polylinePx({{x, mid}, {x + w, mid}}, bar);
        canvas.polylinePx({{x, mid - 6 * u}, {x, mid + 6 * u}}, tick);
        canvas.polylinePx({{x + w, mid - 6 * u}, {x + w, mid + 6 * u}}, tick);
        break;
      }
    }
    canvas.text({x + w + kLabelGap * u, mid + 0.36 * kFontSize * u}, e.label, labelFont(u), palette::kText);
  }
}

}  // namespace kdrrf::viz
