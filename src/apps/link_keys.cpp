#include "apps/link_keys.hpp"

#include <stdexcept>

#include "io/curve_auth.hpp"

namespace telewalk::apps {

void addConnectionKeyOptions(CLI::App& command, runtime::RobotConnection& connection) {
  command.add_option("--connect-server-key", connection.server_key,
                     "The robot server's CURVE public key (Z85, printed by `plant --serve --key-file`): encrypt the "
                     "robot protocol");
  command.add_option("--connect-key-file", connection.key_file,
                     "This controller's CURVE key pair (`telewalk keygen --client`), whose public key the robot "
                     "server lists in its --authorized-keys");
}

void checkConnectionKeys(const runtime::RobotConnection& connection) {
  if ((!connection.server_key.empty() || !connection.key_file.empty()) && !connection.remote())
    throw std::invalid_argument("--connect-server-key and --connect-key-file secure --connect ADDRESS: give it too");
  if (!connection.key_file.empty() && connection.server_key.empty())
    throw std::invalid_argument("--connect-key-file needs --connect-server-key (the robot's public key)");
  if (!connection.server_key.empty())
    if (const std::string why = io::CurveKeys::keyProblem(connection.server_key); !why.empty())
      throw std::invalid_argument("--connect-server-key: " + why);
  if (!connection.key_file.empty()) {
    try {
      (void)io::CurveKeys::load(connection.key_file);
    } catch (const std::runtime_error& e) {
      throw std::invalid_argument(std::string("--connect-key-file: ") + e.what());
    }
  }
}

}  // namespace telewalk::apps
