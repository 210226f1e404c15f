// A thin drawing layer over cairo for top-down pictures: colours, strokes, the world-to-pixel map
// (metres on the table plane, x right, y up) and a handful of primitives in world metres or in
// pixels. One drawing function renders to SVG and to PNG (renderSvg / renderPng), so that the two
// files of a picture always show the same thing.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <cairo.h>
#include <Eigen/Core>

namespace kdrrf::viz {

struct Rgba {
  double r = 0, g = 0, b = 0, a = 1;  // each in [0, 1]

  // From 0xRRGGBB.
  static constexpr Rgba hex(std::uint32_t rgb, double alpha = 1) {
    return {((rgb >> 16) & 0xff) / 255.0, ((rgb >> 8) & 0xff) / 255.0, (rgb & 0xff) / 255.0, alpha};
  }
  constexpr Rgba withAlpha(double alpha) const { return {r, g, b, alpha}; }
  // Mixed with white (t = 0: unchanged, 1: white) or black: lighter fills and darker outlines.
  constexpr Rgba lighter(double t) const { return {r + (1 - r) * t, g + (1 - g) * t, b + (1 - b) * t, a}; }
  constexpr Rgba darker(double t) const { return {r * (1 - t), g * (1 - t), b * (1 - t), a}; }
};

struct Stroke {
  Rgba color;
  double width = 1;           // px
  std::vector<double> dash;   // on, off, ... lengths in px; empty: solid
};

// A rectangle in pixels, y down as on screen.
struct PixelRect {
  double x = 0, y = 0, w = 0, h = 0;
};

// World metres on the table plane to pixels: x to the right, y up, one scale for both axes.
class WorldToPixel {
 public:
  WorldToPixel() = default;
  // The box [world_min, world_max] fitted into `target` with its aspect ratio kept, centred.
  WorldToPixel(const Eigen::Vector2d& world_min, const Eigen::Vector2d& world_max, const PixelRect& target);

  Eigen::Vector2d operator()(const Eigen::Vector2d& world) const {
    return {origin_.x() + scale_ * world.x(), origin_.y() - scale_ * world.y()};
  }
  double pixelsPerMetre() const { return scale_; }

 private:
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();  // pixel of the world origin
  double scale_ = 1;
};

enum class Align { Left, Centre, Right };

struct Font {
  double size = 12;  // px
  bool bold = false;
};

// Draws on a cairo surface it does not own. Fills are drawn before strokes; nullopt skips either.
class Canvas {
 public:
  explicit Canvas(cairo_surface_t* surface);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  void setView(const WorldToPixel& view) { view_ = view; }
  const WorldToPixel& view() const { return view_; }

  // Shapes in world metres.
  void polygon(const std::vector<Eigen::Vector2d>& points, const std::optional<Rgba>& fill,
               const std::optional<Stroke>& stroke);
  void polyline(const std::vector<Eigen::Vector2d>& points, const Stroke& stroke);
  void circle(const Eigen::Vector2d& centre, double radius_m, const std::optional<Rgba>& fill,
              const std::optional<Stroke>& stroke);
  // A marker of fixed pixel radius at a world point.
  void dot(const Eigen::Vector2d& centre, double radius_px, const std::optional<Rgba>& fill,
           const std::optional<Stroke>& stroke);

  // Shapes in pixels.
  void fillAll(const Rgba& color);
  // An RGB raster (rows from the top, 3 bytes a pixel) painted with its top-left corner at (0, 0).
  void imageRgb(int width, int height, const std::uint8_t* rgb);
  void rectPx(const PixelRect& r, const std::optional<Rgba>& fill, const std::optional<Stroke>& stroke);
  void polygonPx(const std::vector<Eigen::Vector2d>& points, const std::optional<Rgba>& fill,
                 const std::optional<Stroke>& stroke);
  void polylinePx(const std::vector<Eigen::Vector2d>& points, const Stroke& stroke);
  void circlePx(const Eigen::Vector2d& centre, double radius_px, const std::optional<Rgba>& fill,
                const std::optional<Stroke>& stroke);
  // Text whose baseline starts (Left), is centred (Centre) or ends (Right) at `anchor`.
  void text(const Eigen::Vector2d& anchor, const std::string& utf8, const Font& font, const Rgba& color,
            Align align = Align::Left);
  double textWidth(const std::string& utf8, const Font& font);

  // Scales everything drawn after it (pixel and world shapes, images, text) by `factor`: a picture
  // drawn at its full size into a smaller surface.
  void scale(double factor);

  // Restricts drawing to a pixel rectangle until resetClip().
  void clip(const PixelRect& r);
  void resetClip();

 private:
  void pathPx(const std::vector<Eigen::Vector2d>& points, bool closed);
  void paint(const std::optional<Rgba>& fill, const std::optional<Stroke>& stroke);
  void setFont(const Font& font);

  cairo_t* cr_;
  WorldToPixel view_;
};

// Draws with `draw` on a new surface of the size (px) and returns the file's bytes. Both throw
// std::runtime_error when cairo reports an error.
std::string renderSvg(int width, int height, const std::function<void(Canvas&)>& draw);
std::string renderPng(int width, int height, const std::function<void(Canvas&)>& draw);

// The width of a text in px, without a picture (for layout before drawing).
double measureText(const std::string& utf8, const Font& font);

}  // namespace kdrrf::viz
