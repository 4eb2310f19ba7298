#pragma once
// Floating-base rigid-body dynamics on a RobotModel: the joint-space mass matrix (composite rigid body
// algorithm) and inverse dynamics / bias forces (recursive Newton-Euler), in the mixed velocity
// representation of kinematics.hpp, nu = (v_B, omega_B, s_dot), so that
//
//   M(q) nu_dot + h(q, nu) = S' tau + sum_c J_c' f_c       (J_c: frame Jacobians of kinematics.hpp)
//
// with h = C(q, nu) nu + g(q) (Coriolis, centrifugal and gravity terms) and S' tau acting on the joint
// rows only. Both algorithms work in world-fixed spatial coordinates (angular; linear, taken about the
// origin of W): a body's spatial inertia there is the sum of its own and its children's (the composite
// inertia is a sum of 6 x 6 matrices), a joint's motion subspace is (a; p x a) for a revolute joint with
// axis a through p, and the base's six columns are (0; e_i) for v_B and (e_i; p_B x e_i) for omega_B.
// The spatial acceleration is the time derivative of the spatial velocity in W, so a moving axis adds
// (V x S) s_dot. Gravity enters as a base acceleration of -g (all bodies then feel it).
//
// Usage: DynamicsData dyn(model); forwardKinematics(...) at (X_WB, s); then massMatrix / biasForces /
// inverseDynamics. Nothing allocates after DynamicsData's construction.
#include <Eigen/Core>
#include <vector>

#include "model/kinematics.hpp"
#include "model/robot_model.hpp"

namespace telewalk::model {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// The dynamics algorithms' buffers, sized once from a model. One per thread.
struct DynamicsData {
  explicit DynamicsData(const RobotModel& model);
  std::vector<Matrix6d> inertia_W;    ///< per body: spatial inertia about the origin of W, W axes
  std::vector<Matrix6d> composite_W;  ///< per body: the same, summed over its subtree
  std::vector<Vector6d> motion_W;     ///< per body: joint motion subspace S_b (unused for the base)
  std::vector<Vector6d> velocity_W;   ///< per body: spatial velocity (angular; linear at the origin of W)
  std::vector<Vector6d> accel_W;      ///< per body: spatial acceleration, gravity included
  std::vector<Vector6d> force_W;      ///< per body: spatial force, then summed over the subtree
  Matrix6d base_motion_W = Matrix6d::Zero();  ///< the base's six columns, in nu order (v_B, omega_B)
  Eigen::VectorXd zero_nu;                    ///< nv zeros: biasForces' nu_dot
};

/// Standard gravity of the dynamics [m/s^2], along -z of W.
inline constexpr double kStandardGravity = 9.81;

/// M (nv x nv, overwritten, symmetric positive definite). @pre forwardKinematics.
void massMatrix(const RobotModel& model, const RobotData& kin, DynamicsData& dyn, Eigen::Ref<Eigen::MatrixXd> M);

/// tau_full (nv) = M nu_dot + h(q, nu): the generalised forces that produce nu_dot (the first six are
/// the base's: what the contacts must supply). @pre forwardKinematics.
void inverseDynamics(const RobotModel& model, const RobotData& kin, DynamicsData& dyn,
                     const Eigen::Ref<const Eigen::VectorXd>& nu, const Eigen::Ref<const Eigen::VectorXd>& nu_dot,
                     double gravity_mps2, Eigen::Ref<Eigen::VectorXd> tau_full);

/// h (nv) = C(q, nu) nu + g(q): inverse dynamics at nu_dot = 0. @pre forwardKinematics.
void biasForces(const RobotModel& model, const RobotData& kin, DynamicsData& dyn,
                const Eigen::Ref<const Eigen::VectorXd>& nu, double gravity_mps2, Eigen::Ref<Eigen::VectorXd> h);

}  // namespace telewalk::model
