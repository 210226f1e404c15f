#include "kdrrf/viz/canvas.h"

#include <cairo-svg.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace kdrrf::viz {
namespace {

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;

void check(cairo_status_t status, const char* what) {
  if (status != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(std::string(what) + ": cairo: " + cairo_status_to_string(status));
}

// cairo's stream writers append to a std::string.
cairo_status_t appendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

WorldToPixel::WorldToPixel(const Eigen::Vector2d& world_min, const Eigen::Vector2d& world_max,
                           const PixelRect& target) {
  const Eigen::Vector2d extent = (world_max - world_min).cwiseMax(1e-9);
  scale_ = std::min(target.w / extent.x(), target.h / extent.y());
  // Centre the box in the target; the top of the box (world_max.y) maps to the smaller pixel y.
  const double left = target.x + 0.5 * (target.w - scale_ * extent.x());
  const double top = target.y + 0.5 * (target.h - scale_ * extent.y());
  origin_ = {left - scale_ * world_min.x(), top + scale_ * world_max.y()};
}

Canvas::Canvas(cairo_surface_t* surface) : cr_(cairo_create(surface)) {
  check(cairo_status(cr_), "cannot draw");
  cairo_set_line_join(cr_, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr_, CAIRO_LINE_CAP_ROUND);
}

Canvas::~Canvas() { cairo_destroy(cr_); }

void Canvas::scale(double factor) { cairo_scale(cr_, factor, factor); }

void Canvas::pathPx(const std::vector<Eigen::Vector2d>& points, bool closed) {
  cairo_new_path(cr_);
  for (const Eigen::Vector2d& p : points) cairo_line_to(cr_, p.x(), p.y());
  if (closed && !points.empty()) cairo_close_path(cr_);
}

void Canvas::paint(const std::optional<Rgba>& fill, const std::optional<Stroke>& stroke) {
  if (fill) {
    cairo_set_source_rgba(cr_, fill->r, fill->g, fill->b, fill->a);
    cairo_fill_preserve(cr_);
  }
  if (stroke) {
    cairo_set_source_rgba(cr_, stroke->color.r, stroke->color.g, stroke->color.b, stroke->color.a);
    cairo_set_line_width(cr_, stroke->width);
    cairo_set_dash(cr_, stroke->dash.data(), static_cast<int>(stroke->dash.size()), 0);
    cairo_stroke_preserve(cr_);
  }
  cairo_new_path(cr_);
}

void Canvas::polygon(const std::vector<Eigen::Vector2d>& points, const std::optional<Rgba>& fill,
                     const std::optional<Stroke>& stroke) {
  std::vector<Eigen::Vector2d> px;
  px.reserve(points.size());
  for (const Eigen::Vector2d& p : points) px.push_back(view_(p));
  polygonPx(px, fill, stroke);
}

void Canvas::polyline(const std::vector<Eigen::Vector2d>& points, const Stroke& stroke) {
  std::vector<Eigen::Vector2d> px;
  px.reserve(points.size());
  for (const Eigen::Vector2d& p : points) px.push_back(view_(p));
  polylinePx(px, stroke);
}

void Canvas::circle(const Eigen::Vector2d& centre, double radius_m, const std::optional<Rgba>& fill,
                    const std::optional<Stroke>& stroke) {
  circlePx(view_(centre), radius_m * view_.pixelsPerMetre(), fill, stroke);
}

void Canvas::dot(const Eigen::Vector2d& centre, double radius_px, const std::optional<Rgba>& fill,
                 const std::optional<Stroke>& stroke) {
  circlePx(view_(centre), radius_px, fill, stroke);
}

void Canvas::fillAll(const Rgba& color) {
  cairo_set_source_rgba(cr_, color.r, color.g, color.b, color.a);
  cairo_paint(cr_);
}

void Canvas::imageRgb(int width, int height, const std::uint8_t* rgb) {
  const int stride = cairo_format_stride_for_width(CAIRO_FORMAT_RGB24, width);
  SurfacePtr image(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height), cairo_surface_destroy);
  check(cairo_surface_status(image.get()), "cannot create an image surface");
  cairo_surface_flush(image.get());
  unsigned char* data = cairo_image_surface_get_data(image.get());
  // cairo's RGB24 is a native-endian 32-bit word 0x00RRGGBB per pixel.
  for (int y = 0; y < height; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<size_t>(y) * stride);
    const std::uint8_t* src = rgb + static_cast<size_t>(y) * width * 3;
    for (int x = 0; x < width; ++x)
      row[x] = (std::uint32_t{src[3 * x]} << 16) | (std::uint32_t{src[3 * x + 1]} << 8) | src[3 * x + 2];
  }
  cairo_surface_mark_dirty(image.get());
  cairo_set_source_surface(cr_, image.get(), 0, 0);
  cairo_paint(cr_);
}

