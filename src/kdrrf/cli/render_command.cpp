// kdrrf render: top-down pictures (SVG and PNG) of a run file.
#include <memory>
#include <string>

#include <fmt/format.h>

#include "kdrrf/cli/commands.h"
#include "kdrrf/cli/output_check.h"
#include "kdrrf/viz/render_run.h"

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
  render->callback([file, output, options] {
    requireWritableFolder("-o", *output);
    viz::renderRun(*file, *output, *options);
    fmt::print("{}: pictures written to {}\n", *file, *output);
  });
}

}  // namespace kdrrf::cli
