#include "kdrrf/perception/camera_perception.h"

#include <chrono>
#include <cmath>

namespace kdrrf {
namespace {

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

CameraPerception::CameraPerception(const Scene& executor_scene, const Scene& nominal)
    : world_(executor_scene, nominal),
      renderer_(world_.model(), world_.cameraId(), world_.camera().width, world_.camera().height) {
  const CameraSpec& c = world_.camera();
  intrinsics_ = {c.focalPx(), c.focalPx(), c.cx(), c.cy()};
  for (const ObjectSpec& o : nominal.objects) last_.push_back(o.pose);
}

Image CameraPerception::render(const State& truth) {
  world_.load(truth);
  return renderer_.render(world_.data());
}

std::vector<TagDetection> CameraPerception::detect(const Image& rgb) const {
  const int n = world_.numObjects();
  return detector_.detect(toGrey(rgb), intrinsics_, [&](int id) { return id >= 0 && id < n ? world_.tagEdge(id) : 0.0; });
}

Pose2 CameraPerception::objectPose(int i, const TagDetection& tag) const {
  const Eigen::Matrix3d& r = world_.opticalToWorld();
  const Eigen::Vector3d& c = world_.cameraPosition();
  const Eigen::Vector3d centre = c + r * tag.translation;
  const Eigen::Vector3d x_axis = r * tag.rotation.col(0);
  // Along the viewing ray onto the plane of the tag's face.
  const double s = (world_.tagHeight(i) - c.z()) / (centre.z() - c.z());
  const Eigen::Vector3d on_face = c + s * (centre - c);
  return {on_face.x(), on_face.y(), std::atan2(x_axis.y(), x_axis.x())};
}

// The tag's centre and corners, where the object truly is.
bool CameraPerception::tagHidden(int i, const Pose2& truth) const {
  const double h = world_.tagHeight(i), e = world_.tagEdge(i) / 2;
  const double cs = std::cos(truth.yaw), sn = std::sin(truth.yaw);
  for (const auto& [u, v] : {std::pair{0.0, 0.0}, {e, e}, {-e, e}, {-e, -e}, {e, -e}})
    if (world_.armBlocks({truth.x + cs * u - sn * v, truth.y + sn * u + cs * v, h})) return true;
  return false;
}

State CameraPerception::observe(const State& truth, PerceptionFrame* frame, const State* expected) {
  const auto start = std::chrono::steady_clock::now();
  const Image image = render(truth);
  const double render_ms = msSince(start);
  const auto detect_start = std::chrono::steady_clock::now();
  const std::vector<TagDetection> tags = detect(image);
  const double detect_ms = msSince(detect_start);

  const int n = world_.numObjects();
  std::vector<ObjectSighting> seen(static_cast<size_t>(n));
  std::vector<double> margin(static_cast<size_t>(n), -1);
  State q = truth;
  for (const TagDetection& t : tags) {
    // A code seen twice (a false decode elsewhere): the more confident one counts.
    if (t.decision_margin <= margin[t.id]) continue;
    margin[t.id] = t.decision_margin;
    seen[t.id].detected = true;
    seen[t.id].margin = t.decision_margin;
    seen[t.id].observed = objectPose(t.id, t);
  }
  for (int i = 0; i < n; ++i) {
    ObjectSighting& s = seen[i];
    s.truth = truth.object(i);
    if (s.detected) {
      last_[i] = s.observed;
    } else if (expected) {
      last_[i] = expected->object(i);
      s.predicted = true;
    }
    s.stale = !s.detected;
    s.observed = last_[i];
    s.occluded = tagHidden(i, s.truth);
    q.setObject(i, s.observed);
  }
  if (frame) {
    frame->robot = truth.robot();
    frame->objects = std::move(seen);
    frame->render_ms = render_ms;
    frame->detect_ms = detect_ms;
  }
  return q;
}

}  // namespace kdrrf
