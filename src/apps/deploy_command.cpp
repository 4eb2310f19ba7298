// telewalk deploy --solver NAME --robot ROBOT.toml --out DIR [--config config/deploy.toml] [--problems DIR]
//
// Checks on this machine, then writes the controller configuration for the robot:
//  1. solve check: the solver (with the settings of [solver.NAME] in the deploy TOML) solves every
//     recorded whole-body QP (the folder given by --problems, or recorded now from the walk of
//     `walk_config` with its own solver), warm-started in sequence as the controller does, with no
//     failure and within [accuracy]: the project's primal, dual and gap residuals, and the relative
//     objective error |f - f_rec| / max(1, |f_rec|) against the recorded solution where there is one;
//  2. cycle check: the whole controller cycle (legged odometry, trajectory layer, DCM + ZMP-CoM
//     control, whole-body QP; the robot replaced by perfect position tracking as in
//     bench/control/bench_controller.cpp, no simulator) over [timing].cycles cycles walking forward,
//     with no held reference, has p99 <= (1 - margin) * period_s; paced at the period (as `bench budget`).
// Only if both pass: the deploy bundle DIR/controller.toml (runtime/deploy_bundle.hpp: the walk
// config's controller tables, the robot's TOML, URDF and meshes copied into DIR/robot/ with their
// SHA-256, [solver] name + settings, [deploy] with the version, CPU, solver library and these checks),
// which `walk`, `robot` and the runtime accept wherever DIR is moved, and DIR/deploy_report.md. DIR must
// be empty or new unless --force. With --campaign DIR first: the campaign's verdict (DIR/verdict.json) must list the
// solver as a deploy candidate at the deploy's rate (else exit 2, nothing run), and its figures go into
// the bundle's [deploy] table. Otherwise nothing is written and the exit code is 1,
// with each failed check and by how much on stderr. Bad input (file, key, solver name): exit 2.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <unistd.h>
#include <string>
#include <vector>

#include "apps/cli_errors.hpp"
#include "apps/commands.hpp"
#include "apps/output_folder.hpp"
#include "runtime/ideal_cycles.hpp"
#include "runtime/run_recorder.hpp"
#include "runtime/walk_run.hpp"
#include "control/solver_config.hpp"
#include "control/walking_controller.hpp"
#include "io/config.hpp"
#include "io/json_writer.hpp"
#include "runtime/campaign.hpp"
#include "runtime/deploy_bundle.hpp"
#include "model/robot_description.hpp"
#include "solvers/qp_recording.hpp"
#include "solvers/registry.hpp"

