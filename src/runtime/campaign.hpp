#pragma once
// The robustness campaign (`telewalk campaign`, issue 15): which solver does the robot survive with.
//
// A campaign is a job list: scenarios x solvers x seeds x control rates, each a `telewalk walk --json`
// (or `telewalk demo --json`) child process on a generated config (the rate's [walking]
// control_period_s, the campaign's [sim] timing: time-true by default, so a solver too slow for a
// rate misses deadlines and the robot feels it), plus push-bisection chains (solver x direction x
// support phase, at one rate) whose probes are jobs too. The table ends with a verdict per rate: the
// solvers that survived every scenario without a deadline miss ("deploy candidates"), and why each
// other one is not; `telewalk deploy --campaign DIR` reads it (DIR/verdict.json). Every finished job leaves DIR/jobs/<id>.json (written
// atomically: temp file + rename), so a campaign that is interrupted continues where it stopped, and a
// job that crashed or timed out is recorded as failed (exit code, signal, stderr tail), not lost.
// The jobs run locally (`runLocal`, N at a time) or as Slurm job arrays (campaign_slurm.hpp); either
// way the results are the same files and `aggregate` turns them into the table.
//
// config/campaign.toml (see its comments) defines the scenarios as a base walk config plus overrides of
// its tables; the campaign config holds no robot number (the robot is the base config's, or --robot).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace telewalk::io {
class JsonWriter;
class ConfigTable;
}

namespace telewalk::runtime::campaign {

namespace fs = std::filesystem;

/// One scenario: `kind` walk (telewalk walk) or teleop (telewalk demo: the scripted operator over the
/// link), its base config, and the merged config text (base + the scenario's override tables).
struct Scenario {
  std::string name;
  std::string description;
  std::string kind = "walk";  ///< "walk" or "teleop"
  fs::path base_config;
  bool seeded = true;          ///< false: deterministic (the ideal plant), run once, not per seed
  std::string config_text;     ///< the job's TOML without the seed (paths made absolute)
};

/// Push bisection: for each solver, direction and support phase, the largest impulse [N s] survived:
/// from `first_probe_ns` the impulse doubles until the robot falls (at most `ceiling_ns`), then the
/// interval [survived, fell] is halved down to `tolerance_ns`; at most `max_probes` runs per chain.
/// Surviving the ceiling is reported as a lower bound, never as a measured limit.
struct BisectionSpec {
  bool enabled = true;
  fs::path base_config;
  std::string config_text;                 ///< base + overrides, without the push
  std::vector<std::string> directions;     ///< "forward", "backward", "left", "right"
  std::vector<std::string> phases;         ///< "single", "double"
  double first_probe_ns = 8;
  double ceiling_ns = 200;
  double tolerance_ns = 0.5;
  int max_probes = 16;
  double rate_hz = 100;                    ///< the control rate of every probe
  double earliest_s = 2.0;                 ///< the push starts at the first instant of its phase after this
  double duration_s = 0.1;
  std::int64_t seed = 1;                   ///< the plant seed of every probe
};

struct CampaignSpec {
  fs::path file;
  std::vector<std::string> solvers;
  /// Physics engines every scenario and push chain runs on ([sim] engine of each job): "simbody" (the
  /// default) and/or "mujoco". Rows, chains and the verdict key on "solver@engine" for an engine other
  /// than Simbody (engineLabel), so a solver is listed per engine and Simbody's ids stay as they were.
  std::vector<std::string> engines = {"simbody"};
  /// Whole-body layers every scenario and chain runs with ([whole_body] mode of each job): "velocity"
  /// (the default) and/or "torque"; a torque job's label ends in "+torque" ("active-set+torque",
  /// "active-set@mujoco+torque"), velocity jobs keep their labels and ids.
  std::vector<std::string> whole_body_modes = {"velocity"};
  std::vector<std::int64_t> seeds;
  double timeout_s = 900;              ///< per job; then it is killed and recorded as failed
  double success_final_error_m = 0.1;  ///< a walk succeeds if it completes, does not fall, and ends this close
  /// A deploy candidate may miss at most this share of its cycles' deadlines per scenario (the control
  /// board holds the last references through a miss; the run must still succeed). 0: none.
  double max_deadline_miss_ratio = 0.001;
  std::vector<double> rates_hz = {100};  ///< control rates: each job's [walking] control_period_s = 1 / rate
  /// [sim] timing keys every job gets (sim::CycleTimingOptions): "ideal" | "measured" | "profile".
  std::string timing = "measured";
  std::string deadline_policy;         ///< "" : the base config's (default "hold")
  double cpu_scale = 0;                ///< 0: the base config's (default 1)
  fs::path timing_profile;             ///< profile mode: the profile file, or a pattern with {solver} and {rate}
  double constant_cycle_time_s = 0;    ///< profile mode without a file
  std::vector<Scenario> scenarios;
  BisectionSpec bisection;

