// Pictures of a run: reads a run file ("kdrrf-run/1") and writes its top-down pictures, each as
// SVG (for papers) and PNG (for a quick look), drawn by the same code (viz/top_view.h).
#pragma once

#include <string>

namespace kdrrf::viz {

struct RenderOptions {
  bool cycles = false;   // also cycle_<k>.svg/.png for every cycle with a forest snapshot
  int width_px = 1200;   // picture width; the height follows from the table's shape
};

// Writes start.svg/.png and final.svg/.png (and the cycle pictures) into out_dir, creating it
// when missing; every file is written atomically. Throws RunFileError for a missing or malformed
// run file, FileWriteError or std::runtime_error when a file cannot be written.
void renderRun(const std::string& run_json_path, const std::string& out_dir, const RenderOptions& options);

}  // namespace kdrrf::viz
