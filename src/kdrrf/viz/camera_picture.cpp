#include "kdrrf/viz/camera_picture.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "kdrrf/model/atomic_file.h"
#include "kdrrf/perception/camera_perception.h"
#include "kdrrf/viz/canvas.h"

namespace kdrrf::viz {
namespace {

const RunObservation& findObservation(const RunFile& run, int cycle) {
  if (!run.perception)
    throw RunFileError(run.source + ": no 'perception' block: the run was not perceived by camera (--perception camera)");
  for (const RunObservation& o : run.perception->observations)
    if (o.cycle == cycle) return o;
  throw RunFileError(fmt::format("{}: no camera observation after cycle {} (the run has {} observations)", run.source,
                                 cycle, run.perception->observations.size()));
}

// A world point in the image (px), through the camera's pinhole.
Eigen::Vector2d project(const TaggedWorld& w, const PinholeIntrinsics& k, const Eigen::Vector3d& p) {
  const Eigen::Vector3d c = w.opticalToWorld().transpose() * (p - w.cameraPosition());
  return {k.fx * c.x() / c.z() + k.cx, k.fy * c.y() / c.z() + k.cy};
}

}  // namespace

CameraPicture renderCameraPicture(const RunFile& run, int cycle, double scale) {
  if (!(scale > 0 && scale <= 1)) throw std::invalid_argument(fmt::format("camera picture scale {} is not in (0, 1]", scale));
  const RunObservation& obs = findObservation(run, cycle);
  // The planner's scene with the run's camera, and the executor's with its objects' sizes.
  Scene nominal = run.scene;
  nominal.camera = run.perception->camera;
  Scene world_scene = nominal;
  for (size_t i = 0; i < world_scene.objects.size(); ++i) {
    const auto& s = run.perception->object_sizes[i];
    world_scene.objects[i].size_x = s[0], world_scene.objects[i].size_y = s[1], world_scene.objects[i].size_z = s[2];
  }
  const int n = static_cast<int>(nominal.objects.size());
  State truth(n);
  truth.setRobot(obs.robot);
  for (int i = 0; i < n; ++i) truth.setObject(i, obs.truth[i]);

  CameraPerception camera(world_scene, nominal);
  const Image image = camera.render(truth);
  const std::vector<TagDetection> tags = camera.detect(image);
  CameraPicture picture;
  CameraPictureResult& result = picture.result;
  result.detected = static_cast<int>(tags.size());
  std::vector<bool> seen(static_cast<size_t>(n), false);
  for (const TagDetection& t : tags) seen[t.id] = true;
  for (bool d : obs.detected) result.recorded_detected += d ? 1 : 0;
  result.same_detections = seen == obs.detected;

  const TaggedWorld& w = camera.world();
  const PinholeIntrinsics& k = camera.intrinsics();
  const Font font{std::max(11.0, image.height / 48.0), true};
  const auto draw = [&](Canvas& canvas) {
    canvas.scale(scale);
    canvas.imageRgb(image.width, image.height, image.pixels.data());
    for (const TagDetection& t : tags) {
      const std::vector<Eigen::Vector2d> quad(std::begin(t.corners), std::end(t.corners));
      canvas.polygonPx(quad, std::nullopt, Stroke{Rgba::hex(0x22dd44), 2, {}});
      canvas.text(t.centre + Eigen::Vector2d(0, -font.size), fmt::format("{}", nominal.objects[t.id].id), font,
                  Rgba::hex(0x22dd44), Align::Centre);
    }
    // Objects without a detection: their tag's outline where the object truly was.
    for (int i = 0; i < n; ++i) {
      if (seen[i]) continue;
      const Pose2 p = obs.truth[i];
      const double e = w.tagEdge(i) / 2, h = w.tagHeight(i), cs = std::cos(p.yaw), sn = std::sin(p.yaw);
      std::vector<Eigen::Vector2d> quad;
      for (const auto& [u, v] : {std::pair{e, e}, {-e, e}, {-e, -e}, {e, -e}})
        quad.push_back(project(w, k, {p.x + cs * u - sn * v, p.y + sn * u + cs * v, h}));
      canvas.polygonPx(quad, std::nullopt, Stroke{Rgba::hex(0xee3333), 2, {5, 3}});
      canvas.text(project(w, k, {p.x, p.y, h}) + Eigen::Vector2d(0, font.size * 1.6),
                  fmt::format("{} stale", nominal.objects[i].id), font, Rgba::hex(0xee3333), Align::Centre);
    }
    const std::string caption = fmt::format("camera after cycle {}  t = {:.2f} s  detected {} of {}", cycle, obs.time,
                                            result.detected, n);
    canvas.rectPx({0, 0, canvas.textWidth(caption, font) + 16, font.size * 1.8}, Rgba::hex(0x000000, 0.6), std::nullopt);
    canvas.text({8, font.size * 1.3}, caption, font, Rgba::hex(0xffffff));
  };
  picture.width = std::max(1, static_cast<int>(std::lround(image.width * scale)));
  picture.height = std::max(1, static_cast<int>(std::lround(image.height * scale)));
  picture.png = renderPng(picture.width, picture.height, draw);
  return picture;
}

CameraPictureResult writeCameraPicture(const RunFile& run, int cycle, const std::string& png_path) {
  CameraPicture picture = renderCameraPicture(run, cycle);
  writeFileAtomically(png_path, picture.png);
  return picture.result;
}

}  // namespace kdrrf::viz
