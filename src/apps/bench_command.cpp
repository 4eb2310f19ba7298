// telewalk bench solvers --problems DIR [--solvers a,b,c] [--json | --format text|csv|json|md] [--report DIR [--force]] [--limit N]
// Replays a folder of QPs (a `telewalk walk --record-qp` recording, or any folder of Maros-Meszaros
// .mat files) through each backend, twice: cold (resetWarmStart() before every solve) and warm (one
// solver object solving the files in order, as the controller does). Per backend and mode: success
// rate, residuals (primal, dual, gap: worst and median over all problems), objective error against
// the most accurate result of any run (relative: |f - f_ref| / max(1, |f_ref|), over the solved
// problems), iterations, solve time p50/p90/p99/max (QpResult::solve_time_s). Progress on stderr.
// In the field's conventions (qpbenchmark): success rates at the tolerance profiles "default"
// (1e-6) and "high" (1e-9), where a solve succeeds when the backend did not give up (Solved, or a
// "solved" that failed the backend's own tolerance) and the project's relative primal, dual and gap
// residuals are each <= the profile's tolerance; and the shifted geometric mean of the solve time
// (shift 10 us) over all problems, an unsuccessful solve (default profile) counting as 1 s. A
// `--record-qp` folder with wbqp/ and mpc/ streams is benchmarked stream by stream. The report
// names the CPU model and each backend's library version. As qpbenchmark reports it, the shifted
// geometric mean is also normalised to the best backend of the same mode (1.0 for the best) and the rows
// of each mode are sorted by it. --format text|csv|json|md chooses stdout's form (--json = json);
// --report DIR must be empty or new unless --force.
// The warm pass passes the change hints a controller passes (qp::QpDataChange): H and A each
// Unchanged when bit-identical to the previous file's (the DCM MPC's constant H; its A between contact
// changes), else H Changed and A Unknown (the backend compares A row by row and keeps the working-set
// rows that did not change, as after the MPC's row rebuilds). The equality is decided from the files
// before the timed solves. --no-hints replays without them (Unknown: the backend compares).
// --repeat R solves every problem R times and keeps the fastest time: R solver objects in lockstep, each
// given the same sequence, so each of the R solves of a problem starts from the same warm-start state
// (checked: their statuses, iterations and objectives must agree). The spread it removes is the
// machine's, not the solver's: before the passes the bench measures how often the CPU it runs on is taken
// away (gaps in a spinning clock read), printed as "machine interruptions", and the single-shot
// percentiles are reported beside the fastest-of-R ones, and the R runs' shifted geometric means (the i-th
// solve of every problem, i = 1..R) as benchmark repetitions are summarised: mean, median, standard
// deviation and coefficient of variation.
// Exit code 0 when every file was read (whatever the statuses), 2 on bad input.
//
// telewalk bench nlp --problems DIR [--solvers a,b] [--json]
// Replays a folder of recorded NLPs (solvers/nlp/nlp_recording.hpp: family, parameters, initial
// guess) through each NLP backend, one solver object per backend solving the records in order (its
// warm start is the record's guess; the SQP also keeps its QP working set). Per backend, with the same
// conventions as `bench solvers`: success at the profiles "default" (1e-6) and "high" (1e-9) (the
// backend did not give up, Solved or a "solved" that failed the residual check, and each of the
// project's relative residuals, violations, stationarity and complementarity, is within the profile),
// the shifted geometric mean of the solve time (shift 10 us, a failure at the default profile counting
// as 1 s), time p50 / p99, iterations, and the objective against Ipopt's on the same record
// (|f - f_ipopt| / max(1, |f_ipopt|) <= 1e-6, over the records Ipopt solved). Library versions and
// the CPU are printed. Exit code 0 when every record was read, 2 on bad input.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "apps/cli_errors.hpp"
#include "apps/commands.hpp"
#include "runtime/deploy_bundle.hpp"
#include "apps/machine_interruptions.hpp"
#include "apps/output_folder.hpp"
#include "control/reduced/centroidal_mpc_problem.hpp"
#include "io/json_writer.hpp"
#include "solvers/nlp/nlp_recording.hpp"
#include "solvers/nlp/nlp_solver.hpp"
#include "solvers/qp_recording.hpp"
#include "solvers/registry.hpp"

