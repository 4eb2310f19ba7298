#pragma once
// Which feet are on the ground, from the measured normal forces of the foot force/torque sensors: a
// Schmitt trigger per foot (contact above the `on` force, lost below the `off` force, nothing in
// between changes), so sensor noise near a threshold does not chatter. Thresholds are shares of the
// robot's weight, so one configuration serves robots of any mass. update() allocates nothing.
#include <array>

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::estimation {

/// TOML table [walking_controller.contact_detector].
struct ContactDetectorOptions {
  double on_weight_ratio = 0.15;   ///< contact made when Fz > this share of m g
  double off_weight_ratio = 0.05;  ///< contact lost when Fz < this share of m g (< on_weight_ratio)

  /// Reads and validates the table; unknown keys and off >= on are ConfigErrors.
  static ContactDetectorOptions fromConfig(const io::ConfigTable& table);
};

class ContactDetector {
 public:
  /// `weight_n`: the robot's weight m g [N] (the controller's model).
  ContactDetector(const ContactDetectorOptions& options, double weight_n);

  /// Both feet's states, e.g. both true when the robot starts standing; the switch count restarts.
  void reset(bool left, bool right);
  /// One cycle: the vertical forces [N] measured at the left and right sole (ground on foot, sole z).
  /// A non-finite force changes nothing.
  void update(double fz_left, double fz_right);

  bool inContact(int foot) const { return contact_[static_cast<std::size_t>(foot)]; }
  /// Touchdowns and lift-offs seen since reset, both feet.
  long switches() const { return switches_; }
  double onThresholdN() const { return on_n_; }
  double offThresholdN() const { return off_n_; }

 private:
  double on_n_, off_n_;
  std::array<bool, 2> contact_{true, true};
  long switches_ = 0;
};

}  // namespace telewalk::estimation
