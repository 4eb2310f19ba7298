// build/bin/telewalk: the project's command-line tool. Each command family lives in its own file.
#include <fmt/format.h>

#include <exception>

#include "apps/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"telewalk: teleoperation of a walking humanoid robot"};
  app.require_subcommand(1);
  int exit_code = 0;
  telewalk::apps::addModelCommands(app, exit_code);
  telewalk::apps::addQpCommands(app, exit_code);
  telewalk::apps::addWalkCommands(app, exit_code);
  telewalk::apps::addBenchCommands(app, exit_code);
  telewalk::apps::addDeployCommands(app, exit_code);
  telewalk::apps::addTeleopCommands(app, exit_code);
  telewalk::apps::addPlotCommands(app, exit_code);
  telewalk::apps::addViewCommands(app, exit_code);
  telewalk::apps::addPlantCommands(app, exit_code);
  telewalk::apps::addCampaignCommands(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;  // usage errors are bad input
  } catch (const std::exception& e) {
    fmt::print(stderr, "telewalk: error: {}\n", e.what());
    return 1;
  }
  return exit_code;
}