namespace telewalk::apps {

namespace {

struct SolveRecord {
  qp::QpStatus status = qp::QpStatus::NotSolved;
  qp::QpResiduals residuals, relative;
  double objective = 0, time_s = 0;  // time_s: the fastest of --repeat solves
  double first_time_s = 0;            // the first solve's time (single shot)
  std::vector<double> repeat_times_s;  // each of the --repeat solves' times, in order (R > 1)
  int iterations = 0;
};

struct Pass {
  std::string solver, mode;  // mode: "cold" or "warm"
  std::vector<SolveRecord> solves;
  long repeat_mismatches = 0;  // problems whose --repeat solves disagreed (status, iterations, objective)
};

struct Stat {
  double worst = 0, median = 0;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

Stat worstMedian(const std::vector<double>& v) {
  Stat s;
  if (v.empty()) return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  s.worst = *std::max_element(v.begin(), v.end());
  s.median = quantile(v, 0.5);
  return s;
}

struct PassSummary {
  std::string solver, mode;
  long problems = 0, solved = 0;
  Stat primal, dual, gap, objective_error;
  double iterations_median = 0, iterations_max = 0;
  double p50_us = 0, p90_us = 0, p99_us = 0, max_us = 0;
  double single_p50_us = 0, single_p99_us = 0;  // of the first solve of each problem
  long success_default = 0, success_high = 0;  // profiles 1e-6 and 1e-9
  double sgm_us = 0;                           // shifted geometric mean, shift 10 us
  double sgm_normalised = 1;                   // sgm_us over the best backend's of the same mode (qpbenchmark)
  // --repeat R: the shifted geometric mean of each of the R runs (the i-th solve of every problem),
  // summarised as benchmark repetitions are: mean, median, standard deviation, coefficient of variation.
  double repeat_sgm_mean_us = 0, repeat_sgm_median_us = 0, repeat_sgm_stddev_us = 0, repeat_sgm_cv = 0;
  long repeat_mismatches = 0;
  std::vector<std::pair<std::string, long>> failures;  // status -> count
};

constexpr double kProfileDefault = 1e-6, kProfileHigh = 1e-9;
constexpr double kSgmShiftUs = 10.0, kFailurePenaltyUs = 1e6;

// Success at a tolerance profile: the backend did not give up, and the project's relative
// residuals meet the profile.
bool succeeds(const SolveRecord& r, double tolerance) {
  const bool converged = r.status == qp::QpStatus::Solved || r.status == qp::QpStatus::NumericalFailure;
  return converged && r.relative.primal <= tolerance && r.relative.dual <= tolerance && r.relative.gap <= tolerance;
}

class Progress {
 public:
  Progress(std::string label, std::size_t total, std::string command = "bench solvers")
      : label_(std::move(label)), command_(std::move(command)), total_(total), tty_(isatty(2) != 0) {
    t0_ = std::chrono::steady_clock::now();
  }
  void update(std::size_t done) {
    if (!tty_) return;
    const std::size_t step = std::max<std::size_t>(1, total_ / 50);
    if (done % step != 0 && done != total_) return;
    const int width = 30;
    const int filled = static_cast<int>(width * done / std::max<std::size_t>(1, total_));
    fmt::print(stderr, "\r{:<24} [{}{}] {}/{}", label_, std::string(filled, '#'), std::string(width - filled, '.'), done,
               total_);
    std::fflush(stderr);
  }
  void finish() {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    if (tty_) fmt::print(stderr, "\r\033[K");
    fmt::print(stderr, "{}: {} done ({} problems, {:.1f} s)\n", command_, label_, total_, s);
  }

