// telewalk qp solve PATH [--solver NAME] [--repeat K] [--json]
// Solves one Maros-Meszaros .mat file (or every .mat file in a folder) with a registered backend and
// prints status, objective (+ r), iterations, the project's residuals and the median solve time
// over K cold repeats (resetWarmStart() before each). Exit code: 0 when every file was read and
// solved (whatever the status), 2 when a file is not a valid problem or an option is bad.
// Depends on solvers/, CLI11, fmt and the tool's error reporting only (no robot code).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "apps/cli_errors.hpp"
#include "runtime/deploy_bundle.hpp"  // telewalkVersion
#include "solvers/maros_meszaros.hpp"
#include "solvers/registry.hpp"

namespace telewalk::apps {

namespace {

struct QpSolveArgs {
  std::string path;
  std::string solver = "active-set";
  int repeat = 1;
  bool json = false;
  qp::MatReadLimits limits;  // the file-size and dense-size caps of the reader
};

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04x}", static_cast<int>(c));
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string jsonNumber(double v) { return std::isfinite(v) ? fmt::format("{:.17g}", v) : "null"; }

struct Row {
  std::string file;
  long n = 0, m = 0;
  std::string status;
  double objective = 0.0;
  int iterations = 0;
  qp::QpResiduals residuals, relative;
  double median_s = 0.0;
  std::string message;
  qp::QpSolveSummary summary;  // string_views into the backend's static names
};

// Returns false (and prints the reason) when the file is not a valid problem.
bool solveFile(const std::string& file, const QpSolveArgs& args, qp::QpSolver& solver, Row& row) {
  row.file = file;
  qp::MarosMeszarosProblem mm;
  try {
    mm = qp::readMarosMeszaros(file, args.limits);
  } catch (const std::exception& e) {
    reportError("qp solve", std::string("error: ") + e.what());
    return false;
  }
  const std::string reason = mm.problem.validate();
  if (!reason.empty()) {
    fmt::print(stderr, "telewalk qp solve: error: {}: not a valid problem: {}\n", file, reason);
    return false;
  }
  row.n = static_cast<long>(mm.problem.numVariables());
  row.m = static_cast<long>(mm.problem.numConstraints());
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(args.repeat));
  for (int k = 0; k < args.repeat; ++k) {
    solver.resetWarmStart();
    times.push_back(solver.solve(mm.problem).solve_time_s);
  }
  std::sort(times.begin(), times.end());
  const std::size_t mid = times.size() / 2;
  row.median_s = times.size() % 2 == 1 ? times[mid] : 0.5 * (times[mid - 1] + times[mid]);
  const qp::QpResult& r = solver.result();
  row.status = std::string(qp::toString(r.status));
  row.objective = r.objective + mm.r;
  row.iterations = r.iterations;
  row.residuals = r.residuals;
  row.relative = r.relative_residuals;
  row.message = r.message;
  row.summary = r.summary;
  return true;
}

void printJson(const Row& row, const std::string& solver) {
  fmt::print(
      "{{\"file\": {}, \"solver\": {}, \"n\": {}, \"m\": {}, \"status\": {}, \"objective\": {}, "
      "\"iterations\": {}, \"primal_residual\": {}, \"dual_residual\": {}, \"gap\": {}, "
      "\"relative_residuals\": {{\"primal\": {}, \"dual\": {}, \"gap\": {}}}, \"warm_start\": {}, "
      "\"constraints_added\": {}, \"constraints_dropped\": {}, \"active_constraints\": {}, \"stop_reason\": {}, "
      "\"median_solve_time_s\": {}, \"message\": {}, \"telewalk_version\": {}}}\n",
      jsonString(row.file), jsonString(solver), row.n, row.m, jsonString(row.status),
      jsonNumber(row.objective), row.iterations, jsonNumber(row.residuals.primal),
      jsonNumber(row.residuals.dual), jsonNumber(row.residuals.gap), jsonNumber(row.relative.primal),
      jsonNumber(row.relative.dual), jsonNumber(row.relative.gap), jsonString(std::string(row.summary.warm_start)),
      row.summary.constraints_added, row.summary.constraints_dropped, row.summary.active_constraints,
      jsonString(std::string(row.summary.stop_reason)), jsonNumber(row.median_s),
      jsonString(row.message), jsonString(runtime::telewalkVersion()));
}

