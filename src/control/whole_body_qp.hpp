#pragma once
// The paper's whole-body QP inverse kinematics over nu = (v_B, omega_B, s_dot) (mixed representation,
// see model/kinematics.hpp):
//
//   min  sum_soft 1/2 |J_i nu - v*_i|^2_{W_i}  +  1/2 (s_dot - s_dot*)' Lambda (s_dot - s_dot*)  +  eps/2 |nu|^2
//   s.t. J_C nu = v*_C,  J_Fl nu = v*_Fl,  J_Fr nu = v*_Fr                       (hard: CoM, both feet)
//        max(-v_max, (s_min - s)/dt) <= s_dot <= min(v_max, (s_max - s)/dt)     (joint limits over one period)
//
// soft tasks: torso (chest) orientation, left and right hand poses (weights blended between standing and
// walking), head orientation (the operator's head to the neck), and the postural task
// s_dot* = -Ks (s - s_d). Task velocities follow the paper: v* = feed-forward - [Kp e_p + Ki int e_p;
// K_w sk(R R*')^vee] with e_p = p - p*, sk(A) = (A - A')/2.
//
// Base elimination (eliminate_base, the default): the left-sole rows J_Fl = [B S] (B the 6 x 6 base
// block, [I -[p_F - p_B]x; 0 I] in the mixed representation, so always invertible) give
// v_B = K s_dot + t with K = -B^-1 S, t = B^-1 v*_Fl. Substituted into every task, the QP is over
// s_dot alone: n = nJoints (26 for the iCub) instead of nv = 32, and 9 equalities (CoM, right foot)
// instead of 15. It has the same minimizer (the left-foot rows are hard equalities either way; in
// double support or single support alike, the right foot's 6 rows stay as equalities on s_dot), and
// velocity() returns the full nu. The dense solver's work goes as n^3 and n q^2, so this is ~2x.
// With eliminate_base = false the QP is the one above over nu (for comparisons and other backends).
//
// The problem is built in place in a preallocated qp::QpProblem each cycle and solved by whichever
// backend the solver object is; nothing allocates per cycle (with the active-set backend).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <memory>

