// kdrrf command-line tool: every subcommand lives in its own file and registers itself here.
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "kdrrf/bench/version.h"
#include "kdrrf/cli/commands.h"
#include "kdrrf/model/mujoco_support.h"

int main(int argc, char** argv) {
  kdrrf::installMujocoHandlers();
  CLI::App app{"kdrrf: kinodynamic rapidly-exploring random forests for rearrangement planning"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("kdrrf ") + kdrrf::kVersion + " (" + kdrrf::bench::gitCommit() + ")");
  kdrrf::cli::registerDemoCommand(app);
  kdrrf::cli::registerSceneCommands(app);
  kdrrf::cli::registerPlanCommand(app);
  kdrrf::cli::registerRenderCommand(app);
  kdrrf::cli::registerViewCommand(app);
  kdrrf::cli::registerBenchCommands(app);
  kdrrf::cli::registerTrajectoryCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "kdrrf: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
