#pragma once
/// @file centroidal_mpc_problem.hpp
/// The nonlinear program of the centroidal MPC with step adjustment (issue 26; after Romualdi et
/// al., ICRA 2022, the ami-iit BLF CentroidalMPC; the formulation and code here are the project's own).
/// This is the transcription only: the walking-controller integration ([simplified_model] type =
/// "centroidal_mpc", beside DcmMpc) takes CentroidalMpcInput from the plan and the state estimate each
/// tick, solves through nlp::makeNlpSolver(Options::solver) and reads CentroidalMpcSolution back.
///
/// Knots k = 0..N, interval dT (knot_interval_s). World frame W (z up), SI units.
///   state  s_k = (c_k CoM position m, v_k CoM velocity m/s, L_k angular momentum about the CoM kg m^2/s)
///   input  f_k = 3-D force at each of the 4 sole corners of each foot (left, right), N, held over
///          [t_k, t_k+1), k = 0..N-1 (a foot not in contact at knot k has its forces fixed to 0)
///   steps  delta_j = (x, y) offset of adjustable footstep j from its nominal position, m, in the
///          nominal footstep's frame (yaw of the plan); slots j = 0..S-1 (S = adjustable_footsteps)
/// Layout (banded): [s_0 f_0 s_1 f_1 ... s_{N-1} f_{N-1} s_N delta_0 .. delta_{S-1}],
///   n = 33 N + 9 + 2 S (N = 15, S = 2: 508).
///
/// Rows (m = 9 + 41 N), per knot interleaved so the multipliers shift with the variables:
///   s_0 = measured state (9 equalities, the per-tick bounds);
///   dynamics (9 per knot), zero-order hold on the forces: the CoM rows are exact for a constant
///   total force F_k = sum_i f_k,i over the interval, the angular momentum is explicit Euler with the
///   lever arms taken from the CoM at the interval's start:
///     c_k+1 = c_k + dT v_k + dT^2/2 (F_k / m + g)
///     v_k+1 = v_k + dT (F_k / m + g)
///     L_k+1 = L_k + dT sum_i (p_k,i - c_k) x f_k,i
///   with p_k,i the corner positions of the footstep the foot stands on at knot k; the corners of an
///   adjustable footstep are p = p_nominal + R(yaw) (delta_j + corner_S): the torque term is bilinear
///   in (c, f) and (delta, f), the problem's only non-linearity;
///   friction pyramid (4 rows per corner, the foot's sole axes t1, t2, normal z):
///     mu f_z -+ t1'f >= 0, mu f_z -+ t2'f >= 0 (rows of a foot not in contact: unbounded).
/// Bounds: f_z >= min_normal_force_n on a contact corner (unilateral with a minimum), f = 0 on a
///   corner not in contact; |delta_x| <= step_box_half_length_m, |delta_y| <= step_box_half_width_m
///   (the kinematic box around the nominal step, in its frame); an unused slot is fixed at 0.
///
/// Cost, f = 1/2 ||r||^2 exactly (the Gauss-Newton form; its residual Jacobian is constant):
///   1/2 sum_{k=1..N} [ |c_k - c_ref,k|^2_Wc + |v_k - v_ref,k|^2_Wv + w_L |L_k|^2 ]
/// + 1/2 w_f sum_{k<N} sum_i |f_k,i - f_nom,k,i|^2   (f_nom: m g split over the corners in contact)
/// + 1/2 w_df sum_{1<=k<N} sum_i |f_k,i - f_k-1,i|^2  (where the foot stands on the same footstep at both)
/// + 1/2 w_step sum_j |delta_j|^2.
/// Derivatives by hand: Jacobian triplets, exact Hessian of the Lagrangian (the cost's constant part
/// plus the bilinear (f, c) and (delta, f) blocks of the angular-momentum rows), Gauss-Newton form.
/// The structure is fixed at construction (N, S): the contact schedule changes values and bounds only
/// (every possible (delta, f) and (c, f) entry is declared, zero where a foot is not on that step).
/// After construction nothing allocates: setInput() copies into preallocated arrays when the input
/// keeps its sizes, and every evaluation is allocation-free.

#include "solvers/nlp/nlp_problem.hpp"
#include "solvers/solver_settings.hpp"

