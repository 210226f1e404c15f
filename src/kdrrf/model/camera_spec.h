// The perception camera of a scene (the scene file's optional `camera:` block, docs/scene-format.md):
// a fixed pinhole camera looking at the table, as the paper's robot tracked AprilTags with
// (Sec. VI-B). MuJoCo 2.2.2 cameras have square pixels and the principal point at the image centre,
// so the intrinsics are one vertical field of view and the image size.
#pragma once

#include <array>
#include <string>

namespace kdrrf {

struct TableSpec;

struct CameraSpec {
  std::array<double, 3> position{};  // m, world frame
  std::array<double, 3> look_at{};   // m, the point on the optical axis
  double fovy_deg = 43.1;            // vertical field of view (a RealSense D435 colour stream, 1280 x 720)
  int width = 1280, height = 720;    // px
  bool operator==(const CameraSpec&) const = default;

  // Focal length in pixels (fx = fy) and principal point.
  double focalPx() const;
  double cx() const { return width / 2.0; }
  double cy() const { return height / 2.0; }
};

// The fovy of a focal length of `fy` px on an image `height` px tall.
double fovyFromFocal(double fy_px, int height);

// The camera a scene without a `camera:` block gets: 1 m above the table top, 0.35 m beyond the
// table's far edge (seen from the robot), looking at the table's centre, with the intrinsics above.
CameraSpec defaultCamera(const TableSpec& table);

// The camera's axes as MJCF's xyaxes (x right, y up in the image; it looks along -z): six numbers.
// For a camera looking straight down, image up is world +x.
std::array<double, 6> cameraXyAxes(const CameraSpec& camera);

// Image size limits (px): large enough for any RealSense mode, small enough for the offscreen buffer.
inline constexpr int kMinCameraPixels = 16, kMaxCameraPixels = 4096;

}  // namespace kdrrf
