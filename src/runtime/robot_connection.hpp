#pragma once
// Where the controller's robot is: in this process (the Simbody plant) or across the robot protocol.
#include <string>

namespace telewalk::runtime {

/// Where the robot is. An empty address: the in-process Simbody plant.
struct RobotConnection {
  std::string address;             ///< tcp://host:port of a robot server (`telewalk plant --serve`)
  /// No new measurement for this long after asking: the robot is lost and the controller holds (no
  /// step, no new references). With the wait for the next cycle, a loss is seen within 0.09 s at 100 Hz.
  double loss_timeout_s = 0.08;
  double connect_timeout_s = 10;   ///< the first measurement may take this long
  double give_up_s = 1.0;          ///< a loss this long ends the run
  /// The robot's CURVE public key (Z85, `plant --serve --key-file`'s printed key): the link is
  /// encrypted. Empty: plain TCP.
  std::string server_key;
  /// This controller's CURVE key pair file (`telewalk keygen`), listed in the robot's
  /// --authorized-keys; empty with server_key: a fresh pair (a robot without authorized keys).
  std::string key_file;
  bool remote() const { return !address.empty(); }
};

}  // namespace telewalk::runtime
