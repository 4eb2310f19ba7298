#pragma once
// The torque-level whole-body QP (the second whole-body layer, [whole_body] mode = "torque"), at the
// measured state (q, nu), over x = (nu_dot, f), nu_dot the generalised accelerations (mixed
// representation, nv = 6 + n) and f the ground forces at the four corners of each sole rectangle
// ([contact] of the robot TOML), 3 per corner in W, both feet always (24): fixed sizes, so nothing
// allocates when the support changes; a foot out of contact has its corner forces held at zero.
//
//   min  sum_tasks 1/2 |J_i nu_dot + J_i_dot nu - a*_i|^2_{W_i} + 1/2 w_f |f|^2 + eps/2 |nu_dot|^2
//   s.t. M_b nu_dot + h_b = J_c,b' f                        floating-base rows of the equations of motion (6)
//        J_F nu_dot + J_F_dot nu = a*_F   per stance foot    a* = -K_c v_F (the foot stays put); a swing
//                                                           foot's rows are free and its trajectory
//                                                           (acceleration + PD) a heavy task instead
//        per corner, along the sole's axes t1, t2, n:       |f.t1|, |f.t2| <= mu/sqrt(2) f.n (the pyramid
//                                                           inscribed in the friction cone, 4 rows)
//                                                           rho f_min <= f.n <= rho f_max (1 row)
//        -tau_max <= M_j nu_dot + h_j - J_c,j' f <= tau_max  joint torque limits (n rows)
//        s_ddot bounds that keep s within its range and s_dot within its limits over limit_horizon_s
//
// Forces at the corners rather than a 6-D wrench: non-negative corner normal forces put the CoP inside
// the sole rectangle with no further row, and the pyramid is linear (TSID's 6-D contact does the same).
// rho in [0, 1] ramps the normal-force bounds over `contact_ramp_s` after a touchdown (0 -> 1) and before
// a lift-off is complete (1 -> 0), so the force a foot carries never jumps and the QP stays feasible.
// The joint torques are recovered from the joint rows: tau = M_j nu_dot + h_j - J_c,j' f.
//
// Tasks (same references as the velocity layer, WholeBodyQpReferences): CoM (the LIP's acceleration
// omega^2 (c - zmp*) plus PD on the CoM reference), torso and head orientation, hand poses, posture;
// the stance feet are hard (rows above), the swing foot a heavy task. Gains are second-order:
// a* = a_ff + Kp e + Kd e_dot.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>