#include "model/kinematics.hpp"
#include "model/robot_description.hpp"
#include "solvers/qp_solver.hpp"

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::control {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// TOML table [whole_body_qp]. Defaults: the public reference implementation's iCub gains.
struct WholeBodyQpParams {
  double com_kp = 1.0, com_ki = 0.0;                 ///< [1/s], [1/s^2]
  double foot_kp = 7.0, foot_ki = 0.0, foot_kw = 5.0;
  double hand_kp = 2.5, hand_ki = 0.0, hand_kw = 1.0;
  Vector6d hand_weight_standing = (Vector6d() << 10, 10, 10, 1, 1, 1).finished();
  Vector6d hand_weight_walking = (Vector6d() << 2.5, 2.5, 2.5, 1, 1, 1).finished();
  double hand_blend_time_s = 0.5;                     ///< time to blend the hand weights
  double torso_weight = 10.0, torso_kw = 5.0;
  double neck_weight = 5.0, neck_kw = 5.0;
  /// Postural task of a joint whose robot-TOML group sets no posture_weight / posture_gain.
  double posture_weight = 1.0, posture_gain = 1.0;
  double regularization = 1e-6;        ///< eps on every variable, keeps H positive definite
  bool joint_position_limits = true;   ///< as velocity bounds over one period
  double limit_margin_rad = 0.01;      ///< keep this far inside the URDF limits
  double velocity_limit_scale = 0.9;   ///< share of the URDF velocity limits allowed
  double integral_limit = 0.05;        ///< anti-windup: |integral of e_p| per axis [m s]
  /// Eliminate the 6 base velocities with the left-foot equality (QP over s_dot; same solution).
  bool eliminate_base = true;

  static WholeBodyQpParams fromConfig(const io::ConfigTable& table);
};

/// What the whole-body layer is asked to track, all in W. Velocities are (linear; angular).
struct WholeBodyQpReferences {
  Eigen::Vector3d com_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();
  Eigen::Isometry3d left_foot = Eigen::Isometry3d::Identity(), right_foot = Eigen::Isometry3d::Identity();
  Vector6d left_foot_velocity = Vector6d::Zero(), right_foot_velocity = Vector6d::Zero();
  Eigen::Isometry3d left_hand = Eigen::Isometry3d::Identity(), right_hand = Eigen::Isometry3d::Identity();
  Vector6d left_hand_velocity = Vector6d::Zero(), right_hand_velocity = Vector6d::Zero();
  Eigen::Matrix3d torso_orientation = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d head_orientation = Eigen::Matrix3d::Identity();
  Eigen::VectorXd posture;  ///< s_d, size n
  bool walking = false;     ///< selects (with blending) the walking hand weights
  /// What the torque layer (control/whole_body/torque_qp.hpp) reads beyond the above: the desired ZMP
  /// (its CoM task's LIP acceleration) and the plan's contacts (which feet may carry load).
  Eigen::Vector2d zmp = Eigen::Vector2d::Zero();
  bool left_contact = true, right_contact = true;
};

class WholeBodyQp {
 public:
  /// @param solver backend; reserved here for (numVariables(), numEqualities()).
  WholeBodyQp(const model::RobotDescription& robot, const WholeBodyQpParams& params,
              std::unique_ptr<qp::QpSolver> solver);

  /// Builds and solves the QP at the kinematics in `data` (forwardKinematics already called at the
  /// IK state, base pose included, joints s) for one period dt_s. Returns the solver's result of
  /// problem() (with eliminate_base its x is s_dot only); the velocity nu (size nv) is velocity(),
  /// usable only if result().isSolutionUsable(). Does not allocate.
  const qp::QpResult& solve(const model::RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& s,
                            const WholeBodyQpReferences& ref, double dt_s);

  /// nu = (v_B, omega_B, s_dot) of the last solve (size nv): result().x, with the base part
  /// recovered from the left-foot equality when the base was eliminated.
  const Eigen::VectorXd& velocity() const { return nu_; }

  /// Resets integral terms, hand-weight blending and the solver's warm start.
  void reset();

  const qp::QpProblem& problem() const { return qp_; }
  const qp::QpResult& result() const { return solver_->result(); }
  qp::QpSolver& solver() { return *solver_; }
  const WholeBodyQpParams& params() const { return params_; }
  int nv() const { return nv_; }
  static constexpr int kEqualities = 15;         ///< over nu: CoM 3 + feet 6 + 6
  static constexpr int kReducedEqualities = 9;   ///< base eliminated: CoM 3 + right foot 6
  /// QP size: nJoints and 9 with eliminate_base, else nv and 15.
  int numVariables() const { return nx_; }
  int numEqualities() const { return params_.eliminate_base ? kReducedEqualities : kEqualities; }
  double handBlend() const { return hand_blend_; }
  /// Which soft tasks exist for this robot: a task needs its frame and a joint group of its role
  /// (hands: "arm", head: "neck", torso: "torso").
  bool handTasks() const { return hands_on_; }
  bool neckTask() const { return neck_on_; }
  bool torsoTask() const { return torso_on_; }
  const Eigen::VectorXd& postureWeights() const { return posture_weight_; }
  const Eigen::VectorXd& postureGains() const { return posture_gain_; }

 private:
  void addSoftTask(const Eigen::Ref<const Eigen::MatrixXd>& J, const Eigen::Ref<const Eigen::VectorXd>& v_star,
                   const Eigen::Ref<const Eigen::VectorXd>& weight);
  // Rows J (r x nv) nu = v as rows over the QP variables: Jr_ (r x nx), vr_ (r).
  void reduceRows(const Eigen::Ref<const Eigen::MatrixXd>& J, const Eigen::Ref<const Eigen::VectorXd>& v);

  const model::RobotModel& model_;
  model::RobotFrames frames_;
  WholeBodyQpParams params_;
  std::unique_ptr<qp::QpSolver> solver_;
  int n_, nv_, nx_;                         // joints, velocities, QP variables
  qp::QpProblem qp_;
  Eigen::MatrixXd J6_;                      // 6 x nv scratch
  Eigen::MatrixXd WJ_, Jr_;                 // 6 x nx scratch
  Eigen::Matrix<double, 6, 1> vr_;
  Eigen::MatrixXd K_;                       // 6 x n: v_B = K s_dot + t (eliminated base)
  Vector6d t_ = Vector6d::Zero();
  Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> base_lu_;
  Eigen::VectorXd nu_;                      // nv
  Eigen::MatrixXd J_com_;                   // 3 x nv
  Eigen::VectorXd posture_weight_, posture_gain_, s_lo_, s_hi_, v_max_;
  Eigen::Vector3d int_com_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d int_foot_[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  Eigen::Vector3d int_hand_[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  double hand_blend_ = 0;  // 0 standing weights, 1 walking weights
  bool hands_on_ = true, neck_on_ = true, torso_on_ = true;
};

/// sk(R R*')^vee: the orientation error used by the paper's task velocities.
Eigen::Vector3d orientationError(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_star);

}  // namespace telewalk::control
