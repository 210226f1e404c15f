#include "kdrrf/perception/tag_detector.h"

#include <algorithm>

#include "kdrrf/perception/apriltag_c.h"
#include "kdrrf/perception/headless_gl.h"

namespace kdrrf {

TagDetector::TagDetector() : family_(tag36h11_create()), detector_(apriltag_detector_create()) {
  if (!family_ || !detector_) throw PerceptionError("libapriltag: cannot create the tag36h11 detector");
  apriltag_detector_add_family(detector_, family_);
  detector_->quad_decimate = 1;
  detector_->quad_sigma = 0;
  detector_->nthreads = 1;
  detector_->refine_edges = 1;
  detector_->decode_sharpening = 0.25;
}

TagDetector::~TagDetector() {
  apriltag_detector_destroy(detector_);
  tag36h11_destroy(family_);
}

std::vector<TagDetection> TagDetector::detect(const Image& grey, const PinholeIntrinsics& k,
                                              const std::function<double(int)>& tag_edge) const {
  if (grey.channels != 1) throw PerceptionError("TagDetector: expected a grey image");
  // The detector reads the buffer only; image_u8_t's fields are const, hence the aggregate.
  image_u8_t view{grey.width, grey.height, grey.width, const_cast<std::uint8_t*>(grey.pixels.data())};
  zarray_t* found = apriltag_detector_detect(detector_, &view);
  std::vector<TagDetection> out;
  for (int n = 0; n < zarray_size(found); ++n) {
    apriltag_detection_t* det = nullptr;
    zarray_get(found, n, &det);
    const double edge = tag_edge(det->id);
    if (edge <= 0) continue;
    TagDetection t;
    t.id = det->id;
    t.decision_margin = det->decision_margin;
    t.centre = {det->c[0], det->c[1]};
    for (int c = 0; c < 4; ++c) t.corners[c] = {det->p[c][0], det->p[c][1]};
    apriltag_detection_info_t info{det, edge, k.fx, k.fy, k.cx, k.cy};
    apriltag_pose_t pose{nullptr, nullptr};
    t.pose_error = estimate_tag_pose(&info, &pose);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) t.rotation(r, c) = MATD_EL(pose.R, r, c);
      t.translation(r) = MATD_EL(pose.t, r, 0);
    }
    apriltag_c::destroyMatrix(pose.R);
    apriltag_c::destroyMatrix(pose.t);
    out.push_back(t);
  }
  apriltag_detections_destroy(found);
  std::sort(out.begin(), out.end(), [](const TagDetection& a, const TagDetection& b) { return a.id < b.id; });
  return out;
}

}  // namespace kdrrf
