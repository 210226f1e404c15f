// kdrrf render: top-down pictures (SVG and PNG) of a run file, and the camera's view of chosen cycles.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "kdrrf/cli/commands.h"
#include "kdrrf/cli/output_check.h"
#include "kdrrf/viz/camera_picture.h"
#include "kdrrf/viz/render_run.h"
#include "kdrrf/viz/run_file.h"

namespace kdrrf::cli {

void registerRenderCommand(CLI::App& app) {
  CLI::App* render =
      app.add_subcommand("render", "Draw pictures of a run: start, final and (with --cycles) each cycle's forest");
  auto file = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  auto options = std::make_shared<viz::RenderOptions>();
  render->add_option("RUN", *file, "Run file (JSON, format kdrrf-run/1)")->required();
  render->add_option("-o,--output", *output, "Folder for the pictures (created when missing)")->required();
  render->add_flag("--cycles", options->cycles, "Also draw cycle_<k> for every cycle with a forest snapshot");
  render->add_option("--width", options->width_px, "Picture width in pixels")
      ->check(CLI::Range(200, 10000))
      ->capture_default_str();
  auto camera_cycles = std::make_shared<std::vector<int>>();
  render->add_option("--camera-cycle", *camera_cycles,
                     "Also write camera_<k>.png: the camera's image after cycle k (-1: the first observation) with "
                     "the detected tags drawn, for a run made with --perception camera (repeatable)");
  render->callback([file, output, options, camera_cycles] {
    requireWritableFolder("-o", *output);
    viz::renderRun(*file, *output, *options);
    fmt::print("{}: pictures written to {}\n", *file, *output);
    if (camera_cycles->empty()) return;
    const viz::RunFile run = viz::readRunFile(*file);
    for (int k : *camera_cycles) {
      const std::string png = (std::filesystem::path(*output) / fmt::format("camera_{}.png", k)).string();
      const viz::CameraPictureResult r = viz::writeCameraPicture(run, k, png);
      fmt::print("{}: {} tags detected{}\n", png, r.detected,
                 r.same_detections ? "" : fmt::format(" (the run recorded {}: this machine renders differently)",
                                                      r.recorded_detected));
    }
  });
}

}  // namespace kdrrf::cli
