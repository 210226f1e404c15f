// The camera's view of one observation of a run perceived by camera (kdrrf render --camera-cycle):
// the image re-rendered from the run file's recorded true state (the same software rasterizer
// gives the same pixels), the tags detected in it outlined with their ids, and every object the
// observation had no detection for marked where it truly was, as stale.
#pragma once

#include <string>

#include "kdrrf/viz/run_file.h"

namespace kdrrf::viz {

struct CameraPictureResult {
  int detected = 0;           // tags found in the re-rendered image
  int recorded_detected = 0;  // objects the run file says were detected
  bool same_detections = false;  // the same objects as the run file's
};

struct CameraPicture {
  std::string png;        // the PNG file's bytes
  int width = 0, height = 0;  // px, after scaling
  CameraPictureResult result;
};

// The picture of the observation that followed `cycle` (-1: the first), rendered at the camera's
// resolution and scaled by `scale` (in (0, 1]; detection always runs on the full image). Throws
// RunFileError for a run without a perception block or without that cycle, PerceptionError when
// no headless GL is available.
CameraPicture renderCameraPicture(const RunFile& run, int cycle, double scale = 1.0);

// renderCameraPicture at full size, written to `png_path` atomically.
CameraPictureResult writeCameraPicture(const RunFile& run, int cycle, const std::string& png_path);

}  // namespace kdrrf::viz
