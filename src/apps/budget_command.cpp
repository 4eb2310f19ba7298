// telewalk bench budget --config config/walk.toml [--solvers a,b] [--cycles N] [--rates 100,500,1000]
//                       [--cores 1|2|both] [--realtime off|on|both] [--threads 1|2|both] [--dcm config|instantaneous|mpc] [--json]
//                       [--write-profile FILE]   (cycle-time profiles for [sim] timing = "profile", issue 30)
//                       [--report DIR [--force]]
// The whole controller cycle (legged odometry, trajectory layer, DCM/MPC + ZMP-CoM, whole-body QP)
// in the perfect-tracking loop of bench/control/bench_controller.cpp (no simulator: it is excluded
// from the figures by construction), walking forward with a new goal every 3 s, per solver and per
// control rate (walking.control_period_s overridden to 1/rate). Reports cycle time p50/p99/max, the
// share of the period at p99, and deadline misses (cycles longer than the period) per 10 000 cycles.
// "1 core": the process pinned to one CPU (sched_setaffinity) for the run; "2 cores": no pinning.
// --realtime on|off|both: each row also with the real-time settings of runtime/realtime.hpp on the
// loop's thread (SCHED_FIFO 80, pinned to the first allowed CPU, mlockall), each reported as applied
// or refused.
// --threads 1|2|both: 1, everything on the loop's thread (replanning between cycles, untimed); 2, the
// robot computer's arrangement: replanning and the DCM MPC's QP on a worker thread (runtime/
// control_worker.hpp) on the second CPU, the loop on the first (with --cores 1 both share one CPU).
// --dcm config|instantaneous|mpc: the DCM controller (the MPC is what the worker takes off the loop).
// Each row's verdict: fits (p99 within the period, no held reference) with the share of the period left
// at p99, or does not fit and by how much. --report DIR: the cycle times (CSV) and a plot of them per
// rate with the period drawn as a line.
#include <fmt/format.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "apps/machine_interruptions.hpp"
#include "apps/cli_errors.hpp"
#include "apps/commands.hpp"
#include "apps/output_folder.hpp"
#include "runtime/deploy_bundle.hpp"
#include "runtime/realtime.hpp"
#include "runtime/ideal_cycles.hpp"
#include "runtime/run_recorder.hpp"
#include "control/solver_config.hpp"
#include "control/walking_controller.hpp"
#include "io/config.hpp"
#include "io/json_writer.hpp"
#include "model/robot_description.hpp"
#include "sim/cycle_timing.hpp"
#include "solvers/registry.hpp"

namespace telewalk::apps {

namespace {

struct BudgetArgs {
  std::string config = "config/walk.toml", solvers, rates = "100,500,1000", cores = "both", realtime = "off",
              threads = "1", dcm = "config", whole_body = "config";
  int cycles = 1000;
  bool json = false, paced = true;
  std::string write_profile;  // a cycle-time profile file per row ([sim] timing = "profile")
  std::string report;         // cycle_times.csv and cycle_times.png
  bool force = false;
};

struct BudgetRow {
  std::string solver, cores;
  int threads = 1;
  bool realtime = false;
  std::string realtime_settings;  // what was applied or refused (the loop's)
  std::string worker_realtime;    // the worker thread's
  control::WorkerStats worker;
  double planned_advance_m = 0;
  double rate_hz = 0;
  int cycles = 0;
  long held = 0, misses = 0;
  double p50_us = 0, p99_us = 0, max_us = 0;
  std::vector<double> cycle_s;  // per cycle, for --write-profile

