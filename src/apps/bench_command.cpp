// telewalk bench solvers --problems DIR [--solvers a,b,c] [--json] [--report DIR] [--limit N]
// Replays a folder of QPs (a `telewalk walk --record-qp` recording, or any folder of Maros-Meszaros
// .mat files) through each backend, twice: cold (resetWarmStart() before every solve) and warm (one
// solver object solving the files in order, as the controller does). Per backend and mode: success
// rate, residuals (primal, dual, gap: worst and median over all problems), objective error against
// the most accurate result of any run (relative: |f - f_ref| / max(1, |f_ref|), over the solved
// problems), iterations, solve time p50/p90/p99/max (QpResult::solve_time_s). Progress on stderr.
// Exit code 0 when every file was read (whatever the statuses), 2 on bad input.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "apps/output_folder.hpp"
#include "io/json_writer.hpp"
#include "solvers/qp_recording.hpp"
#include "solvers/registry.hpp"

namespace telewalk::apps {

namespace {

struct SolveRecord {
  qp::QpStatus status = qp::QpStatus::NotSolved;
  qp::QpResiduals residuals;
  double objective = 0, time_s = 0;
  int iterations = 0;
};

struct Pass {
  std::string solver, mode;  // mode: "cold" or "warm"
  std::vector<SolveRecord> solves;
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
  std::vector<std::pair<std::string, long>> failures;  // status -> count
};

class Progress {
 public:
  Progress(std::string label, std::size_t total) : label_(std::move(label)), total_(total), tty_(isatty(2) != 0) {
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
    fmt::print(stderr, "bench solvers: {} done ({} problems, {:.1f} s)\n", label_, total_, s);
  }