#include "control/whole_body_qp.hpp"
#include "model/dynamics.hpp"
#include "model/kinematics.hpp"
#include "model/robot_description.hpp"
#include "solvers/qp_solver.hpp"

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::control {

/// TOML table [whole_body_torque]. Gains [1/s^2] and [1/s]; weights dimensionless on accelerations.
struct TorqueQpParams {
  double com_kp = 30.0, com_kd = 11.0;
  double foot_kp = 300.0, foot_kd = 35.0;  ///< swing foot (position and orientation)
  double contact_kd = 30.0;                ///< stance foot: a* = -contact_kd v_F
  double hand_kp = 60.0, hand_kd = 15.0;
  double torso_kp = 60.0, torso_kd = 15.0;
  double neck_kp = 60.0, neck_kd = 15.0;
  double posture_kp = 20.0, posture_kd = 9.0;
  double com_weight = 10.0;
  double torso_weight = 1.0, neck_weight = 0.2;
  Vector6d hand_weight = (Vector6d() << 1, 1, 1, 0.1, 0.1, 0.1).finished();
  /// Posture weight of a joint whose robot-TOML group sets none (groups' posture_weight scale it).
  double posture_weight = 0.05;
  /// On |f|^2 [(m/s^2)^2 / N^2]: spreads the load over the corners. It trades against the tasks: the
  /// robot would sag at about force_weight f m / com_weight to spend less force (1e-5: 1e-3 m/s^2).
  double force_weight = 1e-7;
  double regularization = 1e-6;         ///< eps on nu_dot
  double min_normal_force_n = 2.0;      ///< per foot in contact (shared by its 4 corners)
  double max_normal_force_ratio = 3.0;  ///< per corner, times the robot's weight
  double contact_ramp_s = 0.05;         ///< the normal-force bounds' ramp at touchdown and lift-off
  double torque_limit_scale = 0.95;     ///< share of the joint effort limits the QP may use
  double velocity_limit_scale = 0.9;    ///< share of the velocity limits
  double limit_margin_rad = 0.01;       ///< keep this far inside the position limits
  double limit_horizon_s = 0.05;        ///< the joint limits hold over this horizon (at least one period)
  double swing_foot_weight = 100.0;     ///< the swing foot's task (the stance feet are hard rows)
  /// The robot TOML's motor model in the dynamics: reflected inertia on the joint diagonal of M, joint
  /// friction (viscous + Coulomb) in h. Off: the rigid-body model alone.
  bool motor_compensation = true;
  /// Joint impedance sent with the torques, around the integrated QP accelerations: stiffness
  /// joint_stiffness_scale * m g h_com [N m/rad] (derived from the robot) and damping
  /// joint_damping_s * stiffness. It holds the robot when a cycle is late or a command lost.
  double joint_stiffness_scale = 0.1;
  double joint_damping_s = 0.05;

  static TorqueQpParams fromConfig(const io::ConfigTable& table);
};

/// How the forces and torques of the last solve stand against their limits (for summaries).
struct TorqueQpStatistics {
  double max_torque_ratio = 0;      ///< max_j |tau_j| / tau_max_j
  double max_friction_ratio = 0;    ///< max over loaded corners of |f_t| / (mu f_n)
  double min_normal_force_n[2] = {0, 0};  ///< per foot, summed over its corners
  int active_inequalities = 0;      ///< rows or bounds at a limit (equalities excluded)
};

class TorqueWholeBodyQp {
 public:
  TorqueWholeBodyQp(const model::RobotDescription& robot, const TorqueQpParams& params,
                    std::unique_ptr<qp::QpSolver> solver);

  /// Builds and solves at the measured state: `data` holds forwardKinematics at (X_WB, s) and
  /// forwardVelocities at nu (size nv). Returns the solver's result; accelerations(), forces() and
  /// torques() are usable only if result().isSolutionUsable(). Does not allocate.
  const qp::QpResult& solve(const model::RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& s,
                            const Eigen::Ref<const Eigen::VectorXd>& nu, const WholeBodyQpReferences& ref,
                            double dt_s);

  /// Resets the contact ramps (both feet loaded), the feed-forward memory and the warm start.
  void reset(bool left_contact = true, bool right_contact = true);

  const Eigen::VectorXd& accelerations() const { return nu_dot_; }  ///< nu_dot, nv
  const Eigen::VectorXd& forces() const { return f_; }              ///< 24: foot, corner, (x, y, z) in W
  const Eigen::VectorXd& torques() const { return tau_; }           ///< n joint torques [N m]
  const Eigen::VectorXd& torqueLimits() const { return tau_max_; }  ///< as used (scaled)
  /// Of the last solve that returned a solution vector.
  const TorqueQpStatistics& statistics() const { return stats_; }
  double contactRamp(int foot) const { return rho_[foot]; }

  const qp::QpProblem& problem() const { return qp_; }
  const qp::QpResult& result() const { return solver_->result(); }
  qp::QpSolver& solver() { return *solver_; }
  const TorqueQpParams& params() const { return params_; }
  int numVariables() const { return nx_; }
  int numEqualities() const { return kEqualities; }
  /// Joint impedance of the command, per joint (see TorqueQpParams).
  const Eigen::VectorXd& jointStiffness() const { return kp_joint_; }
  const Eigen::VectorXd& jointDamping() const { return kd_joint_; }

  static constexpr int kCorners = 4, kForces = 2 * kCorners * 3;
  static constexpr int kEqualities = 18;          ///< rows: base 6 + feet 12 (a swing foot's 6 free)
  static constexpr int kRowsPerCorner = 5;        ///< 4 pyramid facets + the normal force

 private:
  void updateStatistics();
  void addTask(const Eigen::Ref<const Eigen::MatrixXd>& J, const Eigen::Ref<const Eigen::VectorXd>& a_minus_bias,
               const Eigen::Ref<const Eigen::VectorXd>& weight);

  const model::RobotModel& model_;
  model::RobotFrames frames_;
  TorqueQpParams params_;
  std::unique_ptr<qp::QpSolver> solver_;
  int n_, nv_, nx_, n_rows_;
  double mu_, weight_n_;
  Eigen::Vector3d corner_S_[2][kCorners];  // corner positions in the sole frames
  qp::QpProblem qp_;
  model::DynamicsData dyn_;
  Eigen::MatrixXd M_, J6_, Jc_, WJ_;        // nv x nv, 6 x nv, 24 x nv (corner Jacobians, linear), scratch
  Eigen::MatrixXd J_com_;
  TorqueQpStatistics stats_;
  Eigen::VectorXd Ax_;
  Eigen::VectorXd h_, nu_dot_, f_, tau_, tau_max_, s_lo_, s_hi_, v_max_;
  Eigen::VectorXd posture_weight_, kp_joint_, kd_joint_;
  Eigen::VectorXd armature_, viscous_, coulomb_;  // per joint, from the robot TOML's groups
  static constexpr double kFrictionBand_radps = 0.1;  // Coulomb friction smoothed over +-this (as the plant)
  Vector6d prev_foot_velocity_[2], prev_hand_velocity_[2];
  Vector6d foot_accel_ff_[2], hand_accel_ff_[2];
  static constexpr double kFeedForwardFilter_s = 0.01;
  bool have_previous_ = false;
  double rho_[2] = {1, 1};
  bool hands_on_ = true, neck_on_ = true, torso_on_ = true;
};

}  // namespace telewalk::control
