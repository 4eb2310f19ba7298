#pragma once
/// @file qp_solver.hpp
/// The swappable QP solver interface. "The solver is the workspace": every buffer a backend needs
/// lives in the solver object, sized by reserve() or by the first solve at a size.

#include "solvers/qp_problem.hpp"
#include "solvers/solver_settings.hpp"

#include <limits>
#include <string>
#include <string_view>

namespace telewalk::qp {

/// Keys every backend accepts (each backend's Options has these fields with its own defaults):
///   max_iterations (int >= 1; the active-set backend also takes 0 = grow with the problem),
///   time_limit_s (double > 0, inf = none),
///   primal_tolerance, dual_tolerance, gap_tolerance (double > 0): a backend's "solved" is accepted
///   only if each of the three relative residuals of computeResiduals() is <= its tolerance (so the
///   tolerances are absolute on unit-scaled problems and relative on badly scaled ones; the primal
///   residual is scaled row by row). The field's profiles (qpbenchmark): "default" 1e-6, "high" 1e-9.
struct CommonOptions {
  int max_iterations = 1000;
  double time_limit_s = std::numeric_limits<double>::infinity();
  double primal_tolerance = 1e-9;
  double dual_tolerance = 1e-9;
  double gap_tolerance = 1e-9;

  /// Reads the five common keys from `reader` (range-checked; max_iterations >= min_iterations).
  void read(SettingsReader& reader, int min_iterations = 1);
};

/// The common fields of a backend's Options, which keeps them under the same five names.
template <class BackendOptions>
CommonOptions commonOptionsOf(const BackendOptions& o) {
  return {o.max_iterations, o.time_limit_s, o.primal_tolerance, o.dual_tolerance, o.gap_tolerance};
}

/// Reads the common keys into a backend's Options, with the backend's own values as defaults.
template <class BackendOptions>
void readCommonOptions(SettingsReader& reader, BackendOptions& o, int min_iterations = 1) {
  CommonOptions c = commonOptionsOf(o);
  c.read(reader, min_iterations);
  o.max_iterations = c.max_iterations;
  o.time_limit_s = c.time_limit_s;
  o.primal_tolerance = c.primal_tolerance;
  o.dual_tolerance = c.dual_tolerance;
  o.gap_tolerance = c.gap_tolerance;
}

/// What the caller knows about the data of this solve compared with the previous solve() on the same
/// solver object. Unknown: the backend compares (safe). Changed: no comparison, refactorize.
/// Unchanged: a promise that the data are bit-identical to the previous solve (skips the comparison
/// and the copy, and solve() does not check that H or A is finite and H symmetric again when the
/// previous solve's problem passed validation; a broken promise gives wrong results).
enum class DataChange { Unknown, Changed, Unchanged };
struct QpDataChange {
  DataChange hessian = DataChange::Unknown;            ///< H
  DataChange constraint_matrix = DataChange::Unknown;  ///< A (bounds and g may always change)
};

/// Abstract QP solver. Not thread-safe; use one solver object per thread.
class QpSolver {
 public:
  virtual ~QpSolver() = default;
  QpSolver() = default;
  QpSolver(const QpSolver&) = delete;
  QpSolver& operator=(const QpSolver&) = delete;

  /// Registry name, e.g. "active-set".
  virtual std::string_view name() const = 0;

  /// The library behind the backend and its version, e.g. "Ipopt 3.11.9" (for benchmark reports).
  virtual std::string libraryVersion() const = 0;

  /// Preallocates every buffer for n variables and m general rows. Optional: the first solve at a
  /// new size does it too. Invalidates the warm start.
  virtual void reserve(Eigen::Index n, Eigen::Index m) = 0;

  /// Solves `problem` ([in], validated first: an invalid problem gives InvalidInput with the reason
  /// and leaves x untouched). Warm-starts from the previous solve when the sizes are unchanged and
  /// supportsWarmStart(), unless resetWarmStart() was called since. The returned reference stays
  /// valid until the next solve()/reserve() on this object. Residuals are always computed by
  /// computeResiduals(); a backend's "solved" that fails the tolerances becomes NumericalFailure.
  const QpResult& solve(const QpProblem& problem, const QpDataChange& change = {});

  /// The result of the last solve().
  const QpResult& result() const { return result_; }

  /// Forget the previous active set / iterate: the next solve starts cold.
  virtual void resetWarmStart() = 0;
  virtual bool supportsWarmStart() const = 0;

 protected:
  /// Runs the backend. result.x, y_A and y_bounds are already sized n, m, n. Must set
  /// status (Solved when the backend believes it converged), x, y_A, y_bounds, iterations, message.
  virtual void solveImpl(const QpProblem& problem, QpResult& result) = 0;
  /// The same with the caller's change hint; backends that can use it override this one.
  virtual void solveImpl(const QpProblem& problem, const QpDataChange& change, QpResult& result) {
    (void)change;
    solveImpl(problem, result);
  }
  /// Acceptance tolerances of this backend.
  virtual const CommonOptions& common() const = 0;

  QpResult result_;

 private:
  Eigen::VectorXd residual_ax_, residual_aty_;  // scratch of the residual pass (sizes m, n)
  // Sizes of the last solve whose problem passed validation (-1: none): only then may an Unchanged
  // hint skip the checks of H and A.
  Eigen::Index valid_n_ = -1, valid_m_ = -1;
};

}  // namespace telewalk::qp