namespace telewalk::apps {

using namespace runtime;  // the runner and its summaries

namespace {

namespace fs = std::filesystem;

struct DeployArgs {
  std::string solver, robot, out, config = "config/deploy.toml", problems, campaign;
  bool json = false, force = false;
};

struct DeployConfig {
  fs::path walk_config;
  double max_primal = 1e-8, max_dual = 1e-8, max_gap = 1e-8, max_objective_error = 1e-8;
  double period_s = 0;  // 0: the walk config's walking.control_period_s
  double margin = 0.5;
  int cycles = 2000;
  qp::SolverSettings settings;
};

DeployConfig loadDeployConfig(const std::string& path, const std::string& solver) {
  const io::ConfigFile file = io::ConfigFile::load(path);
  const io::ConfigTable root = file.root();
  root.rejectUnknownKeys({"walk_config", "accuracy", "timing", "solver"});
  DeployConfig c;
  c.walk_config = root.getFilePath("walk_config");
  if (auto t = root.optionalTable("accuracy")) {
    t->rejectUnknownKeys({"primal_residual", "dual_residual", "gap", "objective_error"});
    c.max_primal = t->getDouble("primal_residual", c.max_primal, io::Range::positive());
    c.max_dual = t->getDouble("dual_residual", c.max_dual, io::Range::positive());
    c.max_gap = t->getDouble("gap", c.max_gap, io::Range::positive());
    c.max_objective_error = t->getDouble("objective_error", c.max_objective_error, io::Range::positive());
  }
  if (auto t = root.optionalTable("timing")) {
    t->rejectUnknownKeys({"period_s", "margin", "cycles"});
    c.period_s = t->getDouble("period_s", 0.0, io::Range::nonNegative());
    c.margin = t->getDouble("margin", c.margin, io::Range{0.0, 1.0, false, true});
    c.cycles = static_cast<int>(t->getInt("cycles", c.cycles, io::Range::between(100, 1e7)));
  }
  if (auto t = root.optionalTable("solver")) {
    if (auto s = t->optionalTable(solver)) c.settings = control::solverSettingsFromConfig(*s);
  }
  return c;
}

struct SolveCheck {
  long problems = 0, failures = 0;
  std::string failure_kinds;
  double worst_primal = 0, worst_dual = 0, worst_gap = 0, worst_objective_error = 0;
  long compared = 0;
};

SolveCheck runSolveCheck(const std::vector<std::string>& files, qp::QpSolver& solver) {
  SolveCheck c;
  std::vector<std::pair<std::string, long>> kinds;
  solver.resetWarmStart();
  for (const auto& f : files) {
    const qp::RecordedQp q = qp::readQpFile(f);
    const std::string reason = q.problem.validate();
    if (!reason.empty()) throw std::runtime_error(f + ": not a valid problem: " + reason);
    const qp::QpResult& r = solver.solve(q.problem);
    ++c.problems;
    if (!r.isSolutionUsable()) {
      ++c.failures;
      const std::string k(qp::toString(r.status));
      auto it = std::find_if(kinds.begin(), kinds.end(), [&](const auto& p) { return p.first == k; });
      if (it == kinds.end())
        kinds.emplace_back(k, 1);
      else
        ++it->second;
      continue;
    }
    c.worst_primal = std::max(c.worst_primal, r.residuals.primal);
    c.worst_dual = std::max(c.worst_dual, r.residuals.dual);
    c.worst_gap = std::max(c.worst_gap, r.residuals.gap);
    if (q.has_solution && q.status == qp::QpStatus::Solved) {
      c.worst_objective_error =
          std::max(c.worst_objective_error, std::abs(r.objective - q.objective) / std::max(1.0, std::abs(q.objective)));
      ++c.compared;
    }
  }
  for (const auto& [k, n] : kinds) c.failure_kinds += fmt::format("{}{} {}", c.failure_kinds.empty() ? "" : ", ", n, k);
  return c;
}

struct CycleCheck {
  int cycles = 0;
  long held = 0;
  double p50_us = 0, p99_us = 0, max_us = 0;
};

// The controller on the ideal robot (control/ideal_robot.hpp), walking forward.
CycleCheck runCycleCheck(const model::RobotDescription& robot, const control::WalkingControllerOptions& options,
                         std::unique_ptr<qp::QpSolver> solver, int cycles) {
  runtime::IdealCycleOptions run_options;
  run_options.cycles = cycles;
  // Each cycle starts at its period in wall time, as on the robot and in `bench budget`: back to back,
  // the caches and the CPU's clock would be those of a busy loop, not of a 100 Hz controller.
  run_options.paced = true;
  const runtime::IdealCycleRun run = runtime::runIdealCycles(robot, options, std::move(solver), run_options);
  const runtime::Percentiles p = runtime::percentiles(run.cycle_us);
  CycleCheck c;
  c.held = run.held;
  c.cycles = cycles;
  c.p50_us = p.p50;
  c.p99_us = p.p99;
  c.max_us = p.max;
  return c;
}

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void printJson(const DeployArgs& a, bool accepted, const std::string& bundle, const std::string& figures,
               const std::vector<std::string>& failed) {
  io::JsonWriter w;
  w.beginObject();
  w.field("accepted", accepted);
  w.field("solver", a.solver);
  w.field("robot", a.robot);
  if (accepted) w.field("bundle", bundle);
  w.field("telewalk_version", telewalkVersion());
  w.field("cpu", cpuModel());
  w.key("checks");
  w.beginArray();
  std::istringstream lines(figures);
  for (std::string line; std::getline(lines, line);) w.value(line);
  w.endArray();
  w.key("failed");
  w.beginArray();
  for (const auto& f : failed) w.value(f);
  w.endArray();
  w.endObject();
  fmt::print("{}\n", w.str());
}

int runDeploy(const DeployArgs& a) {
  // The output folder first: the checks take minutes and their result must be writable.
  if (const std::string why = checkFreshOutputFolder(a.out, a.force); !why.empty()) {
    reportError("deploy", fmt::format("error: --out {}", why));
    return 2;
  }
  DeployConfig cfg;
  std::optional<model::RobotDescription> robot;
  control::WalkingControllerOptions ctl_opt;
  std::unique_ptr<qp::QpSolver> probe;
  try {
    cfg = loadDeployConfig(a.config, a.solver);
    robot.emplace(model::RobotDescription::load(a.robot));
    const io::ConfigFile walk = io::ConfigFile::load(cfg.walk_config);
    ctl_opt = control::WalkingControllerOptions::fromConfig(walk.root(), *robot);
    probe = qp::makeSolver(a.solver, cfg.settings);
  } catch (const io::ConfigError& e) {
    reportError("deploy", e);
    return 2;
  } catch (const model::ModelError& e) {
    reportError("deploy", e);
    return 2;
  } catch (const std::invalid_argument& e) {
    reportError("deploy", std::string("error: ") + e.what());
    return 2;
  }
  const double control_period = ctl_opt.layers.trajectory.control_period_s;
  const double period = cfg.period_s > 0 ? cfg.period_s : control_period;
  const double budget = (1.0 - cfg.margin) * period;

  // 0. The campaign (before the checks, which take minutes): the solver must be one of its deploy
  // candidates at this rate, i.e. it survived every scenario there within the campaign's deadline-miss
  // tolerance ([campaign] max_deadline_miss_ratio).
  std::optional<DeployInfo::Campaign> campaign;
  if (!a.campaign.empty()) {
    std::vector<runtime::campaign::RateVerdict> verdict;
    try {
      verdict = runtime::campaign::readVerdict(a.campaign);
    } catch (const std::exception& e) {
      reportError("deploy", fmt::format("--campaign: {}", e.what()));
      return 2;
    }
    const double rate_hz = 1.0 / period;
    const auto v = std::find_if(verdict.begin(), verdict.end(), [&](const runtime::campaign::RateVerdict& r) {
      return std::abs(r.rate_hz - rate_hz) <= 1e-6 * rate_hz;
    });
    if (v == verdict.end()) {
      std::vector<std::string> rates;
      for (const auto& r : verdict) rates.push_back(runtime::campaign::rateLabel(r.rate_hz) + " Hz");
      reportError("deploy", fmt::format("REFUSED {}: the campaign in {} did not run the deploy's rate, {} Hz "
                                        "(period {} s); it ran {}",
                                        a.solver, a.campaign, runtime::campaign::rateLabel(rate_hz), period,
                                        rates.empty() ? "none" : fmt::format("{}", fmt::join(rates, ", "))));
      return 2;
    }
    const auto c = std::find_if(v->candidates.begin(), v->candidates.end(),
                                [&](const runtime::campaign::RateVerdict::Candidate& x) { return x.solver == a.solver; });
    if (c == v->candidates.end()) {
      const auto r = std::find_if(v->rejected.begin(), v->rejected.end(), [&](const auto& x) { return x.first == a.solver; });
      std::vector<std::string> names;
      for (const auto& x : v->candidates) names.push_back(x.solver);
      reportError("deploy", fmt::format("REFUSED {}: not a deploy candidate of the campaign in {} at {} Hz: {}; "
                                        "candidates there: {}",
                                        a.solver, a.campaign, runtime::campaign::rateLabel(v->rate_hz),
                                        r != v->rejected.end() ? fmt::format("{}", fmt::join(r->second, "; "))
                                                               : "the campaign did not run it",
                                        names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", "))));
      return 2;
    }
    DeployInfo::Campaign info;
    info.dir = fs::absolute(a.campaign).lexically_normal().string();
    info.rate_hz = v->rate_hz;
    info.timing = v->timing;
    info.scenarios_survived = c->scenarios;
    info.cycle_p99_us = c->cycle_p99_us;
    info.deadline_misses = c->deadline_misses;
    campaign = info;
    fmt::print(stderr, "telewalk deploy: the campaign in {} lists {} as a deploy candidate at {} Hz ({} scenarios "
                       "survived, cycle p99 {:.1f} us, {} deadline misses, timing {})\n", a.campaign, a.solver,
               runtime::campaign::rateLabel(v->rate_hz), c->scenarios, c->cycle_p99_us, c->deadline_misses, v->timing);
  }