 private:
  std::string label_, command_;
  std::size_t total_;
  bool tty_;
  std::chrono::steady_clock::time_point t0_;
};

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string sci(double v) { return std::isfinite(v) ? fmt::format("{:.1e}", v) : (std::isnan(v) ? "-" : "inf"); }
std::string us(double v) { return std::isfinite(v) ? fmt::format("{:.1f}", v) : "-"; }

struct BenchArgs {
  std::string problems, solvers, report, format = "text";
  bool json = false;
  bool no_hints = false, force = false;
  long limit = 0;
  int repeat = 1;
};

// One more `status` in a list of (status, count) kept in first-seen order.
void countStatus(std::vector<std::pair<std::string, long>>& counts, const std::string& status) {
  auto it = std::find_if(counts.begin(), counts.end(), [&](const auto& c) { return c.first == status; });
  if (it == counts.end()) counts.emplace_back(status, 1);
  else ++it->second;
}

double accuracy(const SolveRecord& r) {
  return std::max({r.residuals.primal, r.residuals.dual, r.residuals.gap});
}

// Shifted geometric mean of solve times [us] (shift 10 us), an unsuccessful solve counted as 1 s.
double shiftedGeometricMeanUs(const std::vector<double>& times_us, const std::vector<bool>& succeeded) {
  if (times_us.empty()) return 0.0;
  double log_sum = 0;
  for (std::size_t k = 0; k < times_us.size(); ++k)
    log_sum += std::log((succeeded[k] ? times_us[k] : kFailurePenaltyUs) + kSgmShiftUs);
  return std::exp(log_sum / static_cast<double>(times_us.size())) - kSgmShiftUs;
}

// Each mode's backends against the best of that mode, then the rows of each mode from the best down.
void normaliseAndSort(std::vector<PassSummary>& sums) {
  for (PassSummary& s : sums) {
    double best = std::numeric_limits<double>::infinity();
    for (const PassSummary& o : sums)
      if (o.mode == s.mode) best = std::min(best, o.sgm_us);
    s.sgm_normalised = best > 0 ? s.sgm_us / best : (s.sgm_us > 0 ? std::numeric_limits<double>::infinity() : 1.0);
  }
  std::stable_sort(sums.begin(), sums.end(), [](const PassSummary& a, const PassSummary& b) {
    if (a.mode != b.mode) return a.mode < b.mode;  // "cold" before "warm"
    return a.sgm_normalised < b.sgm_normalised;
  });
}

std::vector<PassSummary> summarize(const std::vector<Pass>& passes, std::size_t n_problems) {
  // The most accurate solved result of any pass, per problem.
  std::vector<double> ref(n_problems, std::numeric_limits<double>::quiet_NaN());
  std::vector<double> best(n_problems, std::numeric_limits<double>::infinity());
  for (const auto& p : passes) {
    for (std::size_t k = 0; k < n_problems; ++k) {
      const auto& r = p.solves[k];
      if (r.status == qp::QpStatus::Solved && accuracy(r) < best[k]) {
        best[k] = accuracy(r);
        ref[k] = r.objective;
      }
    }
  }
  std::vector<PassSummary> out;
  for (const auto& p : passes) {
    PassSummary s;
    s.solver = p.solver;
    s.mode = p.mode;
    s.problems = static_cast<long>(n_problems);
    std::vector<double> pr, du, ga, oe, it, t, t1;
    std::vector<bool> ok_default;
    for (std::size_t k = 0; k < n_problems; ++k) {
      const auto& r = p.solves[k];
      t1.push_back(r.first_time_s * 1e6);
      pr.push_back(r.residuals.primal);
      du.push_back(r.residuals.dual);
      ga.push_back(r.residuals.gap);
      it.push_back(r.iterations);
      t.push_back(r.time_s * 1e6);
      const bool ok = succeeds(r, kProfileDefault);
      ok_default.push_back(ok);
      s.success_default += ok ? 1 : 0;
      s.success_high += succeeds(r, kProfileHigh) ? 1 : 0;
      if (r.status == qp::QpStatus::Solved) {
        ++s.solved;
        if (std::isfinite(ref[k])) oe.push_back(std::abs(r.objective - ref[k]) / std::max(1.0, std::abs(ref[k])));
      } else {
        countStatus(s.failures, std::string(qp::toString(r.status)));
      }
    }
    s.primal = worstMedian(pr);
    s.dual = worstMedian(du);
    s.gap = worstMedian(ga);
    s.objective_error = worstMedian(oe);
    s.iterations_median = quantile(it, 0.5);
    s.iterations_max = it.empty() ? 0 : *std::max_element(it.begin(), it.end());
    s.p50_us = quantile(t, 0.5);
    s.p90_us = quantile(t, 0.9);
    s.p99_us = quantile(t, 0.99);
    s.max_us = t.empty() ? 0 : *std::max_element(t.begin(), t.end());
    s.single_p50_us = quantile(t1, 0.5);
    s.single_p99_us = quantile(t1, 0.99);
    s.sgm_us = shiftedGeometricMeanUs(t, ok_default);
    s.repeat_mismatches = p.repeat_mismatches;
    const std::size_t repeats = p.solves.empty() ? 0 : p.solves.front().repeat_times_s.size();
    if (repeats > 1) {
      std::vector<double> run_sgm;  // one per repeat: the i-th solve of every problem
      for (std::size_t i = 0; i < repeats; ++i) {
        std::vector<double> ti;
        for (const SolveRecord& r : p.solves) ti.push_back(r.repeat_times_s[i] * 1e6);
        run_sgm.push_back(shiftedGeometricMeanUs(ti, ok_default));
      }
      double mean = 0;
      for (double v : run_sgm) mean += v / static_cast<double>(repeats);
      double var = 0;
      for (double v : run_sgm) var += (v - mean) * (v - mean) / static_cast<double>(repeats - 1);
      std::vector<double> sorted = run_sgm;
      std::sort(sorted.begin(), sorted.end());
      s.repeat_sgm_mean_us = mean;
      s.repeat_sgm_median_us = repeats % 2 ? sorted[repeats / 2] : 0.5 * (sorted[repeats / 2 - 1] + sorted[repeats / 2]);
      s.repeat_sgm_stddev_us = std::sqrt(var);
      s.repeat_sgm_cv = mean > 0 ? s.repeat_sgm_stddev_us / mean : 0.0;
    }
    out.push_back(std::move(s));
  }
  normaliseAndSort(out);
  return out;
}

std::string failuresText(const PassSummary& s) {
  std::string out;
  for (const auto& [name, count] : s.failures) out += fmt::format("{}{} {}", out.empty() ? "" : ", ", count, name);
  return out.empty() ? "-" : out;
}

std::string ratio(double v) { return std::isfinite(v) ? fmt::format("{:.1f}", v) : "inf"; }

// The --repeat R spread of one row: "mean / median us, stddev us, CV %" of the R runs' shifted geometric means.
std::string repeatSpreadText(const PassSummary& s) {
  return fmt::format("{} / {} us, sd {} us, CV {:.1f} %", us(s.repeat_sgm_mean_us), us(s.repeat_sgm_median_us),
                     us(s.repeat_sgm_stddev_us), 100.0 * s.repeat_sgm_cv);
}

std::string markdownTable(const std::vector<PassSummary>& sums, int repeat) {
  std::string out = fmt::format(
      "| solver | mode | shifted geo. mean (normalised) | shifted geo. mean (us) |{} solved | success 1e-6 / 1e-9 | primal "
      "worst / median | dual worst / median | gap worst / median | objective error worst / median | iterations "
      "median / max | time p50 / p90 / p99 / max (us) | failures |\n"
      "|---|---|---|---|{}---|---|---|---|---|---|---|---|---|\n",
      repeat > 1 ? fmt::format(" {} runs: mean / median, sd, CV |", repeat) : "", repeat > 1 ? "---|" : "");
  for (const auto& s : sums) {
    const double np = static_cast<double>(std::max(1L, s.problems));
    out += fmt::format("| {} | {} | {} | {} |{} {}/{} ({:.1f} %) | {:.1f} % / {:.1f} % | {} / {} | {} / {} | {} / {} | {} / {} "
                       "| {:.0f} / {:.0f} | {} / {} / {} / {} | {} |\n",
                       s.solver, s.mode, ratio(s.sgm_normalised), us(s.sgm_us),
                       repeat > 1 ? " " + repeatSpreadText(s) + " |" : "", s.solved, s.problems,
                       100.0 * static_cast<double>(s.solved) / np, 100.0 * static_cast<double>(s.success_default) / np,
                       100.0 * static_cast<double>(s.success_high) / np, sci(s.primal.worst), sci(s.primal.median),
                       sci(s.dual.worst), sci(s.dual.median), sci(s.gap.worst), sci(s.gap.median),
                       sci(s.objective_error.worst), sci(s.objective_error.median), s.iterations_median,
                       s.iterations_max, us(s.p50_us), us(s.p90_us), us(s.p99_us), us(s.max_us), failuresText(s));
  }
  return out;
}

// One stream of problems: a folder's own .mat files ("wbqp" for a --record-qp folder) or its mpc/.
struct BenchSet {
  std::string label, folder;
  std::vector<std::string> files;
  std::vector<Pass> passes;
  std::vector<PassSummary> sums;  // sorted: per mode, from the best shifted geometric mean down
};

struct Environment {
  std::string cpu;
  std::vector<std::pair<std::string, std::string>> libraries;  // backend -> library version
  int repeat = 1;
  MachineInterruptions interruptions;
};

std::string timesText(const Environment& env) {
  return env.repeat > 1 ? fmt::format("solve times: the fastest of {} lockstep solves of each problem (single-shot "
                                      "percentiles on the line below each table; the spread of the {} runs' shifted "
                                      "geometric means as mean / median, standard deviation, coefficient of variation)",
                                      env.repeat, env.repeat)
                        : std::string("solve times: one solve of each problem (single shot)");
}

std::string repeatLine(const PassSummary& s, int repeat) {
  return fmt::format("{} {}: single shot p50 {} us, p99 {} us; {} runs' shifted geo. mean {}; the {} solves of a problem "
                     "disagreed on {} of {}",
                     s.solver, s.mode, us(s.single_p50_us), us(s.single_p99_us), repeat, repeatSpreadText(s), repeat,
                     s.repeat_mismatches, s.problems);
}

void printText(const BenchSet& set, const Environment& env) {
  const auto& sums = set.sums;
  fmt::print("bench solvers: {} problems from {} ({})\n", sums.empty() ? 0 : sums.front().problems, set.folder, set.label);
  fmt::print("{:<12} {:<5} {:>6} {:>8} {:>9} {:>13} {:>17} {:>17} {:>17} {:>17} {:>9} {:>9} {:>9} {:>9} {:>9}  {}\n",
             "solver", "mode", "sgm x", "sgm us", "solved", "ok 1e-6/1e-9", "primal wst/med", "dual wst/med", "gap wst/med",
             "obj.err wst/med", "iter med", "p50 us", "p90 us", "p99 us", "max us", "failures");
  for (const auto& s : sums) {
    fmt::print("{:<12} {:<5} {:>6} {:>8} {:>9} {:>13} {:>17} {:>17} {:>17} {:>17} {:>9.0f} {:>9} {:>9} {:>9} {:>9}  {}\n",
               s.solver, s.mode, ratio(s.sgm_normalised), us(s.sgm_us), fmt::format("{}/{}", s.solved, s.problems),
               fmt::format("{}/{}", s.success_default, s.success_high), sci(s.primal.worst) + "/" + sci(s.primal.median),
               sci(s.dual.worst) + "/" + sci(s.dual.median), sci(s.gap.worst) + "/" + sci(s.gap.median),
               sci(s.objective_error.worst) + "/" + sci(s.objective_error.median), s.iterations_median, us(s.p50_us),
               us(s.p90_us), us(s.p99_us), us(s.max_us), failuresText(s));
  }
  if (env.repeat > 1)
    for (const auto& s : sums) fmt::print("  {}\n", repeatLine(s, env.repeat));
}

// --format csv: one row per stream, backend and mode (the report's per-solve data is solve_times.csv).
void printCsv(const std::vector<BenchSet>& sets, const Environment& env) {
  fmt::print("stream,solver,mode,problems,solved,success_1e-6,success_1e-9,shifted_geometric_mean_us,"
             "shifted_geometric_mean_normalised,repeat,repeat_sgm_mean_us,repeat_sgm_median_us,repeat_sgm_stddev_us,"
             "repeat_sgm_cv,p50_us,p90_us,p99_us,max_us,iterations_median,primal_worst,dual_worst,gap_worst,"
             "objective_error_worst,telewalk_version\n");
  auto num = [](double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(); };
  for (const BenchSet& set : sets)
    for (const auto& s : set.sums)
      fmt::print("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", set.label, s.solver, s.mode,
                 s.problems, s.solved, s.success_default, s.success_high, num(s.sgm_us), num(s.sgm_normalised), env.repeat,
                 env.repeat > 1 ? num(s.repeat_sgm_mean_us) : "", env.repeat > 1 ? num(s.repeat_sgm_median_us) : "",
                 env.repeat > 1 ? num(s.repeat_sgm_stddev_us) : "", env.repeat > 1 ? num(s.repeat_sgm_cv) : "",
                 num(s.p50_us), num(s.p90_us), num(s.p99_us), num(s.max_us), num(s.iterations_median),
                 num(s.primal.worst), num(s.dual.worst), num(s.gap.worst), num(s.objective_error.worst),
                 runtime::telewalkVersion());
}

// --format md: the report's tables, for pasting.
void printMarkdown(const std::vector<BenchSet>& sets, const Environment& env) {
  fmt::print("CPU: {}; telewalk {}; {}.\n\n", env.cpu, runtime::telewalkVersion(), timesText(env));
  for (const BenchSet& set : sets) {
    fmt::print("### {} ({} problems from `{}`)\n\n{}", set.label, set.files.size(), set.folder,
               markdownTable(set.sums, env.repeat));
    if (env.repeat > 1) {
      fmt::print("\n");
      for (const auto& s : set.sums) fmt::print("- {}\n", repeatLine(s, env.repeat));
    }
    fmt::print("\n");
  }
}

// `report_error`: why --report could not be written (empty: it was, or none was asked for).
void writeJson(const std::vector<BenchSet>& sets, const Environment& env, const std::string& report_error) {
  io::JsonWriter w;
  auto stat = [&](const char* key, const Stat& s) {
    w.key(key);
    w.beginObject();
    w.field("worst", s.worst);
    w.field("median", s.median);
    w.endObject();
  };
  w.beginObject();
  w.field("telewalk_version", runtime::telewalkVersion());
  w.field("cpu", env.cpu);
  w.field("repeat", static_cast<long>(env.repeat));
  if (!report_error.empty()) w.field("report_error", report_error);
  writeJson(w, env.interruptions);
  w.key("libraries");
  w.beginObject();
  for (const auto& [name, version] : env.libraries) w.field(name, version);
  w.endObject();
  w.key("sets");
  w.beginArray();
  for (const BenchSet& set : sets) {
    const auto& sums = set.sums;
    w.beginObject();
    w.field("stream", set.label);
    w.field("problems_folder", set.folder);
    w.field("problems", sums.empty() ? 0L : sums.front().problems);
    w.key("results");  // per mode, from the best shifted geometric mean down
    w.beginArray();
    for (const PassSummary& s : sums) {
      w.beginObject();
      w.field("solver", s.solver);
      w.field("mode", s.mode);
      w.field("solved", s.solved);
      w.field("success_rate", static_cast<double>(s.solved) / std::max(1L, s.problems));
      w.key("success_rate_by_profile");
      w.beginObject();
      w.field("default_1e-6", static_cast<double>(s.success_default) / std::max(1L, s.problems));
      w.field("high_1e-9", static_cast<double>(s.success_high) / std::max(1L, s.problems));
      w.endObject();
      w.field("shifted_geometric_mean_us", s.sgm_us);
      w.field("shifted_geometric_mean_normalised", s.sgm_normalised);
      if (env.repeat > 1) {
        w.key("repeat_shifted_geometric_mean_us");
        w.beginObject();
        w.field("mean", s.repeat_sgm_mean_us);
        w.field("median", s.repeat_sgm_median_us);
        w.field("stddev", s.repeat_sgm_stddev_us);
        w.field("cv", s.repeat_sgm_cv);
        w.endObject();
      }
      stat("primal_residual", s.primal);
      stat("dual_residual", s.dual);
      stat("gap", s.gap);
      stat("objective_error", s.objective_error);
      w.field("iterations_median", s.iterations_median);
      w.field("iterations_max", s.iterations_max);
      w.key("solve_time_us");
      w.beginObject();
      w.field("p50", s.p50_us);
      w.field("p90", s.p90_us);
      w.field("p99", s.p99_us);
      w.field("max", s.max_us);
      w.endObject();
      w.key("single_shot_time_us");
      w.beginObject();
      w.field("p50", s.single_p50_us);
      w.field("p99", s.single_p99_us);
      w.endObject();
      w.field("repeat_mismatches", s.repeat_mismatches);
      w.key("failures");
      w.beginObject();
      for (const auto& [name, count] : s.failures) w.field(name, count);
      w.endObject();
      w.endObject();
    }
    w.endArray();
    w.endObject();
  }
  w.endArray();
  w.endObject();
  fmt::print("{}\n", w.str());
}

constexpr const char* kPlotScript = R"PY(# Written by `telewalk bench solvers --report`: plots from solve_times.csv.
import csv, sys, collections
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
rows = list(csv.DictReader(open(sys.argv[1] + "/solve_times.csv")))
series = collections.OrderedDict()
for r in rows:
    series.setdefault(r["solver"] + " " + r["mode"], []).append((int(r["seq"]), float(r["time_us"])))
fig, ax = plt.subplots(figsize=(9, 4.5))
labels = list(series)
ax.boxplot([[t for _, t in series[k]] for k in labels], vert=False, whis=(1, 99), showfliers=True)
ax.set_yticks(range(1, len(labels) + 1))
ax.set_yticklabels(labels)
ax.set_xscale("log")
ax.set_xlabel("solve time [us] (box: quartiles, whiskers: p1-p99)")
ax.set_title("QP solve time per backend")
fig.tight_layout()
fig.savefig(sys.argv[1] + "/solve_time_distribution.png", dpi=110)
fig, ax = plt.subplots(figsize=(9, 4.5))
for k in labels:
    s = sorted(series[k])
    ax.plot([a for a, _ in s], [b for _, b in s], lw=0.6, label=k)
ax.set_yscale("log")
ax.set_xlabel("QP (sequence number)")
ax.set_ylabel("solve time [us]")
ax.set_title("Solve time over the recorded sequence")
ax.legend(fontsize=7, ncol=2)
fig.tight_layout()
fig.savefig(sys.argv[1] + "/solve_time_over_run.png", dpi=110)
)PY";

void writeReport(const std::string& dir, const std::vector<BenchSet>& sets, const Environment& env,
                 const std::string& command) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  std::ofstream md(fs::path(dir) / "report.md");
  md << "# QP solver comparison\n\n";
  md << fmt::format("Command: `{}`\n\ntelewalk {}; CPU: {}\n\nLibraries: ", command, runtime::telewalkVersion(), env.cpu);
  for (std::size_t k = 0; k < env.libraries.size(); ++k)
    md << (k ? ", " : "") << env.libraries[k].first << " = " << env.libraries[k].second;
  md << "\n\nEvery backend cold (warm start reset before each solve) and warm (one solver object, the problems in "
        "order). Residuals are the project's (`computeResiduals`), infinity norms; success at a profile: the backend "
        "did not give up and the relative primal, dual and gap residuals are each <= 1e-6 (default) or 1e-9 (high). "
        "Shifted geometric mean of the solve time: shift 10 us, an unsuccessful solve counts as 1 s; normalised, it is "
        "divided by the best backend's of the same mode (1.0 is the best; the rows of each mode from the best down, as "
        "qpbenchmark reports). Objective error "
        "is relative to the most accurate solved result of any run on the same problem (|f - f_ref| / max(1, "
        "|f_ref|)). Times are `QpResult::solve_time_s` of one run on this machine.\n\n";
  md << fmt::format("{}.\n\nMachine interruptions (measured before the passes): {}.\n\n", timesText(env),
                    describe(env.interruptions));
  for (const BenchSet& set : sets) {
    const fs::path sub = sets.size() > 1 ? fs::path(dir) / set.label : fs::path(dir);
    fs::create_directories(sub);
    {
      std::ofstream csv(sub / "solve_times.csv");
      csv << "solver,mode,seq,file,status,iterations,time_us,single_shot_us,primal,dual,gap,objective\n";
      for (const auto& p : set.passes)
        for (std::size_t k = 0; k < p.solves.size(); ++k) {
          const auto& r = p.solves[k];
          csv << fmt::format("{},{},{},{},{},{},{:.3f},{:.3f},{:.3e},{:.3e},{:.3e},{:.17g}\n", p.solver, p.mode, k,
                             fs::path(set.files[k]).filename().string(), qp::toString(r.status), r.iterations,
                             r.time_s * 1e6, r.first_time_s * 1e6, r.residuals.primal, r.residuals.dual, r.residuals.gap, r.objective);
        }
    }
    std::ofstream(sub / "plot.py") << kPlotScript;
    const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}' > '{}' 2>&1", (sub / "plot.py").string(),
                                        sub.string(), (sub / "plot.log").string());
    const bool plotted = std::system(cmd.c_str()) == 0;
    const std::string rel = sets.size() > 1 ? set.label + "/" : "";
    md << fmt::format("## {} ({} problems from `{}`)\n\n", set.label, set.files.size(), set.folder);
    md << markdownTable(set.sums, env.repeat) << "\n";
    if (env.repeat > 1) {
      for (const PassSummary& s : set.sums) md << "- " << repeatLine(s, env.repeat) << "\n";
      md << "\n";
    }
    if (plotted) {
      md << fmt::format("![solve time distribution]({0}solve_time_distribution.png)\n\n"
                        "![solve time over the run]({0}solve_time_over_run.png)\n\n", rel);
    } else {
      md << "Plots not made (see plot.log; needs /usr/bin/python3 with matplotlib).\n\n";
    }
    md << fmt::format("Per-solve data: `{}solve_times.csv`.\n\n", rel);
  }
  md.flush();
  if (!md) throw std::runtime_error((fs::path(dir) / "report.md").string() + ": cannot write");
}

