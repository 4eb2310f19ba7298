#include "solvers/nlp/nlp_solver.hpp"

#include <chrono>
#include <cstdio>
#include <exception>

namespace telewalk::nlp {

void NlpCommonOptions::read(SettingsReader& reader) {
  const double inf = std::numeric_limits<double>::infinity();
  reader.read("max_iterations", max_iterations, 1, 100'000'000);
  reader.read("time_limit_s", time_limit_s, 1e-9, inf);
  reader.read("tolerance", tolerance, 1e-15, 1.0);
  reader.read("constraint_violation_tolerance", constraint_violation_tolerance, 1e-15, 1.0);
}

namespace {

std::string checkGuess(const NlpInitialGuess& guess, int n, int m) {
  char buffer[160];
  if (guess.x == nullptr) return "no initial x given";
  if (guess.x->size() != n) {
    std::snprintf(buffer, sizeof(buffer), "initial x has size %d, expected %d", static_cast<int>(guess.x->size()), n);
    return buffer;
  }
  if (!guess.x->allFinite()) return "initial x has a NaN or Inf entry";
  if (guess.y_g != nullptr && (guess.y_g->size() != m || !guess.y_g->allFinite())) {
    std::snprintf(buffer, sizeof(buffer), "initial y_g: size %d (expected %d) or a NaN/Inf entry",
                  static_cast<int>(guess.y_g->size()), m);
    return buffer;
  }
  if (guess.y_x != nullptr && (guess.y_x->size() != n || !guess.y_x->allFinite())) {
    std::snprintf(buffer, sizeof(buffer), "initial y_x: size %d (expected %d) or a NaN/Inf entry",
                  static_cast<int>(guess.y_x->size()), n);
    return buffer;
  }
  return {};
}

}  // namespace

const NlpResult& NlpSolver::solve(NlpProblem& problem, const NlpInitialGuess& guess) {
  const auto start = std::chrono::steady_clock::now();
  NlpResult& r = result_;
  if (r.message.capacity() < 256) r.message.reserve(256);
  r.iterations = 0;
  r.qp_iterations = -1;
  const auto finish = [&] {
    r.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return std::cref(r);
  };
  std::string reason = readStructure(problem, structure_);
  if (reason.empty()) reason = checkGuess(guess, structure_.n(), structure_.m());
  if (!reason.empty()) {
    r.status = NlpStatus::InvalidInput;
    r.message = "invalid input: " + reason;
    r.objective = std::numeric_limits<double>::quiet_NaN();
    r.residuals = r.relative_residuals = NlpResiduals{};
    return finish();
  }
  const NlpStructure& s = structure_;
  const int n = s.n(), m = s.m();
  if (r.x.size() != n) r.x.setZero(n);
  if (r.y_x.size() != n) r.y_x.setZero(n);
  if (r.y_g.size() != m) r.y_g.setZero(m);
  for (int j = 0; j < n; ++j) r.x(j) = std::min(std::max((*guess.x)(j), s.x_lower(j)), s.x_upper(j));
  if (guess.y_g != nullptr) r.y_g = *guess.y_g;
  else r.y_g.setZero();
  if (guess.y_x != nullptr) r.y_x = *guess.y_x;
  else r.y_x.setZero();
  try {
    solveImpl(problem, s, guess.y_g != nullptr || guess.y_x != nullptr, r);
  } catch (const std::exception& e) {
    r.status = NlpStatus::NumericalFailure;
    r.message = std::string(name()) + ": exception: " + e.what();
  }
  bool evaluated = false;
  try {
    evaluated = computeNlpResiduals(problem, s, r.x, r.y_g, r.y_x, residual_work_, r.residuals, r.relative_residuals,
                                    r.objective);
  } catch (const std::exception& e) {
    r.residuals = r.relative_residuals = NlpResiduals{};
    if (r.status == NlpStatus::Solved) r.message = std::string(name()) + ": exception in the residual pass: " + e.what();
    if (r.status == NlpStatus::Solved) r.status = NlpStatus::NumericalFailure;
  }
  if (r.status == NlpStatus::Solved) {
    const NlpCommonOptions& o = common();
    const NlpResiduals& rel = r.relative_residuals;
    if (!evaluated || !(rel.constraint_violation <= o.constraint_violation_tolerance &&
                        rel.bound_violation <= o.constraint_violation_tolerance && rel.stationarity <= o.tolerance &&
                        rel.complementarity <= o.tolerance)) {
      char buffer[320];
      std::snprintf(buffer, sizeof(buffer),
                    "%.*s reported solved but the residual check failed: relative constraint violation %.3g, "
                    "bound violation %.3g (tol %.3g), stationarity %.3g, complementarity %.3g (tol %.3g)",
                    static_cast<int>(name().size()), name().data(), rel.constraint_violation, rel.bound_violation,
                    o.constraint_violation_tolerance, rel.stationarity, rel.complementarity, o.tolerance);
      r.status = NlpStatus::NumericalFailure;
      r.message = buffer;
    }
  }
  return finish();
}

}  // namespace telewalk::nlp
