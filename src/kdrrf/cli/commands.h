// Each CLI subcommand family registers itself on the app; main.cpp only calls these.
// A command's callback throws on error; main prints "kdrrf: error: ..." and exits with 1.
#pragma once

#include <CLI/CLI.hpp>

namespace kdrrf::cli {

void registerDemoCommand(CLI::App& app);
void registerSceneCommands(CLI::App& app);
void registerPlanCommand(CLI::App& app);
void registerRenderCommand(CLI::App& app);
void registerViewCommand(CLI::App& app);
void registerBenchCommands(CLI::App& app);
void registerTrajectoryCommand(CLI::App& app);

}  // namespace kdrrf::cli
