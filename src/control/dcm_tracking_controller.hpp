#pragma once
/// @file dcm_tracking_controller.hpp
/// The one interface behind which the DCM feedback laws sit (TOML `dcm_controller.type`):
/// DcmController ("instantaneous", the paper's law) and DcmMpc ("mpc"). Each cycle they turn the
/// measured DCM and the walking references into the desired ZMP. Planar quantities are (x, y) in W.
#include "trajectory/walking_trajectory.hpp"

#include <Eigen/Core>

#include <string_view>

namespace telewalk::control {

/// Inputs of one control cycle.
struct DcmControlInput {
  double t_s = 0.0;                                   ///< s, time of this cycle
  Eigen::Vector2d dcm_W = Eigen::Vector2d::Zero();    ///< m, measured DCM x + x_d / omega
  /// References, contacts and their preview. Must outlive the call; advance() already called for t_s.
  const trajectory::WalkingTrajectory* plan = nullptr;
};

/// Outputs of one control cycle.
struct DcmControlOutput {
  Eigen::Vector2d zmp_W = Eigen::Vector2d::Zero();        ///< m, desired ZMP (what goes downstream)
  Eigen::Vector2d zmp_demanded_W = Eigen::Vector2d::Zero();  ///< m, the law before saturation (== zmp_W for the MPC)
  bool saturated = false;          ///< the instantaneous law was projected onto the support polygon
  bool solver_ok = true;           ///< MPC: the QP was solved (else the saturated instantaneous law was used)
  int iterations = 0;              ///< MPC: QP iterations
  double solve_time_s = 0.0;       ///< MPC: QP wall time
};

class DcmTrackingController {
 public:
  virtual ~DcmTrackingController() = default;
  /// "instantaneous" or "mpc".
  virtual std::string_view name() const = 0;
  /// Clears the internal state (integral, warm start); `zmp_W` is the ZMP the robot has now.
  virtual void reset(const Eigen::Vector2d& zmp_W) = 0;
  /// One control cycle. Allocation free. @pre input.plan != nullptr.
  virtual const DcmControlOutput& update(const DcmControlInput& input) = 0;
  const DcmControlOutput& output() const { return output_; }

 protected:
  DcmControlOutput output_;
};

}  // namespace telewalk::control