void Canvas::rectPx(const PixelRect& r, const std::optional<Rgba>& fill, const std::optional<Stroke>& stroke) {
  cairo_new_path(cr_);
  cairo_rectangle(cr_, r.x, r.y, r.w, r.h);
  paint(fill, stroke);
}

void Canvas::polygonPx(const std::vector<Eigen::Vector2d>& points, const std::optional<Rgba>& fill,
                       const std::optional<Stroke>& stroke) {
  if (points.empty()) return;
  pathPx(points, true);
  paint(fill, stroke);
}

void Canvas::polylinePx(const std::vector<Eigen::Vector2d>& points, const Stroke& stroke) {
  if (points.size() < 2) return;
  pathPx(points, false);
  paint(std::nullopt, stroke);
}

void Canvas::circlePx(const Eigen::Vector2d& centre, double radius_px, const std::optional<Rgba>& fill,
                      const std::optional<Stroke>& stroke) {
  cairo_new_path(cr_);
  cairo_arc(cr_, centre.x(), centre.y(), radius_px, 0, 2 * M_PI);
  cairo_close_path(cr_);
  paint(fill, stroke);
}

void Canvas::setFont(const Font& font) {
  cairo_select_font_face(cr_, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         font.bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr_, font.size);
}

double Canvas::textWidth(const std::string& utf8, const Font& font) {
  setFont(font);
  cairo_text_extents_t e;
  cairo_text_extents(cr_, utf8.c_str(), &e);
  return e.x_advance;
}

void Canvas::text(const Eigen::Vector2d& anchor, const std::string& utf8, const Font& font, const Rgba& color,
                  Align align) {
  const double w = textWidth(utf8, font);
  const double x = align == Align::Left ? anchor.x() : align == Align::Centre ? anchor.x() - 0.5 * w : anchor.x() - w;
  cairo_set_source_rgba(cr_, color.r, color.g, color.b, color.a);
  cairo_move_to(cr_, x, anchor.y());
  cairo_show_text(cr_, utf8.c_str());
  cairo_new_path(cr_);
}

void Canvas::clip(const PixelRect& r) {
  cairo_reset_clip(cr_);
  cairo_new_path(cr_);
  cairo_rectangle(cr_, r.x, r.y, r.w, r.h);
  cairo_clip(cr_);
}

void Canvas::resetClip() { cairo_reset_clip(cr_); }

std::string renderSvg(int width, int height, const std::function<void(Canvas&)>& draw) {
  std::string out;
  SurfacePtr surface(cairo_svg_surface_create_for_stream(appendToString, &out, width, height),
                     cairo_surface_destroy);
  check(cairo_surface_status(surface.get()), "cannot create an SVG picture");
  // Pixels, so that the SVG opens at the PNG's size.
  cairo_svg_surface_set_document_unit(surface.get(), CAIRO_SVG_UNIT_PX);
  {
    Canvas canvas(surface.get());
    draw(canvas);
  }
  cairo_surface_finish(surface.get());
  check(cairo_surface_status(surface.get()), "cannot write an SVG picture");
  return out;
}

std::string renderPng(int width, int height, const std::function<void(Canvas&)>& draw) {
  SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height), cairo_surface_destroy);
  check(cairo_surface_status(surface.get()), "cannot create a PNG picture");
  {
    Canvas canvas(surface.get());
    draw(canvas);
  }
  cairo_surface_flush(surface.get());
  std::string out;
  check(cairo_surface_write_to_png_stream(surface.get(), appendToString, &out), "cannot encode a PNG picture");
  return out;
}

double measureText(const std::string& utf8, const Font& font) {
  SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1), cairo_surface_destroy);
  Canvas canvas(surface.get());
  return canvas.textWidth(utf8, font);
}

}  // namespace kdrrf::viz
