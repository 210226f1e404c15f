// AprilTag detection (libapriltag, family tag36h11) and each tag's pose from its corners
// (estimate_tag_pose with the tag's size and the camera's pinhole intrinsics).
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "kdrrf/perception/image.h"

struct apriltag_detector;
struct apriltag_family;

namespace kdrrf {

struct PinholeIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // px
};

struct TagDetection {
  int id = -1;
  double decision_margin = 0;     // libapriltag's confidence in the decoded bits
  Eigen::Vector2d centre;         // px, image coordinates (x right, y down)
  Eigen::Vector2d corners[4];     // px, libapriltag's order
  // The tag's frame in the camera's optical frame (x right, y down, z forward): x along the tag
  // image's columns, y along its rows, z into the tag; origin at the tag's centre.
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;    // m
  double pose_error = 0;          // estimate_tag_pose's object-space error
};

class TagDetector {
 public:
  // Single-threaded, full resolution (quad_decimate 1): the camera's tags are small, and a thread
  // per detector keeps the result independent of the machine's cores.
  TagDetector();
  ~TagDetector();
  TagDetector(const TagDetector&) = delete;
  TagDetector& operator=(const TagDetector&) = delete;

  // Every tag36h11 code in the grey image whose `tag_edge(id)` (the black square's edge, m) is
  // positive, with its pose; codes of other ids are skipped. Sorted by id.
  std::vector<TagDetection> detect(const Image& grey, const PinholeIntrinsics& k,
                                   const std::function<double(int)>& tag_edge) const;

 private:
  apriltag_family* family_;
  apriltag_detector* detector_;
};

}  // namespace kdrrf