// The streams of a folder: its own .mat files, and mpc/ when a --record-qp run had the MPC on.
std::vector<BenchSet> findSets(const std::string& folder) {
  namespace fs = std::filesystem;
  std::vector<BenchSet> sets;
  const fs::path mpc = fs::path(folder) / "mpc";
  const bool has_mpc = fs::is_directory(mpc);
  const bool recorded = fs::exists(fs::path(folder) / "index.csv");
  if (recorded || !has_mpc) sets.push_back({recorded ? "wbqp" : "problems", folder, qp::listQpFiles(folder), {}, {}});
  if (has_mpc) sets.push_back({"mpc", mpc.string(), qp::listQpFiles(mpc.string()), {}, {}});
  return sets;
}

int runBenchSolvers(const BenchArgs& a, const std::string& command) {
  std::vector<std::string> names = a.solvers.empty() ? qp::registeredSolvers() : splitList(a.solvers);
  Environment env{runtime::cpuModel(), {}, a.repeat, {}};
  for (const auto& name : names) {
    try {
      env.libraries.emplace_back(name, qp::makeSolver(name)->libraryVersion());
    } catch (const std::exception& e) {
      reportError("bench solvers", fmt::format("error: {}{}", a.solvers.empty() ? "" : "--solvers: ", e.what()));
      return 2;
    }
  }
  if (!a.report.empty()) {  // before the work: a report that cannot be written is bad input
    if (const std::string why = checkFreshOutputFolder(a.report, a.force); !why.empty()) {
      reportError("bench solvers", fmt::format("error: --report {}", why));
      return 2;
    }
  }
  std::vector<BenchSet> sets;
  std::vector<std::vector<qp::RecordedQp>> problems;
  try {
    sets = findSets(a.problems);
    for (BenchSet& set : sets) {
      if (a.limit > 0 && static_cast<long>(set.files.size()) > a.limit) set.files.resize(static_cast<std::size_t>(a.limit));
      Progress progress("reading " + set.label, set.files.size());
      problems.emplace_back();
      for (std::size_t k = 0; k < set.files.size(); ++k) {
        problems.back().push_back(qp::readQpFile(set.files[k]));
        const std::string reason = problems.back().back().problem.validate();
        if (!reason.empty()) throw std::runtime_error(set.files[k] + ": not a valid problem: " + reason);
        progress.update(k + 1);
      }
      progress.finish();
    }
  } catch (const std::exception& e) {
    reportError("bench solvers", std::string("error: ") + e.what());
    return 2;
  }
  env.interruptions = measureInterruptions(0.5);
  for (std::size_t s = 0; s < sets.size(); ++s) {
    BenchSet& set = sets[s];
    // The hints of the warm pass, from the data (see the file comment).
    std::vector<qp::QpDataChange> hints(problems[s].size());
    for (std::size_t k = 1; k < problems[s].size() && !a.no_hints; ++k) {
      const qp::QpProblem& now = problems[s][k].problem;
      const qp::QpProblem& before = problems[s][k - 1].problem;
      auto same = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
        return x.rows() == y.rows() && x.cols() == y.cols() && x == y;
      };
      hints[k].hessian = same(now.H, before.H) ? qp::DataChange::Unchanged : qp::DataChange::Changed;
      hints[k].constraint_matrix = same(now.A, before.A) ? qp::DataChange::Unchanged : qp::DataChange::Unknown;
    }
    for (const auto& name : names) {
      for (const char* mode : {"cold", "warm"}) {
        const bool warm = std::string(mode) == "warm";
        // R copies in lockstep: copy i's k-th solve starts from the state its first k-1 solves left, the same
        // for every i (deterministic backends), so the fastest of the R times is the solver's own.
        std::vector<std::unique_ptr<qp::QpSolver>> copies;
        for (int i = 0; i < a.repeat; ++i) copies.push_back(qp::makeSolver(name));
        Pass pass{name, mode, {}, 0};
        pass.solves.reserve(problems[s].size());
        Progress progress(name + " " + mode + (sets.size() > 1 ? " (" + set.label + ")" : ""), problems[s].size());
        for (std::size_t k = 0; k < problems[s].size(); ++k) {
          SolveRecord rec;
          bool agreed = true;
          for (int i = 0; i < a.repeat; ++i) {
            qp::QpSolver& solver = *copies[static_cast<std::size_t>(i)];
            if (!warm || k == 0) solver.resetWarmStart();
            const qp::QpResult& r = solver.solve(problems[s][k].problem, warm && k > 0 ? hints[k] : qp::QpDataChange{});
            if (a.repeat > 1) rec.repeat_times_s.push_back(r.solve_time_s);
            if (i == 0) {
              rec.status = r.status;
              rec.residuals = r.residuals;
              rec.relative = r.relative_residuals;
              rec.objective = r.objective;
              rec.time_s = rec.first_time_s = r.solve_time_s;
              rec.iterations = r.iterations;
            } else {
              rec.time_s = std::min(rec.time_s, r.solve_time_s);
              const bool same_objective = r.objective == rec.objective ||
                                          std::abs(r.objective - rec.objective) <= 1e-12 * std::max(1.0, std::abs(rec.objective));
              agreed = agreed && r.status == rec.status && r.iterations == rec.iterations && same_objective;
            }
          }
          pass.repeat_mismatches += agreed ? 0 : 1;
          pass.solves.push_back(rec);
          progress.update(k + 1);
        }
        progress.finish();
        set.passes.push_back(std::move(pass));
      }
    }
    set.sums = summarize(set.passes, problems[s].size());
  }
  // The report first: if it cannot be written, the results still reach stdout, and under --json the
  // failure is a field of their one object rather than a second object.
  std::string report_error;
  if (!a.report.empty()) {
    try {
      writeReport(a.report, sets, env, command);
      fmt::print(stderr, "bench solvers: report in {}\n", (std::filesystem::path(a.report) / "report.md").string());
    } catch (const std::exception& e) {
      report_error = fmt::format("writing the report: {}", e.what());
    }
  }
  if (a.format == "json") {
    writeJson(sets, env, report_error);
  } else if (a.format == "csv") {
    printCsv(sets, env);
  } else if (a.format == "md") {
    printMarkdown(sets, env);
  } else {
    fmt::print("CPU: {}\nlibraries:", env.cpu);
    for (const auto& [name, version] : env.libraries) fmt::print(" {} = {};", name, version);
    fmt::print("\n{}\nmachine interruptions: {}\n", timesText(env), describe(env.interruptions));
    for (const BenchSet& set : sets) printText(set, env);
  }
  if (!report_error.empty()) {
    fmt::print(stderr, "telewalk bench solvers: error: {}\n", report_error);
    return 1;
  }
  return 0;
}