  /// Loads and validates a campaign TOML: every scenario's merged config is loaded as the walk would
  /// load it, and an error in an override names the campaign file, the override's line and key.
  /// `robot_override`: a robot TOML to validate the configs with (as `walk --robot`). Throws io::ConfigError.
  static CampaignSpec load(const fs::path& file, const fs::path& robot_override = {});
};

/// Direction of a push in degrees (yaw in W): forward 0, left 90, backward 180, right -90.
double directionDeg(const std::string& direction);

/// The job config of `text` at `rate_hz` with the campaign's timing: [walking] control_period_s,
/// [sim] max_step_s (at most the period) and the [sim] timing keys.
/// `solver` may be a row label (engineLabel): its engine goes into [sim] engine.
std::string withRate(const CampaignSpec& spec, const std::string& text, double rate_hz, const std::string& solver);
/// The campaign's timing_profile for `solver` at `rate_hz` ({solver} and {rate} substituted).
fs::path timingProfileFor(const CampaignSpec& spec, const std::string& solver, double rate_hz);
/// "100", "500", "1000" (rates in ids and tables).
std::string rateLabel(double rate_hz);
/// Reads the [campaign] table into `spec` (solvers, engines, modes, seeds, rates, timing; every list
/// without repeats). Throws io::ConfigError at the key.
void readCampaignTable(const io::ConfigTable& c, CampaignSpec& spec);
/// The [scenarios] table's names in file order, each checked with isSafeName (else io::ConfigError at
/// its line).
std::vector<std::string> scenarioNames(const io::ConfigTable& scenarios);
/// A name that may go into file names: [A-Za-z0-9_-]+ (no '/', no '..', not empty, not hidden).
bool isSafeName(std::string_view name);
/// The first name that occurs twice in `names`, or empty.
std::string firstRepeated(const std::vector<std::string>& names);
/// The row label of `solver` on `engine`: the solver itself on Simbody, "solver@engine" otherwise.
std::string engineLabel(const std::string& solver, const std::string& engine);
/// The solver and the engine of a row label (engineLabel's inverse; a mode suffix is ignored).
std::pair<std::string, std::string> splitEngineLabel(const std::string& label);
/// The label with its whole-body mode: unchanged for "velocity", "label+mode" otherwise; and its inverse.
std::string modeLabel(const std::string& label, const std::string& mode);
std::string labelMode(const std::string& label);
/// Every row label of a campaign: solvers x engines x whole-body modes.
std::vector<std::string> runLabels(const CampaignSpec& spec, const std::vector<std::string>& solvers);

/// One child process of the campaign.
struct Job {
  std::string id;          ///< readable and content-addressed: "<scenario>.<solver>.<rate>hz.s<seed>-<hash>"
  std::string scenario;    ///< scenario name, or "push" for bisection probes
  std::string solver;
  std::string kind = "walk";
  std::int64_t seed = 0;
  double rate_hz = 100;
  // Push probes.
  std::string direction, phase;
  double impulse_ns = 0;
  std::string config_text;        ///< written to DIR/jobs/<id>.toml before the job runs
  std::vector<std::string> args;  ///< after the executable; "{CONFIG}", "{PORT}", "{DIR}" substituted at run time
  double timeout_s = 900;
};

/// A finished job. `completed`: the child printed a parseable summary (the robot may still have
/// fallen); otherwise the job failed (crash, timeout, bad config) and `reason` says how.
struct JobResult {
  std::string id;
  bool completed = false;
  std::string reason;  ///< failures: "exit 2", "signal 9", "timeout after 900 s", "no summary"
  int exit_code = -1, signal = 0;
  bool timed_out = false;
  double wall_s = 0;
  std::string stderr_tail;
  // From the summary.
  bool fell = false, scenario_completed = false;
  double fall_time_s = 0;
  bool has_final_error = false;
  double final_error_m = 0;
  long qp_solves = 0, qp_failures = 0;
  double qp_p50_us = 0, qp_p99_us = 0, cycle_p50_us = 0, cycle_p99_us = 0;
  double simulated_s = 0;
  // Time-true simulation (the summary's "timing"; absent: an ideal run of a telewalk without it).
  bool has_timing = false;
  std::string timing_mode;
  long timing_cycles = 0, deadline_misses = 0, dropped_references = 0;
  double computation_p99_ms = 0, delay_p99_ms = 0;
  int pushes_applied = 0;
  double push_time_s = -1;
  std::string solver_reported;
};

/// Success of a run: completed, the scenario ran to its end, no fall, and (walks) the final error in bound.
bool succeeded(const JobResult& r, double success_final_error_m);
/// Survival of a push probe: completed, no fall, and the push was applied.
bool survived(const JobResult& r);

/// The results on disk: DIR/jobs/<id>.json.
class ResultStore {
 public:
  explicit ResultStore(fs::path dir);
  const fs::path& dir() const { return dir_; }
  fs::path jobsDir() const { return dir_ / "jobs"; }
  std::optional<JobResult> load(const std::string& id) const;
  /// Atomic: written to a temporary file in the same folder, then renamed over the final name.
  void save(const JobResult& r, const std::string& summary_json) const;
  void forget(const std::string& id) const;

