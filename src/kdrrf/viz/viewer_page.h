// The replay page of a run: one self-contained HTML file that plays the run in 3-D (three.js,
// inlined, so it works offline and from file://). The page's script reads a compact description
// of the run that this module writes into the page ("kdrrf-viewer/1", docs/viewer.md): the static
// scene, the arm's kinematic tree and geoms taken from the compiled MuJoCo model (the script does
// the forward kinematics of each frame), the frames with the heuristic to show at each, and the
// cycles' forests when the run recorded them.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kdrrf/viz/run_file.h"

namespace kdrrf::viz {

// The heuristic shown at each frame of the trajectory. A cycle's frames show the heuristic of the
// state it planned from (the cycle's heuristic_start) while it executes, and the heuristic of the
// state observed afterwards (its heuristic_observed) from its last frame on, so the value changes
// once per cycle, when that cycle's execution ends. Frames of a cycle the file does not list show
// the run's heuristic_start. NaN where the file holds null.
std::vector<double> frameHeuristics(const RunFile& run);

struct ViewerOptions {
  // The camera's view of each observation of a run perceived by camera (--perception camera), as
  // `kdrrf render --camera-cycle` draws it (detections outlined, missed tags marked stale), shown
  // beside the 3-D view. Re-rendered from the run file: it needs headless GL and about 0.2 s per
  // observation.
  bool camera = false;
  int camera_width = 480;  // px of each embedded picture (scaled down from the camera's own)
};

// The description of the run the page's script reads (format "kdrrf-viewer/1"). With
// options.camera, "camera" holds the pictures; otherwise it is null. Throws RunFileError when the
// camera is asked for a run that was not perceived by camera.
nlohmann::json viewerData(const RunFile& run, const ViewerOptions& options = {});

// The whole page: the data and the script inlined.
std::string viewerPage(const RunFile& run, const ViewerOptions& options = {});

}  // namespace kdrrf::viz