// --- bench nlp ---

struct NlpBenchArgs {
  std::string problems, solvers;
  bool json = false;
};

struct NlpSolve {
  nlp::NlpStatus status = nlp::NlpStatus::NotSolved;
  nlp::NlpResiduals relative;
  double objective = 0, time_s = 0;
  int iterations = 0;
};

struct NlpSummary {
  std::string solver, library;
  long problems = 0, solved = 0, success_default = 0, success_high = 0;
  long compared = 0, agrees = 0;  // records Ipopt solved; of those, objective within 1e-6 of Ipopt's
  double sgm_us = 0, p50_us = 0, p99_us = 0, iterations_median = 0;
  std::vector<std::pair<std::string, long>> failures;
};

bool nlpSucceeds(const NlpSolve& r, double tolerance) {
  const bool converged = r.status == nlp::NlpStatus::Solved || r.status == nlp::NlpStatus::NumericalFailure;
  const nlp::NlpResiduals& q = r.relative;
  return converged && q.constraint_violation <= tolerance && q.bound_violation <= tolerance &&
         q.stationarity <= tolerance && q.complementarity <= tolerance;
}

int runBenchNlp(const NlpBenchArgs& a) {
  control::registerCentroidalMpcFamily();  // records of the centroidal MPC (family "centroidal_mpc")
  std::vector<std::string> names = a.solvers.empty() ? nlp::registeredNlpSolvers() : splitList(a.solvers);
  std::vector<NlpSummary> sums;
  for (const auto& name : names) {
    try {
      NlpSummary s;
      s.solver = name;
      s.library = nlp::makeNlpSolver(name)->libraryVersion();
      sums.push_back(std::move(s));
    } catch (const std::exception& e) {
      reportError("bench nlp", std::string("error: ") + e.what());
      return 2;
    }
  }
  std::vector<nlp::NlpRecord> records;
  std::vector<std::unique_ptr<nlp::NlpProblem>> problems;
  try {
    for (const std::string& file : nlp::listNlpRecords(a.problems)) {
      records.push_back(nlp::readNlpRecord(file));
      problems.push_back(nlp::makeRecordedProblem(records.back()));
    }
  } catch (const std::exception& e) {
    reportError("bench nlp", std::string("error: ") + e.what());
    return 2;
  }
  const std::size_t count = records.size();
  std::vector<std::vector<NlpSolve>> solves(names.size());
  for (std::size_t b = 0; b < names.size(); ++b) {
    auto solver = nlp::makeNlpSolver(names[b]);
    Progress progress(names[b], count, "bench nlp");
    for (std::size_t k = 0; k < count; ++k) {
      const nlp::NlpRecord& rec = records[k];
      const nlp::NlpInitialGuess guess{&rec.x0, rec.y_g0.size() > 0 ? &rec.y_g0 : nullptr,
                                       rec.y_x0.size() > 0 ? &rec.y_x0 : nullptr};
      const nlp::NlpResult& r = solver->solve(*problems[k], guess);
      solves[b].push_back({r.status, r.relative_residuals, r.objective, r.solve_time_s, r.iterations});
      progress.update(k + 1);
    }
    progress.finish();
  }
  const auto ipopt = std::find(names.begin(), names.end(), "ipopt");
  for (std::size_t b = 0; b < names.size(); ++b) {
    NlpSummary& s = sums[b];
    s.problems = static_cast<long>(count);
    std::vector<double> t, it;
    for (std::size_t k = 0; k < count; ++k) {
      const NlpSolve& r = solves[b][k];
      const bool ok = nlpSucceeds(r, kProfileDefault);
      s.success_default += ok ? 1 : 0;
      s.success_high += nlpSucceeds(r, kProfileHigh) ? 1 : 0;
      s.sgm_us += std::log((ok ? r.time_s * 1e6 : kFailurePenaltyUs) + kSgmShiftUs);
      t.push_back(r.time_s * 1e6);
      it.push_back(r.iterations);
      if (r.status == nlp::NlpStatus::Solved) {
        ++s.solved;
      } else {
        countStatus(s.failures, std::string(nlp::toString(r.status)));
      }
      if (ipopt != names.end()) {
        const NlpSolve& ref = solves[static_cast<std::size_t>(ipopt - names.begin())][k];
        if (ref.status == nlp::NlpStatus::Solved) {
          ++s.compared;
          const bool agrees = r.status == nlp::NlpStatus::Solved &&
                              std::abs(r.objective - ref.objective) <= 1e-6 * std::max(1.0, std::abs(ref.objective));
          s.agrees += agrees ? 1 : 0;
        }
      }
    }
    s.sgm_us = count > 0 ? std::exp(s.sgm_us / static_cast<double>(count)) - kSgmShiftUs : 0.0;
    s.p50_us = quantile(t, 0.5);
    s.p99_us = quantile(t, 0.99);
    s.iterations_median = quantile(it, 0.5);
  }
  if (a.json) {
    io::JsonWriter w;
    w.beginObject();
    w.field("telewalk_version", runtime::telewalkVersion());
    w.field("problems", static_cast<long>(count));
    w.field("folder", a.problems);
    w.field("cpu", runtime::cpuModel());
    w.key("solvers");
    w.beginArray();
    for (const NlpSummary& s : sums) {
      w.beginObject();
      w.field("solver", s.solver);
      w.field("library", s.library);
      w.field("solved", s.solved);
      w.field("success_1e-6", s.success_default);
      w.field("success_1e-9", s.success_high);
      w.field("shifted_geometric_mean_us", s.sgm_us);
      w.field("p50_us", s.p50_us);
      w.field("p99_us", s.p99_us);
      w.field("iterations_median", s.iterations_median);
      w.field("compared_with_ipopt", s.compared);
      w.field("objective_agrees_with_ipopt", s.agrees);
      w.key("failures");
      w.beginObject();
      for (const auto& [status, n] : s.failures) w.field(status, n);
      w.endObject();
      w.endObject();
    }
    w.endArray();
    w.endObject();
    fmt::print("{}\n", w.str());
    return 0;
  }
  fmt::print("CPU: {}\nlibraries:", runtime::cpuModel());
  for (const NlpSummary& s : sums) fmt::print(" {} = {};", s.solver, s.library);
  fmt::print("\nbench nlp: {} records from {}\n", count, a.problems);
  fmt::print("{:<12} {:>9} {:>13} {:>10} {:>10} {:>10} {:>9} {:>14}  {}\n", "solver", "solved", "ok 1e-6/1e-9", "sgm us",
             "p50 us", "p99 us", "iter med", "= ipopt 1e-6", "failures");
  for (const NlpSummary& s : sums) {
    std::string failures;
    for (const auto& [status, n] : s.failures) failures += fmt::format("{}{} {}", failures.empty() ? "" : ", ", n, status);
    fmt::print("{:<12} {:>9} {:>13} {:>10} {:>10} {:>10} {:>9.0f} {:>14}  {}\n", s.solver,
               fmt::format("{}/{}", s.solved, s.problems), fmt::format("{}/{}", s.success_default, s.success_high),
               us(s.sgm_us), us(s.p50_us), us(s.p99_us), s.iterations_median,
               ipopt == names.end() ? std::string("-") : fmt::format("{}/{}", s.agrees, s.compared),
               failures.empty() ? "-" : failures);
  }
  return 0;
}

}  // namespace