#include <Eigen/Core>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::control {

/// Table [centroidal_mpc]. Weights are on 1/2 r^2 with r in SI units (1/m^2, s^2/m^2, 1/N^2, ...).
struct CentroidalMpcOptions {
  double knot_interval_s = 0.1;   ///< dT (the iCub experiment: 15 knots of 0.1 s)
  int horizon_knots = 15;         ///< N
  int adjustable_footsteps = 2;   ///< S: the next footstep and the one after (0..2)
  Eigen::Vector3d com_weight{100.0, 100.0, 100.0};         ///< W_c, per world axis, 1/m^2
  Eigen::Vector3d com_velocity_weight{1.0, 1.0, 1.0};      ///< W_v, s^2/m^2
  double angular_momentum_weight = 10.0;                    ///< w_L, towards L = 0, (s / (kg m^2))^2
  double force_weight = 1e-4;                               ///< w_f, towards m g split over the corners, 1/N^2
  double force_rate_weight = 1e-3;                          ///< w_df, knot-to-knot smoothness, 1/N^2
  double step_adjustment_weight = 300.0;                    ///< w_step, towards the nominal footstep, 1/m^2
  double min_normal_force_n = 1.0;                          ///< per contact corner, N
  double step_box_half_length_m = 0.08;                     ///< |delta_x| bound, nominal sole frame
  double step_box_half_width_m = 0.05;                      ///< |delta_y| bound
  std::string solver = "sqp";                               ///< an nlp::makeNlpSolver name
  qp::SolverSettings solver_settings;                       ///< [centroidal_mpc.solver_settings]

  /// Reads [centroidal_mpc]: every key optional, unknown keys refused, ranges checked (weights >= 0,
  /// positive where the problem needs curvature), the solver name and settings checked by building it.
  /// @throws io::ConfigError naming file, line and key.
  static CentroidalMpcOptions fromConfig(const io::ConfigTable& table);
  /// "" when valid, else the first field out of range with its value (fromConfig's rules).
  std::string validate() const;
};

/// The robot as the centroidal model sees it: from the robot description (mass, [contact] friction,
/// the sole rectangles), not tuned in [centroidal_mpc].
struct CentroidalModel {
  double mass_kg = 33.0;
  double friction = 0.5;           ///< Coulomb coefficient of the pyramids (robot TOML [contact] friction)
  double gravity_m_s2 = 9.81;
  /// Sole corners (x, y) in each sole frame (x forward, y left), m: left then right foot. Zero by
  /// default: validate() refuses a foot whose corners span no area, so they must be given.
  std::array<std::array<Eigen::Vector2d, 4>, 2> corners_S = zeroCorners();

  /// Corners from the sole rectangles [back, front] x [right, left] of each foot.
  static CentroidalModel fromSoleRectangles(double mass_kg, double friction, const Eigen::Vector2d& left_x,
                                            const Eigen::Vector2d& left_y, const Eigen::Vector2d& right_x,
                                            const Eigen::Vector2d& right_y);
  std::string validate() const;

 private:
  static std::array<std::array<Eigen::Vector2d, 4>, 2> zeroCorners() {
    std::array<std::array<Eigen::Vector2d, 4>, 2> c;
    for (auto& foot : c) foot.fill(Eigen::Vector2d::Zero());
    return c;
  }
};

enum class Foot : int { Left = 0, Right = 1 };

/// A footstep of the plan: where a sole frame stands (its origin on the ground, yaw about z).
struct CentroidalFootstep {
  Foot foot = Foot::Left;
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();  ///< nominal sole origin, m
  double yaw_rad = 0.0;
  bool adjustable = false;  ///< its (x, y) is a decision variable (slots in order of appearance)
};

/// What one solve takes: the measured state, the references, the footsteps and the contact schedule.
struct CentroidalMpcInput {
  Eigen::Vector3d com_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_velocity_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_momentum_W = Eigen::Vector3d::Zero();  ///< about the CoM, kg m^2/s
  /// CoM position and velocity references at knots 0..N (the DCM plan's CoM; knot 0 is not costed).
  std::vector<Eigen::Vector3d> com_reference_W, com_velocity_reference_W;
  std::vector<CentroidalFootstep> footsteps;
  /// Knots 0..N-1: per foot (index 0 left, 1 right) the index into `footsteps` it stands on, or -1
  /// (swing). The footstep's `foot` must match. At most S adjustable footsteps are referenced.
  std::vector<std::array<int, 2>> contact;

