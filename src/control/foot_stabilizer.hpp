#pragma once
// Foot-level stabilisation between the simplified-model layer and the whole-body QP. The QP holds the
// feet on their references as hard equalities and the joint servos are stiff, so a foot that lands
// early (a step up) or late (a step down) would otherwise be pushed into, or held above, the ground.
// Each cycle this block corrects the planned sole poses from the foot force/torque sensors:
//
// - Wrench distribution: the desired ZMP split between the feet in double support, by its position
//   between the feet's nominal CoPs (alpha in [0, 1], the right foot's share of the vertical force),
//   and the desired CoP of each loaded foot inside its ZMP box.
// - Ankle admittance (damping control): roll and pitch of each loaded foot in planned contact move
//   with the error between measured and desired ankle torque (the CoP error times the measured normal
//   force): d theta / dt = A (tau_measured - tau_desired) - theta / T, so the foot yields where the
//   ground pushes harder than planned and the CoP moves towards the desired one.
// - Foot force difference control (double support): the height difference of the feet follows the
//   error of the vertical force difference, d(z_l - z_r)/dt = K ((f_l - f_r) - (f_l* - f_r*)), half to
//   each foot; the common height returns to the plan with time constant T_z.
// - Landing: a swing foot blends its height offset into the stance foot's while it descends (it lands
//   at the stance foot's level, the plan's flat ground); force before the planned touchdown (the
//   contact detector's sensor contact while the plan swings and descends: early touchdown) stops its
//   descent where it touched; no force at the planned touchdown (late touchdown) keeps lowering it, at
//   a set speed and by a bounded depth, until the sensors see contact.
//
// Corrections are a height (W z) and a roll / pitch in the sole frame: X* = X_plan * [Rx(roll) Ry(pitch);
// z], and their rates are added to the feet's feed-forward velocities. update() allocates nothing.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "io/robot_interface.hpp"
#include "trajectory/support_polygon.hpp"

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::control {

/// TOML table [walking_controller.foot_stabilizer]. Gains are per share of the robot's weight m g, so
/// that one table serves robots of other masses (whose servo gains scale with the mass); the defaults
/// are the values tuned on the iCub here (config/walk*.toml carry them).
struct FootStabilizerOptions {
  bool enabled = true;  ///< false: the planned sole poses go to the QP unchanged
  // Ankle admittance: tilt rate = gain * (Fz / m g) * CoP error, i.e. A = gain / (m g) rad / (N m s).
  double ankle_roll_gain = 3.2;          ///< rad / (m s), roll rate per m of CoP error in y at full weight
  double ankle_pitch_gain = 6.5;         ///< rad / (m s), pitch rate per m of CoP error in x at full weight
  double ankle_time_constant_s = 0.5;    ///< the tilt returns to the plan with this time constant
  double max_tilt_rad = 5.0 * M_PI / 180;       ///< |roll|, |pitch| bound (TOML max_tilt_deg)
  double max_tilt_rate_rad_s = 30.0 * M_PI / 180; ///< bound of the tilt rate (TOML max_tilt_rate_deg_s)
  // Foot force difference control (double support): height difference rate = gain * error / (m g).
  double force_difference_gain = 0.065;  ///< m / s per weight of force-difference error
  double height_time_constant_s = 1.0;   ///< the feet's common height offset returns to the plan
  double max_height_offset_m = 0.03;     ///< |height offset| bound of each foot
  double max_height_rate_mps = 0.1;      ///< bound of the height offset's rate
  // Landing.
  bool landing_compliance = true;        ///< early / late touchdown handling and the swing blend
  double late_touchdown_speed_mps = 0.05;    ///< lowering speed of a foot without force at its planned touchdown
  double late_touchdown_max_depth_m = 0.025; ///< lowering bound below its planned touchdown height
  /// Normal force [N] above which a foot's CoP is measured and its ankle admittance acts (absent from
  /// the table: [walking_controller] contact_force_threshold_n).
  double min_force_n = 20.0;

  /// Reads and validates the table; unknown keys and out-of-range values are ConfigErrors.
  static FootStabilizerOptions fromConfig(const io::ConfigTable& table);
};

/// One foot's planned reference as the stabilizer takes and returns it (W; velocity linear; angular).
struct SoleTarget {
  Eigen::Isometry3d X_WSole = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 1> V_WSole = Eigen::Matrix<double, 6, 1>::Zero();
  bool in_contact = true;  ///< the plan's contact
};

/// What one cycle's update reads.
struct FootStabilizerInput {
  const io::Wrench* wrench[2] = {nullptr, nullptr};  ///< measured, ground on foot, sole frame (left, right)
  SoleTarget planned[2];                             ///< the plan's sole references
  bool sensed_contact[2] = {true, true};             ///< the contact detector's (hysteresis on Fz)
  Eigen::Vector2d zmp_desired_W = Eigen::Vector2d::Zero();  ///< the DCM controller's ZMP
};

/// One foot's stabilizer state after an update (telemetry).
struct FootStabilizerFootState {
  Eigen::Vector2d cop_desired_S = Eigen::Vector2d::Zero();   ///< m, desired CoP in the sole frame
  Eigen::Vector2d cop_measured_S = Eigen::Vector2d::Zero();  ///< m, from the F/T sensor (0 when unloaded)
  double fz_desired_n = 0, fz_measured_n = 0;               ///< N, desired share and measured normal force
  bool loaded = false;         ///< measured Fz above min_force_n
  bool regulated = false;      ///< planned contact and loaded: the ankle admittance acted this cycle
  double height_offset_m = 0;  ///< correction added to the planned sole height (W z)
  Eigen::Vector2d tilt_rad = Eigen::Vector2d::Zero();  ///< roll, pitch correction in the sole frame
  bool awaiting_touchdown = false;  ///< planned contact reached, no sensor contact yet (late touchdown)
  bool early_touchdown = false;     ///< sensor contact during the planned descent of this swing
};

class FootStabilizer {
 public:
  /// @param zmp_box the ZMP box of each foot in its sole frame (the desired CoPs stay inside).
  /// @param weight_n the robot's weight m g [N] (the controller's model), the gains' unit.
  FootStabilizer(const FootStabilizerOptions& options, const trajectory::SoleBox& zmp_box, double weight_n);

  /// Zero corrections, no touchdown pending, counters restart.
  void reset();
  /// One cycle: the corrected sole references (`out`, left and right) from the measurement. With the
  /// stabilizer disabled `out` is the plan. Allocation free.
  void update(const FootStabilizerInput& in, double dt_s, SoleTarget out[2]);

  const FootStabilizerFootState& foot(int f) const { return state_[f]; }
  /// The right foot's desired share of the vertical force this cycle (0: all on the left).
  double alpha() const { return alpha_; }
  long earlyTouchdowns() const { return early_count_; }
  long lateTouchdowns() const { return late_count_; }
  const FootStabilizerOptions& options() const { return options_; }

 private:
  FootStabilizerOptions options_;
  trajectory::SoleBox box_;
  double inv_weight_;  // 1 / (m g)
  FootStabilizerFootState state_[2];
  double alpha_ = 0.5;
  bool was_contact_[2] = {true, true};   // the plan's contact last cycle
  double swing_peak_m_[2] = {0, 0};      // highest planned height of the current swing
  double swing_progress_[2] = {0, 0};    // share of the descent done (0 at the peak, 1 at touchdown)
  double touchdown_height_m_[2] = {0, 0};  // offset at the planned touchdown (late-touchdown bound)
  long early_count_ = 0, late_count_ = 0;
};

}  // namespace telewalk::control
