// telewalk deploy (see addDeployCommands)
#include "apps/commands.hpp"

namespace telewalk::apps {
void addDeployCommands(CLI::App&, int&) {}
}  // namespace telewalk::apps