  /// Sizes for a horizon of N knots, standing: both feet on footsteps 0 (left) and 1 (right).
  void resize(int horizon_knots);
};

/// What the controller reads from a solution x (extractSolution()).
struct CentroidalMpcSolution {
  std::vector<Eigen::Vector3d> com_W, com_velocity_W, angular_momentum_W;  ///< knots 0..N
  /// Contact wrench per foot over [t_0, t_1): force (W) and torque about the sole origin (W).
  std::array<Eigen::Vector3d, 2> foot_force_W{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 2> foot_torque_W{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<bool, 2> foot_in_contact{};
  std::vector<Eigen::Vector3d> footstep_position_W;  ///< every footstep of the input, adjusted ones moved
  std::vector<Eigen::Vector2d> step_adjustment;      ///< delta of each slot, m, nominal sole frame
};

class CentroidalMpcProblem final : public nlp::NlpProblem {
 public:
  static constexpr int kStateSize = 9;
  static constexpr int kCorners = 4;
  static constexpr int kForceSize = 2 * kCorners * 3;  // 24
  static constexpr int kKnotStride = kStateSize + kForceSize;  // 33
  static constexpr int kFrictionRowsPerKnot = 2 * kCorners * 4;  // 32
  static constexpr int kRowsPerKnot = kStateSize + kFrictionRowsPerKnot;  // 41
  static constexpr int kMaxFootsteps = 2 * 200 + 8;  // two per knot at the longest horizon, and margin

  /// @throws std::invalid_argument when options or model fail validate().
  CentroidalMpcProblem(const CentroidalMpcOptions& options, const CentroidalModel& model);

  /// The per-tick data. Returns "" on success, else the reason (wrong sizes, a footstep index out of
  /// range or on the wrong foot, more adjustable footsteps than slots, a non-finite number); the
  /// problem then keeps its previous input. Allocation-free once the input's sizes are unchanged.
  std::string setInput(const CentroidalMpcInput& input);
  const CentroidalMpcInput& input() const { return input_; }
  const CentroidalMpcOptions& options() const { return options_; }
  const CentroidalModel& model() const { return model_; }
  int knots() const { return N_; }
  int slots() const { return S_; }

  static int stateIndex(int k) { return kKnotStride * k; }          ///< c at +0, v at +3, L at +6
  static int forceIndex(int k, int foot, int corner) { return kKnotStride * k + kStateSize + 12 * foot + 3 * corner; }
  int stepIndex(int slot) const { return kKnotStride * N_ + kStateSize + 2 * slot; }
  static int dynamicsRow(int k) { return kStateSize + kRowsPerKnot * k; }  ///< c +0, v +3, L +6
  static int frictionRow(int k, int foot, int corner) { return dynamicsRow(k) + kStateSize + 16 * foot + 4 * corner; }

  /// A feasible-looking start: the state on the reference, m g split over the contact corners, no
  /// step adjustment (the cold guess). [out] x (n).
  void initialGuess(Eigen::VectorXd& x) const;
  /// [in,out] the warm start: the previous solution moved one knot ahead (the last knot's state and
  /// forces repeated). `landed_slots` adjustable footsteps left the plan since (a step landed): the
  /// remaining slots move down by that many and the freed ones restart at 0.
  void shiftOneKnot(Eigen::VectorXd& x, int landed_slots = 0) const;
  /// [in,out] the constraint multipliers shifted to match (row blocks of 41, the last one repeated;
  /// the initial-state rows take the new knot 0's dynamics multipliers).
  void shiftConstraintMultipliers(Eigen::VectorXd& y_g) const;
  /// [in,out] the bound multipliers (the layout of x; step slots as in shiftOneKnot).
  void shiftBoundMultipliers(Eigen::VectorXd& y_x, int landed_slots = 0) const { shiftOneKnot(y_x, landed_slots); }

  /// [out] the controller's outputs from a solution x (sizes kept when they fit: no allocation after
  /// the first call).
  void extractSolution(const Eigen::VectorXd& x, CentroidalMpcSolution& out) const;
  /// The state the discretisation predicts at time t_s after knot 0 (inside [0, N dT]; clamped), from
  /// the held forces: what the whole-body layer tracks at the control instants between MPC ticks.
  void stateAt(const Eigen::VectorXd& x, double t_s, Eigen::Vector3d& com_W, Eigen::Vector3d& com_velocity_W,
               Eigen::Vector3d& angular_momentum_W) const;

  // --- nlp::NlpProblem ---
  nlp::NlpDimensions dimensions() const override;
  void bounds(Eigen::Ref<Eigen::VectorXd> x_lower, Eigen::Ref<Eigen::VectorXd> x_upper,
              Eigen::Ref<Eigen::VectorXd> g_lower, Eigen::Ref<Eigen::VectorXd> g_upper) const override;
  void jacobianStructure(Eigen::Ref<Eigen::VectorXi> rows, Eigen::Ref<Eigen::VectorXi> cols) const override;
  void hessianStructure(Eigen::Ref<Eigen::VectorXi> rows, Eigen::Ref<Eigen::VectorXi> cols) const override;
  void residualJacobianStructure(Eigen::Ref<Eigen::VectorXi> rows, Eigen::Ref<Eigen::VectorXi> cols) const override;
  bool cost(const Eigen::VectorXd& x, double& f) override;
  bool costGradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> gradient) override;
  bool constraints(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) override;
  bool jacobianValues(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> values) override;
  bool hessianValues(const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& y_g,
                     Eigen::Ref<Eigen::VectorXd> values) override;
  bool residuals(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> r) override;
  bool residualJacobianValues(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> values) override;

  /// The record parameters of family "centroidal_mpc": options (solver excluded), model and input as
  /// numbers, read back by fromParameters(). @throws std::invalid_argument on a malformed vector.
  std::vector<double> toParameters() const;
  static std::unique_ptr<CentroidalMpcProblem> fromParameters(const std::vector<double>& parameters);

 private:
  struct KnotFoot {        // what knot k, foot f stands on (from the schedule)
    int footstep = -1;     // index into input_.footsteps, -1: swing
    int slot = -1;         // adjustable slot, -1: fixed
    double cos_yaw = 1.0, sin_yaw = 0.0;
    // Nominal corner positions (delta = 0); 0 for a swinging foot, whose forces are fixed at 0 (an
    // Eigen vector is not zeroed by {}: garbage here once gave the QP garbage Jacobian columns).
    std::array<Eigen::Vector3d, kCorners> corner_W{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                                   Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    double nominal_fz = 0.0;                           // m g / (corners in contact at knot k)
  };
  template <class Emit>
  void visitJacobian(const Eigen::VectorXd& x, Emit&& emit) const;
  template <class Emit>
  void visitResiduals(const Eigen::VectorXd& x, Emit&& emit) const;
  template <class Emit>
  void visitConstraintHessian(const Eigen::VectorXd& y_g, Emit&& emit) const;
  /// Corner position of (k, foot, corner) at x (delta of its slot applied).
  Eigen::Vector3d cornerPosition(const Eigen::VectorXd& x, int k, int foot, int corner) const;
  int residualCount() const;

  CentroidalMpcOptions options_;
  CentroidalModel model_;
  int N_ = 0, S_ = 0, n_ = 0, m_ = 0;
  CentroidalMpcInput input_;
  std::vector<std::array<KnotFoot, 2>> knot_feet_;  // N x 2
  std::vector<int> slot_footstep_;                  // S: footstep index of each slot, -1 unused
  nlp::GaussNewtonHessian cost_hessian_;            // the cost's (constant) Hessian pattern
  Eigen::VectorXd zero_x_, zero_y_, residual_jacobian_values_;  // structure calls evaluate at 0
  int jacobian_nonzeros_ = 0, residual_jacobian_nonzeros_ = 0, constraint_hessian_nonzeros_ = 0;
};

/// Adds "centroidal_mpc" to nlp::makeFamilyProblem (the parameters of toParameters()), so `telewalk
/// bench nlp` replays recorded centroidal NLPs. Idempotent.
void registerCentroidalMpcFamily();

}  // namespace telewalk::control