  // 1. The recorded problems.
  std::string problems = a.problems;
  if (problems.empty()) {
    problems = (fs::temp_directory_path() / fmt::format("telewalk_deploy_qps_{}", ::getpid())).string();
    fs::remove_all(problems);
    fmt::print(stderr, "telewalk deploy: recording the walk of {} into {}\n", cfg.walk_config.string(), problems);
    WalkRunOptions wo;
    wo.config = cfg.walk_config;
    wo.record_qp = problems;
    const WalkSummary s = runWalk(wo);
    if (s.fell) {
      reportError("deploy", fmt::format("the recording walk fell ({}); cannot check", s.fall_reason));
      return 1;
    }
  }
  struct RemoveOnExit {  // a recording made here is removed whatever the outcome
    std::string dir;
    ~RemoveOnExit() {
      std::error_code ec;
      if (!dir.empty()) fs::remove_all(dir, ec);
    }
  } cleanup{a.problems.empty() ? problems : std::string()};
  std::vector<std::string> files;
  try {
    files = qp::listQpFiles(problems);
  } catch (const std::exception& e) {
    reportError("deploy", std::string("error: ") + e.what());
    return 2;
  }
  fmt::print(stderr, "telewalk deploy: solve check on {} problems with {}\n", files.size(), a.solver);
  SolveCheck sc;
  try {
    sc = runSolveCheck(files, *probe);
  } catch (const std::exception& e) {
    reportError("deploy", std::string("error: ") + e.what());
    return 2;
  }
  fmt::print(stderr, "telewalk deploy: cycle check, {} controller cycles\n", cfg.cycles);
  const CycleCheck cc = runCycleCheck(*robot, ctl_opt, qp::makeSolver(a.solver, cfg.settings), cfg.cycles);

