// kdrrf view: the 3-D replay page of a run file, written as one HTML file and/or served locally.
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "kdrrf/cli/commands.h"
#include "kdrrf/cli/output_check.h"
#include "kdrrf/cli/page_server.h"
#include "kdrrf/model/atomic_file.h"
#include "kdrrf/viz/run_file.h"
#include "kdrrf/viz/viewer_page.h"

namespace kdrrf::cli {
namespace {

struct ViewOptions {
  std::string run;
  std::string output;
  bool serve = false;
  int port = 8765;
  viz::ViewerOptions page;
};

void view(const ViewOptions& o) {
  if (o.output.empty() && !o.serve) throw std::invalid_argument("view: give -o FILE, --serve, or both");
  if (!o.output.empty()) requireWritableFile("-o", o.output);
  const viz::RunFile run = viz::readRunFile(o.run);
  const std::string page = viz::viewerPage(run, o.page);
  if (!o.output.empty()) {
    writeFileAtomically(o.output, page);
    fmt::print("{}: replay page ({} frames, {} cycles, {:.0f} KB) written to {}\n", o.run, run.trajectory.size(),
               run.cycles.size(), page.size() / 1024.0, o.output);
  }
  if (o.serve) {
    servePage(page, o.port, [&](const std::string& url) {
      fmt::print("Serving the replay of {} at {} (Ctrl-C stops)\n", o.run, url);
      std::fflush(stdout);
    });
    fmt::print("Stopped.\n");
  }
}

}  // namespace

void registerViewCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "view", "Write a run's 3-D replay page (one HTML file that works offline) and/or serve it on 127.0.0.1");
  auto o = std::make_shared<ViewOptions>();
  cmd->add_option("RUN", o->run, "Run file (JSON, format kdrrf-run/1)")->required();
  cmd->add_option("-o,--output", o->output, "HTML file to write");
  CLI::Option* camera = cmd->add_flag(
      "--camera", o->page.camera,
      "Show the camera's view of each observation beside the replay (a run planned with --perception camera)");
  cmd->add_option("--camera-width", o->page.camera_width, "Width of each camera picture in the page (px)")
      ->check(CLI::Range(16, 4096))
      ->needs(camera)
      ->capture_default_str();
  CLI::Option* serve = cmd->add_flag("--serve", o->serve, "Serve the page on 127.0.0.1 until Ctrl-C");
  cmd->add_option("--port", o->port, "Port for --serve (0: any free port)")
      ->check(CLI::Range(0, 65535))
      ->needs(serve)
      ->capture_default_str();
  cmd->callback([o] { view(*o); });
}

}  // namespace kdrrf::cli
