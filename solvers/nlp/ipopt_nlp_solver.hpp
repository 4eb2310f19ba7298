#pragma once
/// @file ipopt_nlp_solver.hpp
/// Ipopt (Debian's coinor-libipopt, MUMPS) as an NLP backend, through its TNLP interface. Hessian:
/// the problem's exact one when it gives it, else its Gauss-Newton matrix when it gives residuals,
/// else Ipopt's limited-memory quasi-Newton (setting hessian = "limited-memory" forces that).
/// Multipliers: y_g = Ipopt's lambda, y_x = z_U - z_L. Warm start (warm_start = true and the caller
/// gave multipliers): Ipopt's warm_start_init_point with lambda = y_g, z_L = max(-y_x, 0),
/// z_U = max(y_x, 0). Ipopt 3.11 has no wall-clock limit: time_limit_s is its max_cpu_time.

#include "solvers/nlp/nlp_solver.hpp"

#include <memory>
#include <optional>

namespace telewalk::nlp {

class IpoptNlpSolver final : public NlpSolver {
 public:
  struct Options {
    int max_iterations = 3000;  ///< Ipopt max_iter
    double time_limit_s = std::numeric_limits<double>::infinity();
    double tolerance = 1e-6;
    double constraint_violation_tolerance = 1e-6;
    double tol = 1e-8;                   ///< Ipopt tol (its scaled NLP error)
    std::string hessian = "auto";        ///< auto (exact, else Gauss-Newton, else limited-memory), limited-memory
    std::string mu_strategy = "adaptive";
    /// Ipopt bound_relax_factor: 0 (as on the QP side) so that bounds hold exactly; Ipopt's 1e-8 relaxes
    /// them and projects the final x back, which moves the gradient off stationarity at an active bound.
    double bound_relax_factor = 0.0;
    int print_level = 0;
    std::string linear_solver = "mumps";
    bool warm_start = true;              ///< use the caller's multipliers (warm_start_init_point)

    /// Keys: the four common ones, tol, hessian, mu_strategy, bound_relax_factor, print_level,
    /// linear_solver, warm_start.
    static std::optional<Options> fromSettings(const SolverSettings& settings, std::string* error);
  };

  IpoptNlpSolver();
  explicit IpoptNlpSolver(const Options& options);
  ~IpoptNlpSolver() override;

  std::string_view name() const override { return "ipopt"; }
  std::string libraryVersion() const override;

 protected:
  void solveImpl(NlpProblem& problem, const NlpStructure& s, bool multipliers_given, NlpResult& result) override;
  const NlpCommonOptions& common() const override { return common_; }

 private:
  struct Impl;
  Options options_;
  NlpCommonOptions common_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace telewalk::nlp
