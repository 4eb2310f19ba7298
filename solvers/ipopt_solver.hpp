#pragma once
/// @file ipopt_solver.hpp
/// Ipopt (interior point, via its TNLP interface) as a QP backend. The Hessian is declared constant
/// (hessian_constant), the rows linear (jac_c_constant / jac_d_constant), the variable bounds are
/// Ipopt bounds. bound_relax_factor defaults to 0 so that bounds hold exactly (Ipopt's own default
/// 1e-8 relaxes them). Multipliers: y_A = Ipopt's lambda, y_bounds = z_U - z_L (the project's
/// convention). No warm start (an interior point method restarts from the interior anyway).

#include "solvers/qp_solver.hpp"

#include <memory>
#include <optional>

namespace telewalk::qp {

class IpoptSolver final : public QpSolver {
 public:
  struct Options {
    int max_iterations = 3000;       ///< Ipopt max_iter
    double time_limit_s = std::numeric_limits<double>::infinity();  ///< Ipopt max_cpu_time if finite
    double primal_tolerance = 1e-6;  ///< acceptance (see CommonOptions)
    double dual_tolerance = 1e-6;
    double gap_tolerance = 1e-6;
    double tol = 1e-9;               ///< Ipopt "tol" (its scaled NLP error)
    double bound_relax_factor = 0.0; ///< Ipopt bound_relax_factor
    int print_level = 0;             ///< Ipopt print_level (0..12)
    std::string linear_solver = "mumps";  ///< Ipopt linear_solver (Debian ships MUMPS)

    /// Keys: the five common ones, tol, bound_relax_factor, print_level, linear_solver.
    static std::optional<Options> fromSettings(const SolverSettings& settings, std::string* error);
  };

  IpoptSolver();
  explicit IpoptSolver(const Options& options);
  ~IpoptSolver() override;

  std::string_view name() const override { return "ipopt"; }
  std::string libraryVersion() const override;
  void reserve(Eigen::Index n, Eigen::Index m) override;
  void resetWarmStart() override {}
  bool supportsWarmStart() const override { return false; }

 protected:
  void solveImpl(const QpProblem& problem, QpResult& result) override;
  const CommonOptions& common() const override { return common_; }

 private:
  struct Impl;
  Options options_;
  CommonOptions common_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace telewalk::qp
