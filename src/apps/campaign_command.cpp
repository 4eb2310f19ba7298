// telewalk campaign --config config/campaign.toml [--solvers a,b] [--jobs N] [--json] [--report DIR] [--dir DIR]
//                   [--scenarios a,b] [--seeds 1,2] [--rates 100,1000] [--no-bisection] [--slurm [--slurm-args "..."]]
//                   [--retry-failed]
// Writes DIR/verdict.json (the deploy candidates per rate), which `telewalk deploy --campaign DIR` reads.
// telewalk campaign-job --dir DIR --list FILE --index I   (one Slurm array task; not for users)
//
// Parsing and printing only: the job list, the runners, the store and the table are runtime/campaign*.
#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <set>
#include <sstream>

#include "apps/cli_errors.hpp"
#include "apps/commands.hpp"
#include "apps/output_folder.hpp"
#include "io/config.hpp"
#include "io/json_writer.hpp"
#include "model/robot_model.hpp"
#include "runtime/assets.hpp"
#include "runtime/campaign.hpp"
#include "runtime/campaign_slurm.hpp"
#include "runtime/deploy_bundle.hpp"
#include "solvers/registry.hpp"

namespace telewalk::apps {

namespace {

namespace cp = runtime::campaign;

std::atomic<bool> g_interrupted{false};
extern "C" void onInterrupt(int) { g_interrupted = true; }

std::vector<std::string> splitComma(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string duration(double s) {
  if (s < 0) return "?";
  const long t = static_cast<long>(s + 0.5);
  return t >= 3600 ? fmt::format("{}h{:02}m", t / 3600, (t % 3600) / 60) : fmt::format("{}m{:02}s", t / 60, t % 60);
}

struct CampaignArgs {
  std::string config = "config/campaign.toml", solvers, scenarios, seeds, rates, engines, report, dir = "campaign", robot;
  std::string slurm_args;
  int jobs = 1, slurm_parallel = 0;
  double timeout_s = 0;
  bool json = false, force = false, slurm = false, no_bisection = false, retry_failed = false, report_only = false;
  /// The list options given on the command line that name nothing (`--seeds ''`): an error, not the
  /// campaign file's lists in their place.
  std::vector<std::string> given_empty;
};

/// Progress on stderr: a bar redrawn in place on a terminal, one line per finished job otherwise (CI logs).
void printProgress(const cp::ProgressEvent& e) {
  const bool tty = ::isatty(STDERR_FILENO);
  const int width = 30;
  const double frac = e.total > 0 ? static_cast<double>(e.done) / e.total : 0;
  const int fill = static_cast<int>(frac * width);
  const std::string eta = e.eta_s >= 0 ? duration(e.eta_s) : "?";
  if (tty) {
    fmt::print(stderr, "\r[{}{}] {}/{} jobs, {} failed{}, ETA {}   ", std::string(fill, '#'), std::string(width - fill, '.'),
               e.done, e.total, e.failed, e.skipped ? fmt::format(", {} reused", e.skipped) : "", eta);
    if (e.total > 0 && e.done == e.total) fmt::print(stderr, "\n");
  } else if (e.job && e.result) {
    const cp::JobResult& r = *e.result;
    const std::string what = !r.completed ? "FAILED (" + r.reason + ")" : r.fell ? "fell" : "ok";
    fmt::print(stderr, "campaign: [{}/{}] {} {} {:.1f} s, ETA {}\n", e.done, e.total, e.job->id, what, r.wall_s, eta);
  } else if (!e.job) {
    fmt::print(stderr, "campaign: {} jobs to run{}\n", e.total, e.skipped ? fmt::format(", {} done earlier", e.skipped) : "");
  }
  std::fflush(stderr);
}

int runCampaign(const CampaignArgs& a, const std::string& command) {
  const auto t0 = std::chrono::steady_clock::now();
  cp::CampaignSpec spec;
  const std::filesystem::path robot = a.robot.empty() ? std::filesystem::path() : runtime::resolveInputPath(a.robot);
  try {
    spec = cp::CampaignSpec::load(runtime::resolveInputPath(a.config), robot);
  } catch (const io::ConfigError& e) {
    reportError("campaign", e);
    return 2;
  } catch (const model::ModelError& e) {
    reportError("campaign", e);
    return 2;
  } catch (const std::invalid_argument& e) {
    reportError("campaign", e);
    return 2;
  }
  // Command-line narrowing of the campaign file (checked: a typo must not run an empty campaign).
  if (!a.given_empty.empty()) {
    reportError("campaign", fmt::format("{}: expected at least one comma-separated value, got none", a.given_empty.front()));
    return 2;
  }
  std::vector<std::string> solvers = spec.solvers;
  if (!a.solvers.empty()) {
    solvers = splitComma(a.solvers);
    const auto known = qp::registeredSolvers();
    for (const auto& s : solvers)
      if (std::find(known.begin(), known.end(), s) == known.end()) {
        reportError("campaign", fmt::format("--solvers: unknown solver '{}'; registered: {}", s, fmt::join(known, ", ")));
        return 2;
      }
    if (const std::string twice = cp::firstRepeated(solvers); !twice.empty()) {
      reportError("campaign", fmt::format("--solvers: solver {} listed twice", twice));
      return 2;
    }
  }
  if (!a.scenarios.empty()) {
    const auto want = splitComma(a.scenarios);
    if (const std::string twice = cp::firstRepeated(want); !twice.empty()) {
      reportError("campaign", fmt::format("--scenarios: scenario {} listed twice", twice));
      return 2;
    }
    std::vector<cp::Scenario> kept;
    for (const auto& w : want) {
      const auto it = std::find_if(spec.scenarios.begin(), spec.scenarios.end(), [&](const cp::Scenario& s) { return s.name == w; });
      if (it == spec.scenarios.end()) {
        std::vector<std::string> names;
        for (const auto& s : spec.scenarios) names.push_back(s.name);
        reportError("campaign", fmt::format("--scenarios: no scenario '{}' in {}; it has {}", w, a.config, fmt::join(names, ", ")));
        return 2;
      }
      kept.push_back(*it);
    }
    spec.scenarios = kept;
  }
  if (!a.seeds.empty()) {
    spec.seeds.clear();
    for (const auto& s : splitComma(a.seeds)) {
      try {
        std::size_t used = 0;
        const long long v = std::stoll(s, &used);
        if (used != s.size() || v < 0) throw std::invalid_argument(s);
        if (std::find(spec.seeds.begin(), spec.seeds.end(), v) != spec.seeds.end()) throw std::invalid_argument(s);
        spec.seeds.push_back(v);
      } catch (const std::exception&) {
        reportError("campaign", fmt::format("--seeds: expected distinct whole numbers >= 0, got '{}'", s));
        return 2;
      }
    }
  }
  if (!a.rates.empty()) {
    spec.rates_hz.clear();
    for (const auto& s : splitComma(a.rates)) {
      try {
        std::size_t used = 0;
        const double v = std::stod(s, &used);
        // The range of [walking] control_period_s: 1e-4 to 0.1 s.
        if (used != s.size() || !std::isfinite(v) || v < 10 || v > 10000) throw std::invalid_argument(s);
        for (double r : spec.rates_hz)
          if (cp::rateLabel(r) == cp::rateLabel(v)) throw std::invalid_argument(s);
        spec.rates_hz.push_back(v);
      } catch (const std::exception&) {
        reportError("campaign", fmt::format("--rates: expected distinct rates in [10, 10000] Hz, got '{}'", s));
        return 2;
      }
    }
    if (spec.rates_hz.empty()) {
      reportError("campaign", "--rates: expected at least one rate");
      return 2;
    }
  }
  if (!a.engines.empty()) {
    spec.engines.clear();
    for (const auto& s : splitComma(a.engines)) {
      if ((s != "simbody" && s != "mujoco") || std::find(spec.engines.begin(), spec.engines.end(), s) != spec.engines.end()) {
        reportError("campaign", fmt::format("--engines: expected distinct engines of simbody, mujoco, got '{}'", s));
        return 2;
      }
      spec.engines.push_back(s);
    }
    if (spec.engines.empty()) {
      reportError("campaign", "--engines: expected at least one engine");
      return 2;
    }
  }
  if (a.no_bisection) spec.bisection.enabled = false;
  if (a.timeout_s > 0) spec.timeout_s = a.timeout_s;
  if (!a.report.empty()) {
    if (const std::string why = checkFreshOutputFolder(a.report, a.force); !why.empty()) {
      reportError("campaign", fmt::format("--report {}", why));
      return 2;
    }
  }
  if (const std::string why = checkOutputFolder(a.dir); !why.empty()) {
    reportError("campaign", fmt::format("--dir {}", why));
    return 2;
  }
  cp::ReportContext ctx;
  ctx.command = command;
  ctx.cpu = runtime::cpuModel();
  ctx.jobs = a.slurm ? a.slurm_parallel : a.jobs;
  ctx.engine = a.slurm ? "slurm" : "local";
  for (const auto& s : solvers) ctx.libraries.emplace_back(s, qp::makeSolver(s)->libraryVersion());

  const cp::ResultStore store(std::filesystem::absolute(a.dir));
  g_interrupted = false;
  struct sigaction sa {};
  sa.sa_handler = onInterrupt;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  cp::CampaignResults results;
  try {
    if (a.report_only) {
      results = cp::collect(spec, solvers, store, robot);
    } else if (a.slurm) {
      cp::SlurmOptions so;
      so.sbatch_args = a.slurm_args;
      so.max_parallel = a.slurm_parallel;
      so.retry_failed = a.retry_failed;
      so.robot_override = robot;
      so.progress = printProgress;
      so.cancel = [] { return g_interrupted.load(); };
      so.log = [](const std::string& m) { fmt::print(stderr, "campaign: {}\n", m); };
      results = cp::runSlurm(spec, solvers, store, so);
    } else {
      cp::RunOptions ro;
      ro.jobs = a.jobs;
      ro.robot_override = robot;
      ro.retry_failed = a.retry_failed;
      ro.progress = printProgress;
      ro.cancel = [] { return g_interrupted.load(); };
      results = cp::runLocal(spec, solvers, store, ro);
    }
  } catch (const std::exception& e) {
    reportError("campaign", std::string("error: ") + e.what());
    return 1;
  }
  ::signal(SIGINT, SIG_DFL);
  ::signal(SIGTERM, SIG_DFL);
  if (results.cancelled) {
    fmt::print(stderr, "\ntelewalk campaign: interrupted; the finished jobs are kept in {}: run the same command "
                       "again to continue\n", store.dir().string());
    return 130;
  }
  ctx.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const cp::CampaignTable table = cp::aggregate(spec, results);
  try {
    // What deploy --campaign reads; rewritten by every run (and --report-only) of the campaign.
    cp::writeFileAtomically(store.dir() / "verdict.json", cp::verdictJson(table, spec.file.string()));
  } catch (const std::exception& e) {
    reportError("campaign", fmt::format("error: writing the verdict: {}", e.what()));
    return 1;
  }
  if (a.json) {
    io::JsonWriter w;
    cp::writeJson(table, ctx, w);
    fmt::print("{}\n", w.str());
  } else {
    fmt::print("campaign: {} jobs ({} run, {} from earlier), wall {:.0f} s, CPU {}\n\n{}", table.jobs_total,
               table.jobs_run, table.jobs_reused, ctx.wall_s, ctx.cpu, cp::markdownTable(table));
  }
  if (!a.report.empty()) {
    try {
      const bool plotted = cp::writeReport(a.report, table, results, ctx);
      fmt::print(stderr, "campaign: report in {}{}\n", (std::filesystem::path(a.report) / "report.md").string(),
                 plotted ? "" : " (plots not made: see plot.log)");
    } catch (const std::exception& e) {
      // On stderr only: under --json the table above is stdout's one object.
      fmt::print(stderr, "telewalk campaign: error: writing the report: {}\n", e.what());
      return 1;
    }
  }
  return table.failed.empty() ? 0 : 1;
}

}  // namespace

void addCampaignCommands(CLI::App& app, int& exit_code) {
  CLI::App* c = app.add_subcommand(
      "campaign", "Robustness campaign: scenarios x solvers x seeds and push bisection, locally or on Slurm");
  static CampaignArgs a;
  c->add_option("--config", a.config, "Campaign TOML")->capture_default_str();
  c->add_option("--solvers", a.solvers, "Comma-separated backends (default: the campaign's [campaign] solvers)");
  c->add_option("--scenarios", a.scenarios, "Comma-separated scenario names (default: all of the campaign file)");
  c->add_option("--seeds", a.seeds, "Comma-separated plant seeds (default: [campaign] seeds)");
  c->add_option("--rates", a.rates, "Comma-separated control rates in Hz (default: [campaign] rates_hz)");
  c->add_option("--engines", a.engines,
                "Comma-separated physics engines, simbody and/or mujoco (default: [campaign] engines, else simbody); "
                "rows of another engine than Simbody read solver@engine");
  c->add_option("--jobs", a.jobs, "Jobs run at once on this machine")->check(CLI::Range(1, 256))->capture_default_str();
  c->add_option("--dir", a.dir, "Results store (DIR/jobs/<id>.json); rerun with the same DIR to resume")->capture_default_str();
  c->add_option("--report", a.report,
                "Write report.md, CSV files and PNG plots to this folder (refused when not empty, unless --force)");
  c->add_flag("--force", a.force, "Write the --report into a folder that is not empty");
  c->add_option("--robot", a.robot, "Robot description TOML for every job instead of the configs' [robot]");
  c->add_option("--timeout", a.timeout_s, "Per-job timeout in seconds (default: [campaign] timeout_s)");
  c->add_flag("--no-bisection", a.no_bisection, "Skip the push bisection");
  c->add_flag("--retry-failed", a.retry_failed, "Run jobs recorded as failed again (else they are reported as they are)");
  c->add_flag("--report-only", a.report_only,
              "Run nothing: the table (and --report) from the jobs already in --dir; the others count as not run");
  c->add_flag("--slurm", a.slurm, "Submit the jobs as Slurm job arrays (sbatch) instead of running them here");
  c->add_option("--slurm-args", a.slurm_args, "Extra sbatch arguments, e.g. \"--partition=compute --time=00:30:00\"");
  c->add_option("--slurm-parallel", a.slurm_parallel, "Array tasks running at once (%K; 0: Slurm decides)");
  c->add_flag("--json", a.json, "Print the table as one JSON object");
  c->callback([&exit_code, c] {
    a.given_empty.clear();
    const std::pair<const char*, const std::string*> lists[] = {
        {"--solvers", &a.solvers}, {"--scenarios", &a.scenarios}, {"--seeds", &a.seeds}, {"--rates", &a.rates},
        {"--engines", &a.engines}};
    for (const auto& [option, value] : lists)
      if (c->count(option) > 0 && splitComma(*value).empty()) a.given_empty.push_back(option);
    std::string command = "telewalk campaign --config " + a.config;
    if (!a.solvers.empty()) command += " --solvers " + a.solvers;
    if (!a.scenarios.empty()) command += " --scenarios " + a.scenarios;
    if (!a.seeds.empty()) command += " --seeds " + a.seeds;
    if (!a.rates.empty()) command += " --rates " + a.rates;
    if (!a.engines.empty()) command += " --engines " + a.engines;
    if (a.no_bisection) command += " --no-bisection";
    if (a.report_only) command += " --report-only";
    if (a.slurm) command += " --slurm";
    else command += " --jobs " + std::to_string(a.jobs);
    exit_code = runCampaign(a, command);
  });

  CLI::App* job = app.add_subcommand("campaign-job", "One job of a campaign's job list (what a Slurm array task runs)");
  job->group("");  // not listed in --help: the campaign writes these calls itself
  static std::string dir, list;
  static int index = -1;
  job->add_option("--dir", dir, "The campaign's results store")->required();
  job->add_option("--list", list, "The round's job list")->required();
  job->add_option("--index", index, "Line of the list, from 0 (the array task id)")->required();
  job->callback([&exit_code] {
    try {
      const cp::Job j = cp::readJobListLine(list, index);
      const cp::ResultStore store(dir);
      const auto r = cp::runJob(j, std::filesystem::read_symlink("/proc/self/exe"), store, cp::slurmTaskPort(index));
      fmt::print("campaign-job {}: {}\n", j.id, r && r->completed ? "completed" : "failed: " + (r ? r->reason : ""));
      exit_code = 0;  // the result file says how the job went
    } catch (const std::exception& e) {
      reportError("campaign-job", e);
      exit_code = 2;
    }
  });
}

}  // namespace telewalk::apps
