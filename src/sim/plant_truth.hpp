#pragma once
// Ground-truth bookkeeping that both engines do the same way, so that their summaries compare: the slip
// of the loaded feet (FootSlip) and the support phase that triggers a phase-bound push.
#include <Eigen/Core>

#include "model/robot_description.hpp"
#include "sim/plant_profile.hpp"
#include "sim/simulated_robot.hpp"

namespace telewalk::sim {

/// A foot carries load (slip tracking, double support) from this share of the weight on.
constexpr double kLoadedWeightShare = 0.15;

/// FootSlip, updated once per control cycle from the soles' origins and the true normal forces.
class FootSlipTracker {
 public:
  void reset() {
    slip_ = FootSlip{};
    loaded_[0] = loaded_[1] = false;
  }
  /// `sole_xy_W`: each sole origin's horizontal position [m] in W; `normal_force_n`: each foot's true
  /// vertical ground force [N]; `weight_n`: the robot's weight [N]. A cycle counts when the foot was
  /// loaded at both its ends.
  void update(const Eigen::Vector2d sole_xy_W[2], const double normal_force_n[2], double weight_n) {
    for (int f = 0; f < 2; ++f) {
      const bool loaded_now = normal_force_n[f] >= kLoadedWeightShare * weight_n;
      if (loaded_now && loaded_[f]) {
        slip_.path_m[f] += (sole_xy_W[f] - sole_xy_[f]).norm();
        slip_.net_W[f] += sole_xy_W[f] - sole_xy_[f];
      }
      loaded_[f] = loaded_now;
      sole_xy_[f] = sole_xy_W[f];
    }
  }
  const FootSlip& slip() const { return slip_; }

 private:
  FootSlip slip_;
  Eigen::Vector2d sole_xy_[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};  // at the last cycle
  bool loaded_[2] = {false, false};                                                  // at the last cycle
};

/// Whether `phase` holds for the feet's true normal forces left / right [N] (PushOptions' definition:
/// single when one foot carries no load at all, double when each carries kLoadedWeightShare of the weight).
inline bool supportPhaseHolds(PushOptions::Phase phase, double left_n, double right_n, double weight_n) {
  if (phase == PushOptions::Phase::Single) return (left_n <= 0) != (right_n <= 0);
  if (phase == PushOptions::Phase::Double)
    return left_n >= kLoadedWeightShare * weight_n && right_n >= kLoadedWeightShare * weight_n;
  return true;
}

/// The robot model's body a push acts on: its `body` link's, the floating base (0) when unnamed. Throws
/// io::ConfigError at the push's body key when the link is not the robot's.
int pushBody(const PushOptions& push, const model::RobotDescription& robot);

}  // namespace telewalk::sim