 private:
  fs::path dir_;
};

/// Writes `text` to `path` atomically (temp file + fsync + rename).
void writeFileAtomically(const fs::path& path, const std::string& text);

/// The scenario jobs (scenarios x solvers x seeds x rates; an unseeded scenario once per solver and rate).
std::vector<Job> expandScenarioJobs(const CampaignSpec& spec, const std::vector<std::string>& solvers,
                                    const fs::path& robot_override = {});

/// Bisection on a survival oracle, one probe at a time, resumable from recorded probes (the sequence
/// of probes is a function of the outcomes only, so replaying stored outcomes gives the same chain).
/// First the bracket: `first_ns`, then doubling after each survival (the last step clipped to the
/// ceiling) until a fall; then halving [lo, hi] down to the tolerance.
/// Invariant: `lo` survived (0 is assumed survivable); `hi`, once a fall was seen, did not.
class PushBisection {
 public:
  PushBisection(double first_ns, double ceiling_ns, double tolerance_ns, int max_probes);
  /// The next impulse to probe, or nullopt when done (or out of probes).
  std::optional<double> next() const;
  void record(double impulse_ns, bool survived);
  bool done() const { return !next().has_value(); }
  double limit() const { return lo_; }          ///< largest impulse known survived
  bool fellOnce() const { return fell_; }       ///< a fall was seen: the limit is bracketed
  double firstFailure() const { return hi_; }   ///< smallest impulse known to fail (meaningful if fellOnce())
  /// Survived the ceiling: no limit found below it (the limit is ">= ceiling", not a measurement).
  bool survivedCeiling() const { return !fell_ && lo_ >= ceiling_ - 1e-9; }
  /// The bracket [limit, firstFailure] is within the tolerance (or the ceiling survived).
  bool converged() const { return survivedCeiling() || (fell_ && hi_ - lo_ <= tol_ + 1e-9); }
  double ceiling() const { return ceiling_; }
  int probes() const { return probes_; }

