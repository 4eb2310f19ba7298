#pragma once
/// @file ipopt_outcome.hpp
/// What an Ipopt return means, shared by the QP and the NLP backends. Internal to telewalk_solvers
/// (includes Ipopt's headers).

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpTNLP.hpp>

#include <string>

namespace telewalk::qp {

enum class IpoptOutcome { Solved, MaxIterations, TimeLimit, Infeasible, Diverging, Failed };

struct IpoptRun {
  IpoptOutcome outcome = IpoptOutcome::Failed;
  std::string message;  ///< "ipopt: ..."
};

/// SUCCESS and STOP_AT_ACCEPTABLE_POINT are Solved (the project's residuals decide), MAXITER_EXCEEDED,
/// CPUTIME_EXCEEDED, LOCAL_INFEASIBILITY and DIVERGING_ITERATES their own outcome, the rest Failed
/// with both codes in the message.
IpoptRun ipoptOutcome(Ipopt::SolverReturn status, Ipopt::ApplicationReturnStatus app_status);

}  // namespace telewalk::qp
