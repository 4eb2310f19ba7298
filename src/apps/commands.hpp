#pragma once
// Each command family adds its subcommands to the CLI; the callbacks store the process exit code
// (0 success, 1 runtime failure, 2 bad input: a malformed file, an unknown name, a wrong value).
#include <CLI/CLI.hpp>

namespace telewalk::apps {

void addModelCommands(CLI::App& app, int& exit_code);
void addQpCommands(CLI::App& app, int& exit_code);
void addWalkCommands(CLI::App& app, int& exit_code);
void addBenchCommands(CLI::App& app, int& exit_code);
void addDeployCommands(CLI::App& app, int& exit_code);
void addTeleopCommands(CLI::App& app, int& exit_code);
void addPlotCommands(CLI::App& app, int& exit_code);
void addViewCommands(CLI::App& app, int& exit_code);
void addPlantCommands(CLI::App& app, int& exit_code);
void addCampaignCommands(CLI::App& app, int& exit_code);

}  // namespace telewalk::apps
