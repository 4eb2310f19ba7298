// build/bin/telewalk: the project's command-line tool. Each command family lives in its own file.
#include <fmt/format.h>

#include <cstring>
#include <exception>

#include "apps/cli_errors.hpp"
#include "apps/commands.hpp"
#include "runtime/deploy_bundle.hpp"

int main(int argc, char** argv) {
  CLI::App app{"telewalk: teleoperation of a walking humanoid robot"};
  app.set_version_flag("--version", "telewalk " + telewalk::runtime::telewalkVersion());
  app.require_subcommand(1);
  // Errors as JSON too when the output is: decided before parsing, so that a parse error is one as well.
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--json") == 0) telewalk::apps::setJsonErrors(true);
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
    // --help and --version are "parse errors" of exit code 0: printed as CLI11 prints them.
    if (e.get_exit_code() == 0 || !telewalk::apps::jsonErrors()) {
      const int code = app.exit(e);
      return code == 0 ? 0 : 2;  // usage errors are bad input
    }
    telewalk::apps::reportError("", e.what());
    return 2;
  } catch (const std::exception& e) {
    telewalk::apps::reportError("", std::string("error: ") + e.what());
    return 1;
  }
  return exit_code;
}
