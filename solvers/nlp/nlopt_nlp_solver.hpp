#pragma once
/// @file nlopt_nlp_solver.hpp
/// NLopt's SLSQP (LD_SLSQP) as an NLP backend: equality rows as one equality mconstraint, each finite
/// side of the other rows as one inequality, dense constraint gradients built from the sparse
/// Jacobian on every call (SLSQP is dense itself). SLSQP keeps its own BFGS Hessian (the problem's is
/// not used) and returns no multipliers: they are estimated at the final x from the linearisation
/// (qp::estimateMultipliers on the active rows and bounds), so the residual check is the same as for
/// the other backends. Allocates; a reference backend, not for the control loop.

#include "solvers/nlp/nlp_solver.hpp"

#include <optional>

namespace telewalk::nlp {

class NloptSlsqpNlpSolver final : public NlpSolver {
 public:
  struct Options {
    int max_iterations = 2000;  ///< NLopt maxeval (function evaluations)
    double time_limit_s = std::numeric_limits<double>::infinity();  ///< NLopt maxtime
    double tolerance = 1e-6;
    double constraint_violation_tolerance = 1e-6;
    double ftol_rel = 1e-14;               ///< NLopt ftol_rel
    double xtol_rel = 1e-12;               ///< NLopt xtol_rel
    double constraint_tolerance = 1e-10;   ///< NLopt per-constraint tolerance
    double active_tolerance = 1e-7;        ///< a row or bound counts active for the multiplier estimate

    /// Keys: the four common ones, ftol_rel, xtol_rel, constraint_tolerance, active_tolerance.
    static std::optional<Options> fromSettings(const SolverSettings& settings, std::string* error);
  };

  NloptSlsqpNlpSolver();
  explicit NloptSlsqpNlpSolver(const Options& options);

  std::string_view name() const override { return "nlopt-slsqp"; }
  std::string libraryVersion() const override;

 protected:
  void solveImpl(NlpProblem& problem, const NlpStructure& s, bool multipliers_given, NlpResult& result) override;
  const NlpCommonOptions& common() const override { return common_; }

 private:
  Options options_;
  NlpCommonOptions common_;
};

}  // namespace telewalk::nlp
