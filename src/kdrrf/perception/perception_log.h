// What the camera saw at each observation, and the run's perception figures (docs/run-format.md,
// "perception"): per object whether its tag was detected, where it was observed and where it truly
// was, whether the arm hid the tag, and what rendering and detecting cost.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "kdrrf/model/camera_spec.h"
#include "kdrrf/model/geometry.h"
#include "kdrrf/model/panda.h"

namespace kdrrf {

struct ObjectSighting {
  bool detected = false;  // its tag was found in this image
  bool stale = false;     // not detected: the pose is the last observed one, or the predicted one
  bool predicted = false; // stale, and the pose is the planner's prediction (camera+predict)
  bool occluded = false;  // a ray from the camera to the tag's centre or a corner meets the arm first
  Pose2 observed, truth;
  double margin = 0;      // libapriltag's decision margin (detected only)
};

struct PerceptionFrame {
  int cycle = -1;            // the planning cycle whose execution it follows; -1: the first observation
  double time = 0;           // s of executed time
  panda::Joints robot{};     // the arm as it was (for re-rendering)
  std::vector<ObjectSighting> objects;
  double render_ms = 0, detect_ms = 0;  // wall-clock cost (does not change any outcome)
};

// Figures over every object in every observation of a run.
struct PerceptionStats {
  int observations = 0, sightings = 0;  // images; object-images
  int detected = 0, occluded = 0, missed_occluded = 0;
  // Of detected objects: distance (mm) and |yaw difference| (deg) from the truth.
  double error_mm_median = 0, error_mm_p90 = 0, error_deg_median = 0, error_deg_p90 = 0;
  double observe_ms_median = 0, observe_ms_max = 0;  // render + detect
  double detectionRate() const { return sightings > 0 ? static_cast<double>(detected) / sightings : 0; }
  double occlusionRate() const { return sightings > 0 ? static_cast<double>(occluded) / sightings : 0; }
};

// A run's perception by camera: the camera, the objects' sizes in the executor's world (as its
// perturbation drew them, so that a picture renders exactly what the camera saw), every frame.
struct PerceptionRun {
  std::string mode = "camera";  // the --perception name (execution/simulated_run.h)
  CameraSpec camera;
  std::vector<std::array<double, 3>> object_sizes;
  std::vector<PerceptionFrame> frames;
};

PerceptionStats summarize(const std::vector<PerceptionFrame>& frames);

// The object's planar pose error: distance (m) and wrapped yaw difference (rad, >= 0).
double positionError(const ObjectSighting& s);
double yawError(const ObjectSighting& s);

}  // namespace kdrrf
