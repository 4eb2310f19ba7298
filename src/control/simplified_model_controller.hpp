#pragma once
/// @file simplified_model_controller.hpp
/// The simplified-model layer (paper section 2, layer 2) as one block: the DCM feedback selected
/// by `dcm_controller.type` ("instantaneous" = DcmController, "mpc" = DcmMpc) followed by the
/// ZMP-CoM controller, producing WholeBodyReference, the one struct the whole-body QP consumes.
///
/// Per cycle (allocation free):
///   plan.advance(t); plan.evaluate(t) -> references;
///   xi = x + x_d / omega (measured) -> DCM controller -> r_zmp_ref;
///   measured ZMP (low-passed, [zmp_com_controller] measured_zmp_cutoff_hz) and r_zmp_ref ->
///   ZMP-CoM controller -> x_d*; x* integrates x_d* (starting at the measured CoM at reset()).
/// Fixed after construction (Options); per-tick state is the integral, the MPC warm start and x*.
#include "control/dcm_controller.hpp"
#include "control/dcm_mpc.hpp"
#include "control/dcm_tracking_controller.hpp"
#include "control/zmp_com_controller.hpp"
#include "control/zmp_stats.hpp"
#include "trajectory/walking_trajectory.hpp"

#include <Eigen/Geometry>

#include <memory>

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::control {

/// Desired motion of one sole frame for the whole-body QP, in W.
struct SoleReference {
  Eigen::Isometry3d X_WSole = Eigen::Isometry3d::Identity();  ///< pose of l_sole / r_sole in W
  Eigen::Matrix<double, 6, 1> V_WSole = Eigen::Matrix<double, 6, 1>::Zero();  ///< (linear m/s; angular rad/s), in W
  bool in_contact = true;  ///< planned contact: the QP keeps this foot still when true
};

/// Everything the whole-body QP needs at one control cycle. Units SI, frame W (z up).
struct WholeBodyReference {
  double t_s = 0.0;
  Eigen::Vector3d com_position_W = Eigen::Vector3d::Zero();  ///< m: x* (integral of x_d*), z = com height
  Eigen::Vector3d com_velocity_W = Eigen::Vector3d::Zero();  ///< m/s: x_d* from the ZMP-CoM controller, z = 0
  Eigen::Vector2d zmp_W = Eigen::Vector2d::Zero();           ///< m: desired ZMP (DCM controller output)
  Eigen::Vector2d dcm_reference_W = Eigen::Vector2d::Zero(); ///< m: planned DCM (for logging)
  Eigen::Vector2d dcm_measured_W = Eigen::Vector2d::Zero();  ///< m: measured DCM used this cycle
  SoleReference left;
  SoleReference right;
  bool zmp_saturated = false;  ///< the instantaneous law hit the support polygon
  bool solver_ok = true;       ///< MPC solved (false: fell back to the saturated instantaneous law)
};

/// Measured planar state of the robot at one cycle (from the robot's estimator / kinematics).
struct SimplifiedModelMeasurement {
  Eigen::Vector2d com_W = Eigen::Vector2d::Zero();           ///< m
  Eigen::Vector2d com_velocity_W = Eigen::Vector2d::Zero();  ///< m/s
  Eigen::Vector2d zmp_W = Eigen::Vector2d::Zero();           ///< m (from the F/T sensors)
};

/// Fills the feet and timing fields of `out` from the trajectory references (no control involved).
void fillFeet(const trajectory::WalkingReference& ref, WholeBodyReference& out);

/// The options of both layers from one file (config/walking_layers.toml): the trajectory tables
/// ([walking], [planner], [feet], [dcm]) and the control tables ([dcm_controller],
/// [zmp_com_controller], [dcm_mpc]). @throws io::ConfigError naming the key.
/// With `robot`, its geometry (CoM height, soles, ZMP boxes) replaces the robot-less defaults.
struct WalkingLayersOptions;
WalkingLayersOptions loadWalkingLayers(const io::ConfigTable& root,
                                       const trajectory::RobotWalkingGeometry* robot = nullptr);

class SimplifiedModelController {
 public:
  enum class Type { Instantaneous, Mpc };

  /// Tables [dcm_controller] (type and the DcmController keys), [zmp_com_controller], [dcm_mpc];
  /// control_period_s and omega come from the trajectory options ([walking], [dcm]).
  struct Options {
    Type type = Type::Instantaneous;
    DcmController::Options dcm;
    ZmpComController::Options zmp_com;
    DcmMpc::Options mpc;

    /// @throws io::ConfigError naming the key (gain conditions need `omega`).
    static Options fromConfig(const io::ConfigTable& root, double omega);
  };

  /// @param trajectory_options the options of the WalkingTrajectory it will be used with (period, omega).
  SimplifiedModelController(const Options& options, const trajectory::WalkingTrajectory::Options& trajectory_options);

  /// Starts from the measured state: clears the integral, the MPC warm start, x* = measured CoM.
  void reset(const SimplifiedModelMeasurement& measured);

  /// One control cycle at t_s. `plan` must have been advance()d to t_s. Allocation free.
  const WholeBodyReference& update(double t_s, const trajectory::WalkingTrajectory& plan,
                                   const SimplifiedModelMeasurement& measured);

  const WholeBodyReference& output() const { return output_; }
  const trajectory::WalkingReference& reference() const { return reference_; }
  /// The measured ZMP after the low-pass filter, as used by the ZMP-CoM controller last cycle.
  const Eigen::Vector2d& filteredZmp() const { return zmp_filtered_; }
  DcmTrackingController& dcmController() { return *dcm_; }
  /// The DCM MPC when it is the DCM controller, else null.
  const DcmMpc* mpc() const {
    return options_.type == Type::Mpc ? static_cast<const DcmMpc*>(dcm_.get()) : nullptr;
  }
  DcmMpc* mpc() { return options_.type == Type::Mpc ? static_cast<DcmMpc*>(dcm_.get()) : nullptr; }
  const DcmTrackingController& dcmController() const { return *dcm_; }
  const ZmpComController& zmpComController() const { return zmp_com_; }
  const ZmpStats& zmpStats() const { return zmp_stats_; }
  double omega() const { return omega_; }

 private:
  Options options_;
  double dt_, omega_;
  std::unique_ptr<DcmTrackingController> dcm_;
  ZmpComController zmp_com_;
  Eigen::Vector2d com_star_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d zmp_filtered_ = Eigen::Vector2d::Zero();
  double zmp_alpha_ = 1.0;  // filter gain per cycle (1: no filter)
  trajectory::WalkingReference reference_;
  WholeBodyReference output_;
  ZmpStats zmp_stats_;
  trajectory::SupportPolygon zmp_polygon_;  // the ZMP-box polygon at t, for zmp_stats_
  bool has_last_zmp_ = false;               // false after reset(): no step to the previous cycle
};

struct WalkingLayersOptions {
  trajectory::WalkingTrajectory::Options trajectory;
  SimplifiedModelController::Options control;
};

}  // namespace telewalk::control