void addBenchBudgetCommand(CLI::App& bench, int& exit_code);  // budget_command.cpp

void addBenchCommands(CLI::App& app, int& exit_code) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks: QP and NLP solvers on recorded problems, controller cycle budget");
  bench->require_subcommand(1);
  CLI::App* solvers = bench->add_subcommand("solvers", "Replay a folder of QPs through every backend, cold and warm");
  static BenchArgs args;
  solvers->add_option("--problems", args.problems, "Folder of .mat QPs (telewalk walk --record-qp, or Maros-Meszaros)")
      ->required();
  solvers->add_option("--solvers", args.solvers, "Comma-separated backends (default: all registered)");
  solvers->add_option("--report", args.report,
                      "Write report.md, solve_times.csv and PNG plots to this folder (refused when not empty, unless --force)");
  solvers->add_flag("--force", args.force, "Write the --report into a folder that is not empty");
  solvers->add_option("--limit", args.limit, "Use only the first N problems (0: all)")
      ->check(CLI::Validator(
          [](const std::string& v) -> std::string {
            long n = -1;
            std::size_t used = 0;
            try {
              n = std::stol(v, &used);
            } catch (const std::exception&) {
              used = 0;
            }
            return used == v.size() && n >= 0 ? std::string() : "expected a whole number >= 0 (0: all), got " + v;
          },
          "N >= 0", "limit"));
  solvers->add_option("--repeat", args.repeat,
                      "Solve each problem R times from the same warm-start state and keep the fastest time (1: single shot)")
      ->check(CLI::Range(1, 20));
  solvers->add_flag("--json", args.json, "Print the results as one JSON object (--format json)");
  solvers->add_option("--format", args.format,
                      "text (aligned columns), csv (one row per stream, backend and mode), json or md (the report's tables)")
      ->check(CLI::IsMember({"text", "csv", "json", "md"}))
      ->capture_default_str();
  solvers->add_flag("--no-hints", args.no_hints,
                    "Warm pass without the controllers' change hints (H/A unchanged or changed)");
  solvers->callback([&exit_code] {
    std::string command = "telewalk bench solvers --problems " + args.problems;
    if (!args.solvers.empty()) command += " --solvers " + args.solvers;
    if (args.limit > 0) command += " --limit " + std::to_string(args.limit);
    if (args.no_hints) command += " --no-hints";
    if (args.repeat > 1) command += " --repeat " + std::to_string(args.repeat);
    if (args.json) args.format = "json";
    exit_code = runBenchSolvers(args, command);
  });
  CLI::App* nlp_bench = bench->add_subcommand("nlp", "Replay a folder of recorded NLPs (.nlp) through every NLP backend");
  static NlpBenchArgs nlp_args;
  nlp_bench->add_option("--problems", nlp_args.problems, "Folder of .nlp records (solvers/nlp/nlp_recording.hpp)")
      ->required();
  nlp_bench->add_option("--solvers", nlp_args.solvers, "Comma-separated NLP backends (default: all registered)");
  nlp_bench->add_flag("--json", nlp_args.json, "Print the results as one JSON object");
  nlp_bench->callback([&exit_code] { exit_code = runBenchNlp(nlp_args); });
  addBenchBudgetCommand(*bench, exit_code);
}

}  // namespace telewalk::apps