  std::vector<std::string> failed;
  if (sc.problems == 0 || sc.compared == 0)
    failed.push_back(fmt::format("solve check failed: it compared nothing: {} problems, none with a recorded solved "
                                 "solution to compare the objective with; allowed: at least 1 (record them with "
                                 "`telewalk walk --record-qp`)",
                                 sc.problems));
  if (sc.failures > 0)
    failed.push_back(fmt::format("solve check failed: {} of {} problems not solved ({}); allowed 0", sc.failures,
                                 sc.problems, sc.failure_kinds));
  auto limit = [&](const char* what, double value, double max) {
    if (value > max)
      failed.push_back(fmt::format("solve check failed: worst {} {:.3e} > {:.3e} (by a factor {:.3g})", what, value, max,
                                   value / max));
  };
  limit("primal residual", sc.worst_primal, cfg.max_primal);
  limit("dual residual", sc.worst_dual, cfg.max_dual);
  limit("gap", sc.worst_gap, cfg.max_gap);
  limit("objective error against the recording", sc.worst_objective_error, cfg.max_objective_error);
  if (cc.held > 0)
    failed.push_back(fmt::format("cycle check failed: {} of {} cycles held the last references (QP not solved)", cc.held,
                                 cc.cycles));
  if (cc.p99_us * 1e-6 > budget)
    failed.push_back(fmt::format("cycle check failed: p99 cycle {:.1f} us > budget {:.3g} us ((1 - margin {}) x period "
                                 "{:.3g} us) by {:.1f} us ({:.1f}x)",
                                 cc.p99_us, budget * 1e6, cfg.margin, period * 1e6, cc.p99_us - budget * 1e6,
                                 cc.p99_us / (budget * 1e6)));

