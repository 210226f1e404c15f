#include "kdrrf/model/camera_spec.h"

#include <cmath>

#include <Eigen/Geometry>

#include "kdrrf/model/geometry.h"
#include "kdrrf/model/scene.h"

namespace kdrrf {

double CameraSpec::focalPx() const { return (height / 2.0) / std::tan(fovy_deg * kPi / 360.0); }

double fovyFromFocal(double fy_px, int height) { return 2.0 * std::atan((height / 2.0) / fy_px) * 180.0 / kPi; }

CameraSpec defaultCamera(const TableSpec& table) {
  CameraSpec c;
  c.position = {table.center_x + table.size_x / 2 + 0.35, table.center_y, 1.0};
  c.look_at = {table.center_x, table.center_y, 0.0};
  return c;
}

std::array<double, 6> cameraXyAxes(const CameraSpec& camera) {
  const Eigen::Vector3d p(camera.position[0], camera.position[1], camera.position[2]);
  const Eigen::Vector3d t(camera.look_at[0], camera.look_at[1], camera.look_at[2]);
  const Eigen::Vector3d forward = (t - p).normalized();
  Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ());
  // Straight down (or up): any right is as good; this one puts world +x at the image's top.
  if (right.norm() < 1e-9) right = -Eigen::Vector3d::UnitY();
  right.normalize();
  const Eigen::Vector3d up = (-forward).cross(right);
  return {right.x(), right.y(), right.z(), up.x(), up.y(), up.z()};
}

}  // namespace kdrrf