 private:
  std::string label_;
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
  std::string problems, solvers, report;
  bool json = false;
  long limit = 0;
};

double accuracy(const SolveRecord& r) {
  return std::max({r.residuals.primal, r.residuals.dual, r.residuals.gap});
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
    std::vector<double> pr, du, ga, oe, it, t;
    for (std::size_t k = 0; k < n_problems; ++k) {
      const auto& r = p.solves[k];
      pr.push_back(r.residuals.primal);
      du.push_back(r.residuals.dual);
      ga.push_back(r.residuals.gap);
      it.push_back(r.iterations);
      t.push_back(r.time_s * 1e6);
      if (r.status == qp::QpStatus::Solved) {
        ++s.solved;
        if (std::isfinite(ref[k])) oe.push_back(std::abs(r.objective - ref[k]) / std::max(1.0, std::abs(ref[k])));
      } else {
        const std::string name(qp::toString(r.status));
        auto it2 = std::find_if(s.failures.begin(), s.failures.end(), [&](const auto& f) { return f.first == name; });
        if (it2 == s.failures.end())
          s.failures.emplace_back(name, 1);
        else
          ++it2->second;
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
    out.push_back(std::move(s));
  }
  return out;
}

std::string failuresText(const PassSummary& s) {
  std::string out;
  for (const auto& [name, count] : s.failures) out += fmt::format("{}{} {}", out.empty() ? "" : ", ", count, name);
  return out.empty() ? "-" : out;
}

std::string markdownTable(const std::vector<PassSummary>& sums) {
  std::string out =
      "| solver | mode | solved | primal worst / median | dual worst / median | gap worst / median | objective error "
      "worst / median | iterations median / max | time p50 / p90 / p99 / max (us) | failures |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : sums) {
    out += fmt::format("| {} | {} | {}/{} ({:.1f} %) | {} / {} | {} / {} | {} / {} | {} / {} | {:.0f} / {:.0f} | {} / {} / {} / {} | {} |\n",
                       s.solver, s.mode, s.solved, s.problems, 100.0 * static_cast<double>(s.solved) / std::max(1L, s.problems),
                       sci(s.primal.worst), sci(s.primal.median), sci(s.dual.worst), sci(s.dual.median), sci(s.gap.worst),
                       sci(s.gap.median), sci(s.objective_error.worst), sci(s.objective_error.median), s.iterations_median,
                       s.iterations_max, us(s.p50_us), us(s.p90_us), us(s.p99_us), us(s.max_us), failuresText(s));
  }
  return out;
}

void printText(const std::vector<PassSummary>& sums, const std::string& folder) {
  fmt::print("bench solvers: {} problems from {}\n", sums.empty() ? 0 : sums.front().problems, folder);
  fmt::print("{:<12} {:<5} {:>9} {:>17} {:>17} {:>17} {:>17} {:>9} {:>9} {:>9} {:>9} {:>9}  {}\n", "solver", "mode",
             "solved", "primal wst/med", "dual wst/med", "gap wst/med", "obj.err wst/med", "iter med", "p50 us",
             "p90 us", "p99 us", "max us", "failures");
  for (const auto& s : sums) {
    fmt::print("{:<12} {:<5} {:>9} {:>17} {:>17} {:>17} {:>17} {:>9.0f} {:>9} {:>9} {:>9} {:>9}  {}\n", s.solver, s.mode,
               fmt::format("{}/{}", s.solved, s.problems), sci(s.primal.worst) + "/" + sci(s.primal.median),
               sci(s.dual.worst) + "/" + sci(s.dual.median), sci(s.gap.worst) + "/" + sci(s.gap.median),
               sci(s.objective_error.worst) + "/" + sci(s.objective_error.median), s.iterations_median, us(s.p50_us),
               us(s.p90_us), us(s.p99_us), us(s.max_us), failuresText(s));
  }
}

void writeJson(const std::vector<PassSummary>& sums, const std::string& folder) {
  io::JsonWriter w;
  auto stat = [&](const char* key, const Stat& s) {
    w.key(key);
    w.beginObject();
    w.field("worst", s.worst);
    w.field("median", s.median);
    w.endObject();
  };
  w.beginObject();
  w.field("problems_folder", folder);
  w.field("problems", sums.empty() ? 0L : sums.front().problems);
  w.key("results");
  w.beginArray();
  for (const auto& s : sums) {
    w.beginObject();
    w.field("solver", s.solver);
    w.field("mode", s.mode);
    w.field("solved", s.solved);
    w.field("success_rate", static_cast<double>(s.solved) / std::max(1L, s.problems));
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
    w.key("failures");
    w.beginObject();
    for (const auto& [name, count] : s.failures) w.field(name, count);
    w.endObject();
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

void writeReport(const std::string& dir, const std::vector<Pass>& passes, const std::vector<PassSummary>& sums,
                 const std::vector<std::string>& files, const std::string& folder) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  {
    std::ofstream csv(fs::path(dir) / "solve_times.csv");
    csv << "solver,mode,seq,file,status,iterations,time_us,primal,dual,gap,objective\n";
    for (const auto& p : passes)
      for (std::size_t k = 0; k < p.solves.size(); ++k) {
        const auto& r = p.solves[k];
        csv << fmt::format("{},{},{},{},{},{},{:.3f},{:.3e},{:.3e},{:.3e},{:.17g}\n", p.solver, p.mode, k,
                           fs::path(files[k]).filename().string(), qp::toString(r.status), r.iterations, r.time_s * 1e6,
                           r.residuals.primal, r.residuals.dual, r.residuals.gap, r.objective);
      }
  }
  std::ofstream(fs::path(dir) / "plot.py") << kPlotScript;
  const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}' > '{}' 2>&1", (fs::path(dir) / "plot.py").string(), dir,
                                      (fs::path(dir) / "plot.log").string());
  const bool plotted = std::system(cmd.c_str()) == 0;
  std::ofstream md(fs::path(dir) / "report.md");
  md << "# QP solver comparison\n\n";
  md << fmt::format("{} problems from `{}`; every backend cold (warm start reset before each solve) and warm (one solver "
                    "object, the problems in order). Residuals are the project's (`computeResiduals`), infinity norms; "
                    "objective error is relative to the most accurate solved result of any run on the same problem "
                    "(|f - f_ref| / max(1, |f_ref|)). Times are `QpResult::solve_time_s` of one run on this machine.\n\n",
                    files.size(), folder);
  md << markdownTable(sums) << "\n";
  if (plotted) {
    md << "![solve time distribution](solve_time_distribution.png)\n\n![solve time over the run](solve_time_over_run.png)\n";
  } else {
    md << "Plots not made (see plot.log; needs /usr/bin/python3 with matplotlib).\n";
  }
  md << "\nPer-solve data: `solve_times.csv`.\n";
  md.flush();
  if (!md) throw std::runtime_error((fs::path(dir) / "report.md").string() + ": cannot write");
}

int runBenchSolvers(const BenchArgs& a) {
  std::vector<std::string> names = a.solvers.empty() ? qp::registeredSolvers() : splitList(a.solvers);
  for (const auto& name : names) {
    try {
      (void)qp::makeSolver(name);
    } catch (const std::exception& e) {
      fmt::print(stderr, "telewalk bench solvers: error: {}\n", e.what());
      return 2;
    }
  }
  if (!a.report.empty()) {  // before the work: a report that cannot be written is bad input
    if (const std::string why = checkOutputFolder(a.report); !why.empty()) {
      fmt::print(stderr, "telewalk bench solvers: error: --report {}\n", why);
      return 2;
    }
  }
  std::vector<std::string> files;
  std::vector<qp::RecordedQp> problems;
  try {
    files = qp::listQpFiles(a.problems);
    if (a.limit > 0 && static_cast<long>(files.size()) > a.limit) files.resize(static_cast<std::size_t>(a.limit));
    Progress progress("reading problems", files.size());
    for (std::size_t k = 0; k < files.size(); ++k) {
      problems.push_back(qp::readQpFile(files[k]));
      const std::string reason = problems.back().problem.validate();
      if (!reason.empty()) throw std::runtime_error(files[k] + ": not a valid problem: " + reason);
      progress.update(k + 1);
    }
    progress.finish();
  } catch (const std::exception& e) {
    fmt::print(stderr, "telewalk bench solvers: error: {}\n", e.what());
    return 2;
  }
  std::vector<Pass> passes;
  for (const auto& name : names) {
    for (const char* mode : {"cold", "warm"}) {
      const bool warm = std::string(mode) == "warm";
      auto solver = qp::makeSolver(name);
      Pass pass{name, mode, {}};
      pass.solves.reserve(problems.size());
      Progress progress(name + " " + mode, problems.size());
      for (std::size_t k = 0; k < problems.size(); ++k) {
        if (!warm || k == 0) solver->resetWarmStart();
        const qp::QpResult& r = solver->solve(problems[k].problem);
        pass.solves.push_back({r.status, r.residuals, r.objective, r.solve_time_s, r.iterations});
        progress.update(k + 1);
      }
      progress.finish();
      passes.push_back(std::move(pass));
    }
  }
  const auto sums = summarize(passes, problems.size());
  if (a.json)
    writeJson(sums, a.problems);
  else
    printText(sums, a.problems);
  if (!a.report.empty()) {
    try {
      writeReport(a.report, passes, sums, files, a.problems);
      fmt::print(stderr, "bench solvers: report in {}\n", (std::filesystem::path(a.report) / "report.md").string());
    } catch (const std::exception& e) {
      fmt::print(stderr, "telewalk bench solvers: error: writing the report: {}\n", e.what());
      return 1;
    }
  }
  return 0;
}

}  // namespace

void addBenchBudgetCommand(CLI::App& bench, int& exit_code);  // budget_command.cpp

void addBenchCommands(CLI::App& app, int& exit_code) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks: QP solvers on recorded problems, controller cycle budget");
  bench->require_subcommand(1);
  CLI::App* solvers = bench->add_subcommand("solvers", "Replay a folder of QPs through every backend, cold and warm");
  static BenchArgs args;
  solvers->add_option("--problems", args.problems, "Folder of .mat QPs (telewalk walk --record-qp, or Maros-Meszaros)")
      ->required();
  solvers->add_option("--solvers", args.solvers, "Comma-separated backends (default: all registered)");
  solvers->add_option("--report", args.report, "Write report.md, solve_times.csv and PNG plots to this folder");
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
  solvers->add_flag("--json", args.json, "Print the results as one JSON object");
  solvers->callback([&exit_code] { exit_code = runBenchSolvers(args); });
  addBenchBudgetCommand(*bench, exit_code);
}

}  // namespace telewalk::apps
