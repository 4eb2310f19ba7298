#pragma once
/// @file nlp_solver.hpp
/// The swappable NLP solver interface and its registry. As on the QP side, the solver object is the
/// workspace and the project decides what "solved" means: after every solve the residuals are
/// recomputed from the problem's callbacks (computeNlpResiduals) and a backend's "solved" is kept only
/// if they pass the tolerances.

#include "solvers/nlp/nlp_problem.hpp"
#include "solvers/solver_settings.hpp"

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace telewalk::nlp {

using qp::SettingsReader;
using qp::SolverSettings;

/// Keys every NLP backend accepts (each backend's Options has these fields with its own defaults):
///   max_iterations (int >= 1), time_limit_s (double > 0, inf = none),
///   tolerance (double > 0): the relative stationarity and complementarity must be <= it,
///   constraint_violation_tolerance (double > 0): the relative constraint and bound violations must be
///   <= it (see computeNlpResiduals for the scaling).
struct NlpCommonOptions {
  int max_iterations = 200;
  double time_limit_s = std::numeric_limits<double>::infinity();
  double tolerance = 1e-6;
  double constraint_violation_tolerance = 1e-6;

  void read(SettingsReader& reader);
};

/// Reads the common keys into a backend's Options, with the backend's own values as defaults.
template <class BackendOptions>
void readNlpCommonOptions(SettingsReader& reader, BackendOptions& o) {
  NlpCommonOptions c{o.max_iterations, o.time_limit_s, o.tolerance, o.constraint_violation_tolerance};
  c.read(reader);
  o.max_iterations = c.max_iterations;
  o.time_limit_s = c.time_limit_s;
  o.tolerance = c.tolerance;
  o.constraint_violation_tolerance = c.constraint_violation_tolerance;
}
template <class BackendOptions>
NlpCommonOptions nlpCommonOptionsOf(const BackendOptions& o) {
  return {o.max_iterations, o.time_limit_s, o.tolerance, o.constraint_violation_tolerance};
}

/// The caller's starting point. x is required (size n; clipped into the bounds by solve()); the
/// multipliers are optional (nullptr = zero; sizes m and n) and used by the backends that can
/// (sqp always, ipopt with warm_start = true). The MPC passes its previous solution shifted one knot.
struct NlpInitialGuess {
  const Eigen::VectorXd* x = nullptr;
  const Eigen::VectorXd* y_g = nullptr;
  const Eigen::VectorXd* y_x = nullptr;
};

/// Abstract NLP solver. Not thread-safe; one object per thread.
class NlpSolver {
 public:
  virtual ~NlpSolver() = default;
  NlpSolver() = default;
  NlpSolver(const NlpSolver&) = delete;
  NlpSolver& operator=(const NlpSolver&) = delete;

  /// Registry name, e.g. "sqp".
  virtual std::string_view name() const = 0;
  /// The library behind the backend and its version (for benchmark reports).
  virtual std::string libraryVersion() const = 0;

  /// Solves `problem` from `guess`. [in] the structure is read and validated first (readStructure),
  /// then guess sizes and finiteness; a failure gives InvalidInput with the reason. Exceptions thrown by
  /// a backend or by the problem's callbacks become NumericalFailure with their message. The residuals
  /// are always the project's; a backend's "solved" that fails the tolerances becomes NumericalFailure.
  /// The returned reference stays valid until the next solve() on this object.
  const NlpResult& solve(NlpProblem& problem, const NlpInitialGuess& guess);
  /// The same with only x given.
  const NlpResult& solve(NlpProblem& problem, const Eigen::VectorXd& x0) {
    return solve(problem, NlpInitialGuess{&x0, nullptr, nullptr});
  }

  const NlpResult& result() const { return result_; }
  /// The structure read by the last solve().
  const NlpStructure& structure() const { return structure_; }

  /// Forget what the backend keeps between solves (SQP: QP working set, quasi-Newton matrix).
  virtual void resetWarmStart() {}

 protected:
  /// Runs the backend. On entry result.x holds the initial x clipped into the bounds, y_g and y_x the
  /// initial multipliers (zero when not given), all sized. Must set status (Solved when the backend
  /// believes it converged), x, y_g, y_x, iterations and message.
  virtual void solveImpl(NlpProblem& problem, const NlpStructure& s, bool multipliers_given, NlpResult& result) = 0;
  virtual const NlpCommonOptions& common() const = 0;

  NlpResult result_;

 private:
  NlpStructure structure_;
  NlpResidualWork residual_work_;
};

/// Creates the backend called `name` ("sqp", "ipopt", "nlopt-slsqp") from its settings.
/// @throws std::invalid_argument for an unknown name (the message lists the known ones) or invalid
///         settings (the message names key, value and bound).
std::unique_ptr<NlpSolver> makeNlpSolver(std::string_view name, const SolverSettings& settings = {});

/// The registered names, in registry order.
std::vector<std::string> registeredNlpSolvers();

}  // namespace telewalk::nlp
