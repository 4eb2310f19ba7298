#pragma once
/// @file empty_qp.hpp
/// A QP with no variable (n = 0), for the backends whose libraries refuse one (Ceres aborts on a
/// parameter block of size 0, NLopt fails with "NULL args"): A x = 0, so only the row bounds decide.
#include <string>

#include "solvers/qp_problem.hpp"

namespace telewalk::qp {

/// Fills `result` for a problem with numVariables() == 0: Solved when lbA <= 0 <= ubA for every row,
/// else Infeasible. `backend` prefixes the message.
inline void solveEmptyQp(const QpProblem& p, QpResult& result, const char* backend) {
  const Eigen::Index m = p.numConstraints();
  bool feasible = true;
  for (Eigen::Index i = 0; i < m; ++i) feasible = feasible && p.lbA(i) <= 0.0 && p.ubA(i) >= 0.0;
  result.x.resize(0);
  result.y_A.setZero(m);
  result.y_bounds.resize(0);
  result.iterations = 0;
  result.status = feasible ? QpStatus::Solved : QpStatus::Infeasible;
  result.message = std::string(backend) + (feasible ? ": no variables (trivial problem)" : ": no variables and a row needs A x != 0");
}

}  // namespace telewalk::qp
