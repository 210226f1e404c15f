// Perception by camera (--perception camera): the executor's world rendered from the scene's
// camera (perception/tagged_world.h, camera_renderer.h), every AprilTag detected and its pose
// estimated (tag_detector.h), and from it each object's planar pose [x, y, yaw] in the world:
//  - yaw: the tag's x axis is the object's, so yaw is the angle of the tag's x axis projected on
//    the table (no symmetry is folded: the tag fixes the object's frame, as exact poses do);
//  - position: the tag's estimated centre, moved along its viewing ray onto the plane of the
//    tag's face (the object's known height). A monocular tag pose is weakest along the ray, and
//    objects rest on the table, so the height is known; the tag's pixels fix the direction.
// An object whose tag is not detected keeps its last observed pose and is marked stale; before
// any detection that is its pose in the planner's scene. Given an expected state (the planner's
// prediction, camera+predict), a missed object takes its pose from that instead. The rendering is Mesa's software
// rasterizer and the detector runs on one thread, so the same state gives the same observation.
#pragma once

#include <memory>
#include <optional>

#include "kdrrf/perception/camera_renderer.h"
#include "kdrrf/perception/perception_log.h"
#include "kdrrf/perception/tag_detector.h"
#include "kdrrf/perception/tagged_world.h"

namespace kdrrf {

class CameraPerception {
 public:
  // See TaggedWorld for the two scenes. Throws PerceptionError when no headless GL is available.
  CameraPerception(const Scene& executor_scene, const Scene& nominal);

  // Observes the true state q: the arm's joints as they are (proprioception), the objects as the
  // camera finds them. `frame` receives what was seen (for the run file). An object whose tag is
  // missed is where `expected` has it, if given, else where it was last observed.
  State observe(const State& truth, PerceptionFrame* frame = nullptr, const State* expected = nullptr);

  // The camera's image of a state, and the tags found in it (for pictures and tests).
  Image render(const State& truth);
  std::vector<TagDetection> detect(const Image& rgb) const;
  // Object i's world pose from its tag's detection.
  Pose2 objectPose(int i, const TagDetection& tag) const;

  const TaggedWorld& world() const { return world_; }
  const PinholeIntrinsics& intrinsics() const { return intrinsics_; }

 private:
  bool tagHidden(int i, const Pose2& truth) const;

  TaggedWorld world_;
  CameraRenderer renderer_;
  TagDetector detector_;
  PinholeIntrinsics intrinsics_;
  std::vector<Pose2> last_;  // last observed pose of each object
};

}  // namespace kdrrf
