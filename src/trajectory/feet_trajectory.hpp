#pragma once
/// @file feet_trajectory.hpp
/// Feet trajectories of a footstep plan: each swing interpolates x, y and yaw with a cubic of zero
/// velocity at lift-off and touch-down, and z with two cubics through the apex (zero vertical
/// velocity at lift-off, apex and touch-down). Evaluation is analytic at any time, so any control
/// period works, and allocation free.
#include "trajectory/footstep_plan.hpp"
#include "trajectory/support_polygon.hpp"

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::trajectory {

/// Desired state of one sole frame at one instant, in W.
struct FootState {
  PlanarPose pose;                                   ///< x, y, yaw of the sole frame
  double z = 0.0;                                    ///< m, sole height above the ground
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();     ///< m/s, linear velocity of the sole origin
  double yaw_rate = 0.0;                             ///< rad/s, angular velocity about W z
  bool in_contact = true;
};

class FeetTrajectory {
 public:
  /// Table [feet].
  struct Options {
    double swing_height = 0.02;      ///< m, apex height of a swing
    double swing_apex_ratio = 0.5;   ///< where in the swing the apex is, in (0, 1)
    /// The physical soles and the ZMP constraint boxes come from the robot description ([contact] of
    /// the robot TOML); these defaults (iCub 2.5) serve the robot-less unit tests.
    SoleBox sole;
    SoleBox zmp_box = SoleBox::mirrored({-0.02, 0.05, -0.045, 0.05});
    /// zmp_box_ratio: a robot whose TOML declares no ZMP box gets its sole rectangle scaled by this
    /// (x, y) about the rectangle's centre.
    Eigen::Vector2d zmp_box_ratio{0.35, 0.9};

    static Options fromConfig(const io::ConfigTable& table);
  };

  explicit FeetTrajectory(const Options& options) : options_(options) {}
  const Options& options() const { return options_; }

  /// Uses `plan` (kept by pointer: it must outlive this object's use and not be modified meanwhile).
  void setPlan(const FootstepPlan* plan) { plan_ = plan; }
  const FootstepPlan* plan() const { return plan_; }

  /// State of `foot` at time t. @pre setPlan() was called.
  FootState evaluate(Foot foot, double t) const;

 private:
  Options options_;
  const FootstepPlan* plan_ = nullptr;
};

}  // namespace telewalk::trajectory
