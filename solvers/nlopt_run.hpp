#pragma once
/// @file nlopt_run.hpp
/// The part of an NLopt SLSQP solve the QP and the NLP backends share: the stopping options, the
/// call, and what its result code means. Internal to telewalk_solvers (includes NLopt's header).

#include <nlopt.hpp>

#include <string>
#include <vector>

namespace telewalk::qp {

/// How a run ended. Converged includes ROUNDOFF_LIMITED (often still a good point: the project's
/// residual check decides).
enum class NloptOutcome { Converged, MaxEvaluations, MaxTime, Failed };

struct NloptRun {
  NloptOutcome outcome = NloptOutcome::Failed;
  std::string message;  ///< "nlopt-slsqp: ..." with the result code
};

/// Sets ftol_rel, xtol_rel, maxeval and (when finite) maxtime on `opt`, runs opt.optimize(x, f);
/// exceptions other than roundoff_limited become Failed with their text in the message.
NloptRun runNlopt(nlopt::opt& opt, std::vector<double>& x, double& f, double ftol_rel, double xtol_rel,
                  int max_evaluations, double time_limit_s);

}  // namespace telewalk::qp
