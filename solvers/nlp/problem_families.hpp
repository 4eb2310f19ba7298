#pragma once
/// @file problem_families.hpp
/// NLPs the project can rebuild from data: a *family* name plus a parameter vector. A callback problem
/// cannot be written as data, so a recorded NLP (nlp_recording.hpp) is (family, parameters, initial
/// guess) and this registry makes the problem again. The built-in families are the test set of the
/// NLP backends (Hock-Schittkowski problems, a bounded Rosenbrock, an infeasible pair of constraints)
/// and a small unicycle trajectory MPC (dynamics as equality constraints, exact Hessian and
/// Gauss-Newton form). Layers above solvers/ add their own families with registerProblemFamily() (the
/// centroidal MPC of src/control: control::registerCentroidalMpcFamily(), "centroidal_mpc").
///
/// Every problem evaluates without heap allocation after construction.

#include "solvers/nlp/nlp_problem.hpp"

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace telewalk::nlp {

/// Makes the problem of `family` from its parameters.
/// @throws std::invalid_argument for an unknown family (the message lists the known ones) or
///         parameters it does not accept (count, range, finiteness; the message says which).
std::unique_ptr<NlpProblem> makeFamilyProblem(std::string_view family, const std::vector<double>& parameters);

/// The family names: the built-in "hs071", "hs035", "hs021", "hs040", "rosenbrock_bounded",
/// "infeasible", "unicycle_mpc", then the registered ones in registration order.
std::vector<std::string> registeredProblemFamilies();

/// Makes `make` the factory of `family` (solvers/ cannot include the layers that define problems, so
/// they register here; call at start-up, before any solve; not thread-safe). The factory throws
/// std::invalid_argument for parameters it refuses. Registering a name again replaces its factory.
/// @throws std::invalid_argument for a built-in name, an empty name or one with white space.
using ProblemFactory = std::function<std::unique_ptr<NlpProblem>(const std::vector<double>& parameters)>;
void registerProblemFamily(const std::string& family, ProblemFactory make);

/// The unicycle MPC: states s_k = (p_x, p_y, theta) on knots k = 0..N, controls u_k = (v, omega) on
/// k = 0..N-1, interleaved [s_0 u_0 s_1 u_1 ... s_N] (n = 5N + 3, a banded Jacobian); rows: s_0 =
/// initial state (3), then s_{k+1} = s_k + dt (v cos theta, v sin theta, omega) (3N); cost
/// 1/2 sum_{k>=1} w_state ||s_k - s_ref||^2 + 1/2 sum_k w_control ||u_k||^2 (given as residuals too);
/// bounds |v| <= v_max, |omega| <= omega_max.
struct UnicycleMpcParameters {
  int knots = 20;  ///< N
  double dt_s = 0.1;
  double initial[3] = {0.0, 0.0, 0.0};    ///< p_x m, p_y m, theta rad
  double reference[3] = {1.5, 1.0, 0.0};  ///< the state every knot is pulled to
  double w_state = 1.0;
  double w_control = 0.1;
  double v_max_m_s = 1.0;
  double omega_max_rad_s = 1.5;
  bool exact_hessian = true;  ///< declare the exact Hessian (else only the Gauss-Newton residuals)

  /// [N, dt_s, initial x3, reference x3, w_state, w_control, v_max, omega_max, exact_hessian (0/1)].
  std::vector<double> toVector() const;
  /// @throws std::invalid_argument naming the entry when a value is out of range.
  static UnicycleMpcParameters fromVector(const std::vector<double>& v);
};

class UnicycleMpcProblem final : public NlpProblem {
 public:
  explicit UnicycleMpcProblem(const UnicycleMpcParameters& p);

  const UnicycleMpcParameters& parameters() const { return p_; }
  /// The MPC's per-tick change: a new initial state (the bounds of the first three rows).
  void setInitialState(double p_x, double p_y, double theta);
  /// The state every knot is pulled to (a moving target in the closed-loop benchmark).
  void setReference(double p_x, double p_y, double theta);
  static int stateIndex(int k) { return 5 * k; }
  static int controlIndex(int k) { return 5 * k + 3; }
  /// [in,out] a solution shifted one knot ahead (the last knot and control repeated): the warm start.
  static void shiftOneKnot(Eigen::VectorXd& x);
  /// [in,out] the multipliers shifted to match (row blocks of 3, the last one repeated).
  static void shiftMultipliersOneKnot(Eigen::VectorXd& y_g);

  NlpDimensions dimensions() const override;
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

 private:
  double costWeight(int j) const;  // w_state, w_control or 0 (s_0) for variable j
  UnicycleMpcParameters p_;
  int n_ = 0, m_ = 0;
};

}  // namespace telewalk::nlp