  const std::string figures = fmt::format(
      "solve check ({}): {} problems ({} compared with the recorded solution), {} failures, worst primal {:.2e}, dual "
      "{:.2e}, gap {:.2e}, objective error {:.2e} (limits {:.1e}, {:.1e}, {:.1e}, {:.1e})\n"
      "cycle check ({}): {} cycles, p50 {:.1f} us, p99 {:.1f} us, max {:.1f} us; p99 is {:.2f} % of the {:.3g} ms period "
      "(budget {:.0f} % at margin {})\n",
      a.solver, sc.problems, sc.compared, sc.failures, sc.worst_primal, sc.worst_dual, sc.worst_gap, sc.worst_objective_error,
      cfg.max_primal, cfg.max_dual, cfg.max_gap, cfg.max_objective_error, a.solver, cc.cycles, cc.p50_us, cc.p99_us, cc.max_us,
      100 * cc.p99_us * 1e-6 / period, period * 1e3, 100 * (1 - cfg.margin), cfg.margin);
  if (!failed.empty()) {
    fmt::print(stderr, "telewalk deploy: REFUSED {} ({} check{} failed); nothing written\n", a.solver, failed.size(),
               failed.size() == 1 ? "" : "s");
    for (const auto& f : failed) fmt::print(stderr, "  {}\n", f);
    fmt::print(stderr, "{}", figures);
    if (a.json) printJson(a, false, "", figures, failed);
    return 1;
  }

  fs::path out_toml;
  try {
    BundleContents b;
    b.walk_config = cfg.walk_config;
    b.robot = a.robot;
    b.solver = a.solver;
    b.settings = cfg.settings;
    b.info.telewalk_version = telewalkVersion();
    b.info.solver = a.solver;
    b.info.solver_library = probe->libraryVersion();
    b.info.cpu = cpuModel();
    b.info.written_utc = utcNow();
    b.info.period_s = period;  // the cycle check's: the bundle runs at it
    b.info.campaign = campaign;
    std::istringstream lines(figures);
    for (std::string line; std::getline(lines, line);) b.info.checks.push_back(line);
    std::vector<std::string> notes;
    out_toml = writeDeployBundle(a.out, b, &notes);
    for (const std::string& n : notes) fmt::print(stderr, "telewalk deploy: note: {}\n", n);
    // A recording made for this deploy is gone by now: the report says where it came from instead.
    const std::string problems_text =
        a.problems.empty() ? fmt::format("{} QPs recorded from the walk of `{}` for this deploy (not kept)", files.size(),
                                         cfg.walk_config.string())
                           : fmt::format("`{}`", fs::absolute(problems).lexically_normal().string());
    std::ofstream(fs::path(a.out) / "deploy_report.md")
        << "# Deploy " << a.solver << "\n\nProblems: " << problems_text << "; robot `" << a.robot << "` (copied into "
        << "`robot/`); config `" << a.config << "`; telewalk " << b.info.telewalk_version << "; CPU " << b.info.cpu
        << "; " << b.info.solver_library << "; written " << b.info.written_utc << ".\n\n```\n" << figures << "```\n";
  } catch (const std::exception& e) {
    reportError("deploy", std::string("error: ") + e.what());
    return 1;
  }
  if (a.json)
    printJson(a, true, out_toml.string(), figures, {});
  else
    fmt::print("telewalk deploy: ACCEPTED {}; wrote {}\n{}", a.solver, out_toml.string(), figures);
  return 0;
}

}  // namespace

void addDeployCommands(CLI::App& app, int& exit_code) {
  CLI::App* deploy = app.add_subcommand("deploy", "Check a QP solver on this machine, then write the controller configuration");
  static DeployArgs args;
  deploy->add_option("--solver", args.solver, "QP backend to deploy")->required();
  deploy->add_option("--robot", args.robot, "Robot description TOML (models/icub/robot.toml)")->required();
  deploy->add_option("--out", args.out, "Folder for controller.toml and deploy_report.md")->required();
  deploy->add_option("--config", args.config, "Deploy thresholds TOML")->capture_default_str();
  deploy->add_option("--problems", args.problems, "Recorded QP folder (default: record the walk of walk_config now)");
  deploy->add_option("--campaign", args.campaign,
                     "A campaign's results folder (its --dir): refuse a solver it did not list as a deploy candidate at "
                     "this rate, and write its figures into the bundle");
  deploy->add_flag("--json", args.json, "Print the outcome as one JSON object");
  deploy->add_flag("--force", args.force, "Write the bundle into an --out folder that is not empty");
  deploy->callback([&exit_code] { exit_code = runDeploy(args); });
}

}  // namespace telewalk::apps