  // The verdict: the cycle fits the period when its p99 is within it and no cycle held the last
  // references (a QP not solved). The margin is the share of the period left at p99 (negative: over).
  bool fits() const { return p99_us * 1e-6 * rate_hz <= 1.0 && held == 0; }
  double marginP99() const { return 1.0 - p99_us * 1e-6 * rate_hz; }
  std::string verdict() const {
    if (held > 0) return fmt::format("does not fit: {} held references", held);
    return fits() ? fmt::format("fits, {:.0f} % of the period left at p99", 100 * marginP99())
                  : fmt::format("does not fit: p99 over the period by {:.0f} %", -100 * marginP99());
  }
};

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

// --rates: each value read whole ("100hz" and "abc" are refused, not read as 100 and a bare "stod").
std::vector<double> parseRates(const std::string& s) {
  std::vector<double> out;
  for (const std::string& item : splitList(s)) {
    std::size_t used = 0;
    double r = 0;
    try {
      r = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || !(r > 0 && r <= 100000))
      throw std::invalid_argument(fmt::format("--rates: '{}' is not a control rate: expected comma-separated rates in "
                                              "(0, 1e5] Hz (e.g. 100,500,1000)", item));
    out.push_back(r);
  }
  if (out.empty()) throw std::invalid_argument("--rates: expected at least one rate in Hz (e.g. 100,500,1000)");
  return out;
}

BudgetRow runLoop(const model::RobotDescription& robot, control::WalkingControllerOptions options,
                  std::unique_ptr<qp::QpSolver> solver, double rate_hz, int cycles,
                  const std::optional<runtime::ControlWorkerOptions>& worker, bool paced) {
  const double dt = 1.0 / rate_hz;
  options.layers.trajectory.control_period_s = dt;
  runtime::IdealCycleOptions run_options;
  run_options.cycles = cycles;
  run_options.worker = worker;
  run_options.paced = paced;
  const runtime::IdealCycleRun run = runtime::runIdealCycles(robot, options, std::move(solver), run_options);
  BudgetRow row;
  row.held = run.held;
  for (double us : run.cycle_us)
    if (us * 1e-6 > dt) ++row.misses;
  const runtime::Percentiles p = runtime::percentiles(run.cycle_us);
  row.rate_hz = rate_hz;
  row.cycles = cycles;
  row.p50_us = p.p50;
  row.p99_us = p.p99;
  row.max_us = p.max;
  row.worker = run.worker;
  row.worker_realtime = run.worker_realtime;
  row.planned_advance_m = run.planned_advance_m;
  row.cycle_s.reserve(run.cycle_us.size());
  for (double us : run.cycle_us) row.cycle_s.push_back(1e-6 * us);
  return row;
}

constexpr const char* kPlotScript = R"PY(# Written by `telewalk bench budget --report`: the cycle times against the period.
import csv, sys, collections
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/cycle_times.csv")))
by_rate = collections.OrderedDict()
for r in rows:
    by_rate.setdefault(float(r["rate_hz"]), collections.OrderedDict()).setdefault(r["row"], []).append(float(r["cycle_us"]))
fig, axes = plt.subplots(len(by_rate), 1, figsize=(9, 1.2 + 0.5 * max(len(v) for v in by_rate.values()) * len(by_rate)),
                         squeeze=False)
for ax, (rate, series) in zip(axes[:, 0], by_rate.items()):
    labels = list(series)
    ax.boxplot([series[k] for k in labels], vert=False, whis=(1, 99), showfliers=True)
    ax.set_yticks(range(1, len(labels) + 1))
    ax.set_yticklabels(labels, fontsize=8)
    period_us = 1e6 / rate
    ax.axvline(period_us, color="red", ls="--", lw=1.2, label="period %.0f us (%g Hz)" % (period_us, rate))
    ax.set_xscale("log")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("controller cycle at %g Hz" % rate, fontsize=9)
axes[-1, 0].set_xlabel("cycle time [us] (box: quartiles, whiskers: p1-p99; red: the period)")
fig.tight_layout()
fig.savefig(d + "/cycle_times.png", dpi=110)
)PY";

// --report DIR: every row's cycle times and their plot with the period drawn; false when the plot failed.
bool writeBudgetReport(const std::filesystem::path& dir, const std::vector<BudgetRow>& rows) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  {
    std::ofstream csv(dir / "cycle_times.csv");
    csv << "row,solver,rate_hz,cores,threads,realtime,cycle,cycle_us\n";
    for (const BudgetRow& r : rows) {
      // No comma in the label: it is a CSV field.
      const std::string label = fmt::format("{} ({} core{}; {} thread{}{})", r.solver, r.cores, r.cores == "1" ? "" : "s",
                                            r.threads, r.threads == 1 ? "" : "s", r.realtime ? "; rt" : "");
      for (std::size_t k = 0; k < r.cycle_s.size(); ++k)
        csv << fmt::format("{},{},{},{},{},{},{},{:.3f}\n", label, r.solver, r.rate_hz, r.cores, r.threads,
                           r.realtime ? 1 : 0, k, 1e6 * r.cycle_s[k]);
    }
    if (!csv.flush()) throw std::runtime_error((dir / "cycle_times.csv").string() + ": cannot write");
  }
  std::ofstream(dir / "plot.py") << kPlotScript;
  const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}' > '{}' 2>&1", (dir / "plot.py").string(), dir.string(),
                                      (dir / "plot.log").string());
  return std::system(cmd.c_str()) == 0;
}