 private:
  double first_, ceiling_, tol_;
  int max_probes_;
  double lo_ = 0, hi_ = 0;
  bool fell_ = false;
  int probes_ = 0;
};

/// One bisection chain: a solver, a direction, a phase (at the bisection's rate).
struct PushChain {
  std::string solver, direction, phase;
  double rate_hz = 100;
  PushBisection bisection;
  bool broken = false;  ///< a probe failed as a job (crash, timeout): the chain stops, reported
  std::string broken_reason;
};

std::vector<PushChain> makeChains(const CampaignSpec& spec, const std::vector<std::string>& solvers);
Job makeProbeJob(const CampaignSpec& spec, const PushChain& chain, double impulse_ns,
                 const fs::path& robot_override = {});

/// Runs one job as a child process of `executable` (stdout captured, stderr kept, its own process
/// group, killed after its timeout) and stores its result. `port` substitutes "{PORT}" (teleop jobs).
/// Returns the result (also saved). `cancel` is polled; when it returns true the child is killed and
/// nothing is stored (the job runs again on resume).
std::optional<JobResult> runJob(const Job& job, const fs::path& executable, const ResultStore& store, int port,
                                const std::function<bool()>& cancel = {});

struct ProgressEvent {
  const Job* job = nullptr;
  const JobResult* result = nullptr;
  int done = 0, total = 0, failed = 0, skipped = 0;
  double eta_s = -1;
};

struct RunOptions {
  int jobs = 1;                ///< parallel child processes
  fs::path executable;         ///< the telewalk binary (default: /proc/self/exe)
  fs::path robot_override;
  bool retry_failed = false;   ///< rerun jobs recorded as failed (else they are reported as they are)
  std::function<void(const ProgressEvent&)> progress;
  std::function<bool()> cancel;  ///< e.g. set by SIGINT: running children are killed, the store stays
};

/// Everything the table is made from: results by job id, chains replayed.
struct CampaignResults {
  std::vector<Job> scenario_jobs;
  std::map<std::string, JobResult> results;  ///< by job id (scenario jobs and probes)
  std::vector<PushChain> chains;
  std::map<std::string, std::vector<std::pair<double, std::string>>> chain_probes;  ///< chain key -> (impulse, job id)
  int jobs_run = 0, jobs_reused = 0;
  bool cancelled = false;
};

std::string chainKey(const PushChain& c);

/// Runs what is not in the store yet, `options.jobs` at a time (bisection probes are sequential per
/// chain, chains run in parallel with the scenario jobs), and returns everything.
CampaignResults runLocal(const CampaignSpec& spec, const std::vector<std::string>& solvers, const ResultStore& store,
                         const RunOptions& options);

/// Replays the store without running anything (a Slurm gather, or a report of a finished campaign).
CampaignResults collect(const CampaignSpec& spec, const std::vector<std::string>& solvers, const ResultStore& store,
                        const fs::path& robot_override = {});

/// One row of the table: a solver on a scenario at a rate, over its seeds.
struct ScenarioRow {
  std::string solver, scenario, kind;
  double rate_hz = 100;
  int runs = 0, succeeded = 0, falls = 0, failed_jobs = 0, missing = 0;
  long deadline_misses = 0;   ///< summed over the runs
  int runs_with_misses = 0;   ///< runs with at least one deadline miss
  int runs_timed = 0;         ///< runs that reported a time-true "timing" (the others: ideal, misses unseen)
  long timed_cycles = 0;      ///< controller cycles of those runs
  double final_error_mean_m = -1, final_error_max_m = -1;  ///< over completed walks (-1: none)
  long qp_solves = 0, qp_failures = 0;
  double qp_p50_us = -1, qp_p99_us = -1, cycle_p50_us = -1, cycle_p99_us = -1;  ///< median p50, worst p99
  double successRate() const { return runs > 0 ? static_cast<double>(succeeded) / runs : 0; }
};

/// A solver at a rate over every scenario: the verdict's input.
struct RateRow {
  std::string solver;
  double rate_hz = 100;
  int scenarios = 0, scenarios_survived = 0;  ///< survived: every run of the scenario succeeded
  int runs = 0, succeeded = 0, falls = 0, failed_jobs = 0, missing = 0;
  long deadline_misses = 0;
  int runs_with_misses = 0, runs_timed = 0;
  long timed_cycles = 0;
  double cycle_p99_us = -1;                   ///< worst over the runs
  double periodUs() const { return 1e6 / rate_hz; }
};

/// Per rate: the solvers that survived every scenario with no deadline miss, and why the others did not.
struct RateVerdict {
  double rate_hz = 100;
  std::string timing;  ///< the campaign's [sim] timing
  struct Candidate {
    std::string solver;
    int scenarios = 0;
    double cycle_p99_us = -1;
    long deadline_misses = 0;
  };
  std::vector<Candidate> candidates;
  std::vector<std::pair<std::string, std::vector<std::string>>> rejected;  ///< solver -> reasons
};

struct PushRow {
  std::string solver, direction, phase;
  double rate_hz = 100;
  double limit_ns = 0;        ///< largest survived impulse
  double first_fall_ns = 0;   ///< smallest impulse that made it fall (if fell)
  bool fell = false;          ///< a fall was seen: the limit is bracketed within the tolerance when complete
  bool at_ceiling = false;    ///< survived the ceiling: no limit found (">= ceiling")
  double ceiling_ns = 0;
  bool complete = false;      ///< bisection finished (converged, not out of probes)
  int probes = 0;
  std::string broken_reason;  ///< a probe failed as a job
};

struct FailedJob {
  std::string id, reason, stderr_tail;
  int exit_code = -1;
};

struct CampaignTable {
  std::vector<ScenarioRow> rows;
  std::vector<RateRow> by_rate;
  std::vector<RateVerdict> verdict;
  std::string timing;
  double max_deadline_miss_ratio = 0;  ///< the campaign's tolerance the verdict used
  std::vector<PushRow> pushes;
  std::vector<FailedJob> failed;
  int jobs_total = 0, jobs_run = 0, jobs_reused = 0;
};

CampaignTable aggregate(const CampaignSpec& spec, const CampaignResults& results);

/// The verdict from the scenario rows (`aggregate` calls it). A solver is a candidate at a rate iff
/// every run of every scenario there was run, succeeded (no fall, scenario completed, final error in
/// bound) and missed at most `max_miss_ratio` of each scenario's cycles' deadlines, and its worst cycle
/// p99 is within the period.
std::vector<RateVerdict> decideVerdict(const std::vector<ScenarioRow>& rows, const std::string& timing,
                                       double max_miss_ratio = 0);
/// The scenario rows summed per solver and rate (a scenario counts as survived when every run of it
/// succeeded with at most `max_miss_ratio` of its cycles' deadlines missed).
std::vector<RateRow> perRate(const std::vector<ScenarioRow>& rows, double max_miss_ratio = 0);

/// DIR/verdict.json: what `telewalk deploy --campaign DIR` reads.
std::string verdictJson(const CampaignTable& t, const std::string& campaign_file);
/// Reads DIR/verdict.json; throws std::runtime_error naming the file when it is missing or malformed.
std::vector<RateVerdict> readVerdict(const fs::path& dir);

/// The run's context for the report and the JSON: CPU, library versions, command, wall time.
struct ReportContext {
  std::string command;
  std::string cpu;
  std::vector<std::pair<std::string, std::string>> libraries;
  double wall_s = 0;
  int jobs = 1;
  std::string engine = "local";  ///< "local" or "slurm"
};

/// The engine axis's finding: a scenario that a solver survives (every run succeeded) on one engine and
/// not on another, at the same rate. One line each: "<rate> Hz, <solver>, <scenario>: survives on
/// simbody (2/2), not on mujoco (0/2: 1 fall, ...)". Empty with one engine.
std::vector<std::string> engineDifferences(const CampaignTable& t);

std::string markdownTable(const CampaignTable& t);
/// The verdict section alone (Markdown).
std::string markdownVerdict(const CampaignTable& t);
void writeJson(const CampaignTable& t, const ReportContext& ctx, io::JsonWriter& w);
/// DIR/report.md, results.csv, push_limits.csv, runs.csv, plot.py and its PNGs (success.png,
/// push_limits.png, qp_time.png); returns false if the plots could not be drawn (the report says so).
bool writeReport(const fs::path& dir, const CampaignTable& t, const CampaignResults& results,
                 const ReportContext& ctx);

}  // namespace telewalk::runtime::campaign
