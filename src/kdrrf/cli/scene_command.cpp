// kdrrf scene ...: check, export and generate scene files.
#include "kdrrf/cli/commands.h"

namespace kdrrf::cli {

void registerSceneCommands(CLI::App& app) {
  app.add_subcommand("scene", "Work with scene files (check, export, generate)")->require_subcommand(1);
}

}  // namespace kdrrf::cli