int runBudget(const BudgetArgs& a) {
  if (!a.report.empty())  // before the minutes of cycles
    if (const std::string why = checkFreshOutputFolder(a.report, a.force); !why.empty()) {
      reportError("bench budget", "--report " + why);
      return 2;
    }
  std::optional<model::RobotDescription> robot;
  control::WalkingControllerOptions options;
  std::vector<std::string> names;
  std::vector<double> rates;
  std::unique_ptr<io::ConfigFile> file;
  try {
    file = std::make_unique<io::ConfigFile>(io::ConfigFile::load(a.config));
    const io::ConfigTable root = file->root();
    robot.emplace(model::RobotDescription::load(root.table("robot").getFilePath("description")));
    options = control::WalkingControllerOptions::fromConfig(root, *robot);
    if (a.dcm == "mpc") options.layers.control.type = control::SimplifiedModelController::Type::Mpc;
    if (a.dcm == "instantaneous") options.layers.control.type = control::SimplifiedModelController::Type::Instantaneous;
    if (a.whole_body == "velocity") options.whole_body_mode = control::WholeBodyMode::Velocity;
    if (a.whole_body == "torque") options.whole_body_mode = control::WholeBodyMode::Torque;
    names = a.solvers.empty() ? qp::registeredSolvers() : splitList(a.solvers);
    for (const auto& n : names) (void)control::makeSolverFromConfig(root.table("solver"), n, "--solvers");
    rates = parseRates(a.rates);
  } catch (const io::ConfigError& e) {
    reportError("bench budget", e);
    return 2;
  } catch (const model::ModelError& e) {
    reportError("bench budget", e);
    return 2;
  } catch (const std::exception& e) {
    reportError("bench budget", std::string("error: ") + e.what());
    return 2;
  }
  std::vector<std::string> core_modes;
  if (a.cores == "1" || a.cores == "both") core_modes.push_back("1");
  if (a.cores == "2" || a.cores == "both") core_modes.push_back("2");
  cpu_set_t original;
  CPU_ZERO(&original);
  sched_getaffinity(0, sizeof original, &original);
  std::vector<BudgetRow> rows;
  const bool tty = isatty(2) != 0;
  std::vector<bool> rt_modes;
  if (a.realtime == "off" || a.realtime == "both") rt_modes.push_back(false);
  if (a.realtime == "on" || a.realtime == "both") rt_modes.push_back(true);
  const std::vector<int> original_cpus = runtime::currentAffinity();
  std::vector<int> thread_modes;
  if (a.threads == "1" || a.threads == "both") thread_modes.push_back(1);
  if (a.threads == "2" || a.threads == "both") thread_modes.push_back(2);
  // The loop's CPU (the first allowed one): how often the OS takes it away, for reading the p99s below.
  MachineInterruptions interruptions;
  {
    cpu_set_t one;
    CPU_ZERO(&one);
    if (!original_cpus.empty()) CPU_SET(original_cpus.front(), &one);
    if (!original_cpus.empty()) sched_setaffinity(0, sizeof one, &one);
    interruptions = measureInterruptions(0.5);
    sched_setaffinity(0, sizeof original, &original);
  }
  const std::size_t total = names.size() * rates.size() * core_modes.size() * rt_modes.size() * thread_modes.size();
  for (const bool rt : rt_modes)
  for (const auto& cores : core_modes) {
    if (cores == "1") {
      cpu_set_t one;
      CPU_ZERO(&one);
      for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &original)) {
          CPU_SET(c, &one);
          break;
        }
      sched_setaffinity(0, sizeof one, &one);
    } else {
      sched_setaffinity(0, sizeof original, &original);
    }
    std::string rt_summary = "off";
    if (rt) {
      runtime::RealTimeRequest req;
      // Pinned to the first CPU: with 2 cores and 2 threads the worker takes the second.
      req.cpu = !original_cpus.empty() ? original_cpus.front() : -1;
      rt_summary = runtime::applyRealTime(req).summary();
      fmt::print(stderr, "bench budget: real-time settings: {}\n", rt_summary);
    }
    // The worker: on the second allowed CPU with 2 cores (the loop keeps the first), else beside the loop.
    std::optional<runtime::ControlWorkerOptions> worker_options{runtime::ControlWorkerOptions{}};
    worker_options->apply_thread_settings = true;
    worker_options->thread_settings.fifo = rt;
    worker_options->thread_settings.cpu =
        original_cpus.size() > 1 && cores == "2" ? original_cpus[1] : (original_cpus.empty() ? -1 : original_cpus.front());
    for (const int threads : thread_modes)
    for (const auto& n : names)
      for (double r : rates) {
        fmt::print(stderr, "{}bench budget [{}/{}] {} at {:.0f} Hz on {} core{}, {} thread{}{}", tty ? "\r\033[K" : "",
                   rows.size() + 1, total, n, r, cores, cores == "1" ? "" : "s", threads, threads == 1 ? "" : "s",
                   tty ? "" : "\n");
        std::fflush(stderr);
        auto solver = control::makeSolverFromConfig(file->root().table("solver"), n);
        BudgetRow row = runLoop(*robot, options, std::move(solver), r, a.cycles,
                                threads == 2 ? worker_options : std::nullopt, a.paced);
        row.solver = n;
        row.cores = cores;
        row.threads = threads;
        row.realtime = rt;
        row.realtime_settings = rt_summary;
        rows.push_back(row);
      }
    if (rt) runtime::revertRealTime(original_cpus);
  }
  sched_setaffinity(0, sizeof original, &original);
  if (tty) fmt::print(stderr, "\r\033[K");
  if (!a.write_profile.empty()) {
    // One file per row: FILE itself for a single row, else FILE's stem + -solver-RATEhz[-...] per row.
    const std::filesystem::path base(a.write_profile);
    for (const auto& r : rows) {
      std::filesystem::path out = base;
      if (rows.size() > 1) {
        std::string stem = fmt::format("{}-{}-{:.0f}hz", base.stem().string(), r.solver, r.rate_hz);
        if (core_modes.size() > 1) stem += "-" + r.cores + "core";
        if (thread_modes.size() > 1) stem += fmt::format("-{}thread", r.threads);
        if (rt_modes.size() > 1) stem += r.realtime ? "-rt" : "";
        out = base.parent_path() / (stem + base.extension().string());
      }
      sim::CycleTimeProfile p;
      p.solver = r.solver;
      p.period_s = 1.0 / r.rate_hz;
      p.source = fmt::format("telewalk bench budget, {} cycles, {} core(s), {} thread(s), realtime {}, {}", r.cycles,
                             r.cores, r.threads, r.realtime ? "on" : "off", a.paced ? "paced" : "unpaced");
      p.cycle_times_s = r.cycle_s;
      try {
        p.write(out);
      } catch (const std::exception& e) {
        reportError("bench budget", e);
        return 2;
      }
      fmt::print(stderr, "bench budget: cycle-time profile of {} at {:.0f} Hz written to {}\n", r.solver, r.rate_hz,
                 out.string());
    }
  }
  if (!a.report.empty()) {
    try {
      const bool plotted = writeBudgetReport(a.report, rows);
      fmt::print(stderr, "bench budget: cycle times in {}{}\n", (std::filesystem::path(a.report) / "cycle_times.csv").string(),
                 plotted ? ", plot cycle_times.png" : " (plot not made: see plot.log; needs python3-matplotlib)");
    } catch (const std::exception& e) {
      reportError("bench budget", fmt::format("error: writing the report: {}", e.what()));
      return 1;
    }
  }
  if (a.json) {
    io::JsonWriter w;
    w.beginObject();
    w.field("telewalk_version", runtime::telewalkVersion());
    w.field("config", a.config);
    w.field("cycles", a.cycles);
    w.field("paced", a.paced);
    w.field("dcm_controller", options.layers.control.type == control::SimplifiedModelController::Type::Mpc ? "mpc" : "instantaneous");
    w.field("whole_body_mode", control::toString(options.whole_body_mode));
    writeJson(w, interruptions);
    w.key("results");
    w.beginArray();
    for (const auto& r : rows) {
      w.beginObject();
      w.field("solver", r.solver);
      w.field("cores", std::stoi(r.cores));
      w.field("threads", r.threads);
      w.field("realtime", r.realtime);
      w.field("realtime_settings", r.realtime_settings);
      w.field("rate_hz", r.rate_hz);
      w.field("cycle_p50_us", r.p50_us);
      w.field("cycle_p99_us", r.p99_us);
      w.field("cycle_max_us", r.max_us);
      w.field("period_share_p99", r.p99_us * 1e-6 * r.rate_hz);
      w.field("deadline_misses_per_10000", 1e4 * static_cast<double>(r.misses) / r.cycles);
      w.field("held_references", r.held);
      w.field("planned_advance_m", r.planned_advance_m);
      w.field("fits", r.fits());
      w.field("margin_p99", r.marginP99());
      w.field("verdict", r.verdict());
      if (r.threads == 2) runtime::writeWorkerJson(w, "worker", r.worker, r.worker_realtime);
      w.endObject();
    }
    w.endArray();
    w.endObject();
    fmt::print("{}\n", w.str());
  } else {
    fmt::print("bench budget: {} controller cycles per row, perfect tracking (no simulator), {}, DCM {}, {} whole-body layer\n",
               a.cycles, a.config,
               options.layers.control.type == control::SimplifiedModelController::Type::Mpc ? "mpc" : "instantaneous",
               control::toString(options.whole_body_mode));
    fmt::print("machine interruptions on the loop's CPU: {}\n", describe(interruptions));
    fmt::print("{:<12} {:>5} {:>7} {:>3} {:>7} {:>10} {:>10} {:>10} {:>12} {:>14} {:>6}  {:<44}  {}\n", "solver", "cores",
               "threads", "rt", "rate Hz", "p50 us", "p99 us", "max us", "p99/period", "misses/10000", "held", "verdict",
               "worker");
    for (const auto& r : rows)
      fmt::print("{:<12} {:>5} {:>7} {:>3} {:>7.0f} {:>10.1f} {:>10.1f} {:>10.1f} {:>11.1f}% {:>14.1f} {:>6}  {:<44}  {}\n",
                 r.solver, r.cores, r.threads, r.realtime ? "on" : "off", r.rate_hz, r.p50_us, r.p99_us, r.max_us,
                 100 * r.p99_us * 1e-6 * r.rate_hz, 1e4 * static_cast<double>(r.misses) / r.cycles, r.held, r.verdict(),
                 r.threads == 1 ? std::string("-") : runtime::describeWorker(r.worker));
    for (const bool rt : rt_modes)
      if (rt) {
        fmt::print("real-time settings (rt on): loop {}\n", rows.empty() ? "" : rows.back().realtime_settings);
        for (const auto& r : rows)
          if (r.realtime && r.threads == 2) {
            fmt::print("real-time settings (rt on): worker {}\n", r.worker_realtime);
            break;
          }
      }
  }
  return 0;
}

}  // namespace