void printDetail(const Row& row, const std::string& solver) {
  fmt::print("file:        {}\n", row.file);
  fmt::print("solver:      {}\n", solver);
  fmt::print("size:        n = {}, m = {}\n", row.n, row.m);
  fmt::print("status:      {} ({})\n", row.status, row.message);
  fmt::print("objective:   {:.12g} (including r)\n", row.objective);
  fmt::print("iterations:  {}\n", row.iterations);
  fmt::print("residuals:   primal {:.3e}, dual {:.3e}, gap {:.3e} (relative {:.1e}, {:.1e}, {:.1e})\n",
             row.residuals.primal, row.residuals.dual, row.residuals.gap, row.relative.primal, row.relative.dual,
             row.relative.gap);
  if (!row.summary.stop_reason.empty())
    fmt::print("summary:     {} start, {} added, {} dropped, {} in the working set; stopped: {}\n",
               row.summary.warm_start, row.summary.constraints_added, row.summary.constraints_dropped,
               row.summary.active_constraints, row.summary.stop_reason);
  fmt::print("solve time:  {:.1f} us (median of the cold repeats)\n", row.median_s * 1e6);
}

int runQpSolve(const QpSolveArgs& args) {
  std::unique_ptr<qp::QpSolver> solver;
  try {
    solver = qp::makeSolver(args.solver);
  } catch (const std::exception& e) {
    reportError("qp solve", std::string("error: ") + e.what());
    return 2;
  }
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(args.path, ec)) {
    reportError("qp solve", fmt::format("error: {}: no such file or folder", args.path));
    return 2;
  }
  if (fs::is_directory(args.path, ec)) {
    std::vector<std::string> files;
    for (const auto& entry : fs::directory_iterator(args.path, ec)) {
      if (entry.is_regular_file() && entry.path().extension() == ".mat") files.push_back(entry.path().string());
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) {
      reportError("qp solve", fmt::format("error: {}: no .mat files", args.path));
      return 2;
    }
    int code = 0;
    if (!args.json) {
      fmt::print("{:<28} {:>6} {:>6} {:<18} {:>16} {:>6} {:>9} {:>9} {:>9} {:>11}\n", "file", "n", "m",
                 "status", "objective", "iter", "primal", "dual", "gap", "median_ms");
    }
    for (const auto& file : files) {
      Row row;
      if (!solveFile(file, args, *solver, row)) {
        code = 2;
        continue;
      }
      if (args.json) {
        printJson(row, args.solver);
      } else {
        fmt::print("{:<28} {:>6} {:>6} {:<18} {:>16.9g} {:>6} {:>9.2e} {:>9.2e} {:>9.2e} {:>11.3f}\n",
                   fs::path(file).filename().string(), row.n, row.m, row.status, row.objective,
                   row.iterations, row.residuals.primal, row.residuals.dual, row.residuals.gap,
                   row.median_s * 1e3);
      }
    }
    return code;
  }
  Row row;
  if (!solveFile(args.path, args, *solver, row)) return 2;
  if (args.json) {
    printJson(row, args.solver);
  } else {
    printDetail(row, args.solver);
  }
  return 0;
}

}  // namespace

void addQpCommands(CLI::App& app, int& exit_code) {
  CLI::App* qp = app.add_subcommand("qp", "QP problems: solve Maros-Meszaros .mat files with any backend");
  qp->require_subcommand(1);
  auto args = std::make_shared<QpSolveArgs>();
  CLI::App* solve = qp->add_subcommand("solve", "solve a .mat file, or every .mat file in a folder");
  solve->add_option("path", args->path, "a .mat file (Maros-Meszaros layout) or a folder of them")->required();
  std::string names;
  for (const auto& n : qp::registeredSolvers()) names += (names.empty() ? "" : ", ") + n;
  solve->add_option("--solver", args->solver, "backend: " + names)->capture_default_str();
  solve->add_option("--repeat", args->repeat, "cold solves per file; the median time is printed")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  solve->add_flag("--json", args->json, "one JSON object per line instead of text");
  solve->add_option("--max-dense", args->limits.max_dense_doubles,
                    "largest n*n + m*n (doubles of the dense H and A) accepted; larger problems are refused "
                    "before any dense copy")
      ->check(CLI::Range(std::uintmax_t{1}, std::uintmax_t{1} << 34))
      ->capture_default_str();
  solve->callback([args, &exit_code]() { exit_code = runQpSolve(*args); });
}

}  // namespace telewalk::apps