void addBenchBudgetCommand(CLI::App& bench, int& exit_code) {
  CLI::App* budget = bench.add_subcommand("budget", "Controller cycle time against the period at 100/500/1000 Hz, per solver");
  static BudgetArgs args;
  budget->add_option("--config", args.config, "Walk configuration TOML")->capture_default_str();
  budget->add_option("--solvers", args.solvers, "Comma-separated backends (default: all registered)");
  budget->add_option("--cycles", args.cycles, "Controller cycles per row")->check(CLI::Range(10, 10000000))->capture_default_str();
  budget->add_option("--rates", args.rates, "Comma-separated control rates in Hz")->capture_default_str();
  budget->add_option("--cores", args.cores, "1 (pinned to one CPU), 2 (unpinned) or both")
      ->check(CLI::IsMember({"1", "2", "both"}))
      ->capture_default_str();
  budget->add_option("--realtime", args.realtime,
                     "off, on (SCHED_FIFO 80, pinned, mlockall on the loop's thread; each reported) or both")
      ->check(CLI::IsMember({"off", "on", "both"}))
      ->capture_default_str();
  budget->add_option("--threads", args.threads,
                     "1 (all on the loop's thread), 2 (replanning and the DCM MPC on a worker thread) or both")
      ->check(CLI::IsMember({"1", "2", "both"}))
      ->capture_default_str();
  budget->add_option("--whole-body", args.whole_body, "Whole-body layer: config (the file's), velocity or torque")
      ->check(CLI::IsMember({"config", "velocity", "torque"}))
      ->capture_default_str();
  budget->add_option("--dcm", args.dcm, "DCM controller: config (the file's), instantaneous or mpc")
      ->check(CLI::IsMember({"config", "instantaneous", "mpc"}))
      ->capture_default_str();
  budget->add_flag("--paced,!--unpaced", args.paced,
                   "Start each cycle at its period in wall time, as on the robot (default); --unpaced: back to back")
      ->capture_default_str();
  budget->add_flag("--json", args.json, "Print the results as one JSON object");
  budget->add_option("--report", args.report,
                     "Write cycle_times.csv and cycle_times.png (each row's cycles, the period as a line) to this folder "
                     "(refused when not empty, unless --force)");
  budget->add_flag("--force", args.force, "Write the --report into a folder that is not empty");
  budget->add_option("--write-profile", args.write_profile,
                     "Write each row's cycle times as a cycle-time profile for [sim] timing = \"profile\" (one row: "
                     "this file; several: FILE's stem + -SOLVER-RATEhz per row)");
  budget->callback([&exit_code] { exit_code = runBudget(args); });
}

}  // namespace telewalk::apps
