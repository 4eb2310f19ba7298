#include "runtime/campaign.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>
#include <toml++/toml.h>

#include "io/config.hpp"
#include "io/json_reader.hpp"
#include "io/json_writer.hpp"
#include "model/robot_model.hpp"
#include "runtime/run_recorder.hpp"
#include "runtime/walk_run.hpp"
#include "solvers/registry.hpp"
#include "runtime/deploy_bundle.hpp"

extern char** environ;

namespace telewalk::runtime::campaign {

namespace {

using Clock = std::chrono::steady_clock;

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string hash8(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a 64
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return fmt::format("{:08x}", static_cast<std::uint32_t>(h ^ (h >> 32)));
}

std::string serialize(const toml::table& t) {
  std::ostringstream os;
  os << t;
  return os.str() + "\n";
}

/// Deep merge: tables of `over` merge into tables of `base`, every other value replaces.
void mergeInto(toml::table& base, const toml::table& over) {
  for (auto&& [k, v] : over) {
    if (const toml::table* sub = v.as_table()) {
      toml::table* dest = base[k].as_table();
      if (!dest) {
        base.insert_or_assign(k, toml::table{});
        dest = base[k].as_table();
      }
      mergeInto(*dest, *sub);
    } else {
      base.insert_or_assign(k, v);
    }
  }
}

// The walk and teleop configs name one file: [robot] description. The job's copy lives elsewhere, so
// it gets the absolute path (resolved against the file that set it).
void absolutizeRobot(toml::table& merged, const toml::table& overrides, const fs::path& base_dir,
                     const fs::path& campaign_dir, const fs::path& robot_override) {
  toml::table* robot = merged["robot"].as_table();
  if (!robot) return;
  if (!robot_override.empty()) {
    robot->insert_or_assign("description", fs::absolute(robot_override).lexically_normal().string());
    return;
  }
  const auto* d = (*robot)["description"].as_string();
  if (!d) return;
  const bool from_override = overrides["robot"]["description"].as_string() != nullptr;
  const fs::path p = (from_override ? campaign_dir : base_dir) / d->get();
  robot->insert_or_assign("description", fs::absolute(p).lexically_normal().string());
}

// Validates a merged config the way its command would load it.
void validateMerged(const std::string& kind, const std::string& text, const fs::path& base) {
  const io::ConfigFile f = io::ConfigFile::parse(text, base.string());
  if (kind == "walk") {
    validateWalkConfig(f.root());
  } else {
    (void)SimulatedRobotConfig::load(f.root(), "");
  }
}

/// A ConfigError in a merged config, mapped to the override that caused it when there is one.
[[noreturn]] void rethrowInCampaign(const io::ConfigError& e, const io::ConfigTable& owner, const std::string& what) {
  // The deepest prefix of the failing key that the overrides set.
  std::string key = e.key();
  while (!key.empty()) {
    const toml::node* n = owner.raw().at_path(key).node();
    if (n) {
      const auto& b = n->source().begin;
      throw io::ConfigError(owner.fileName(), static_cast<int>(b.line), static_cast<int>(b.column),
                            owner.keyPath(key), e.reason());
    }
    const auto dot = key.find_last_of('.');
    key = dot == std::string::npos ? std::string() : key.substr(0, dot);
  }
  owner.fail("", fmt::format("{} (in {} with this table's overrides)", e.what(), what));
}

struct Merged {
  std::string text;
};

/// base config + the override tables of `owner` (every key not in `own_keys`, each a table).
Merged mergeConfig(const io::ConfigTable& owner, const std::vector<std::string>& own_keys, const fs::path& base,
                   const std::string& kind, const fs::path& robot_override) {
  toml::table overrides;
  for (const std::string& k : owner.keys()) {
    if (std::find(own_keys.begin(), own_keys.end(), k) != own_keys.end()) continue;
    const toml::node* n = owner.raw().get(k);
    if (!n->is_table())
      owner.fail(k, fmt::format("unknown key; expected one of {} or a table of overrides of the base config "
                                "(e.g. [{}.plant])",
                                fmt::join(own_keys, ", "), owner.path()));
    overrides.insert_or_assign(k, *n->as_table());
  }
  // The base on its own first: its errors then name its own lines.
  {
    const io::ConfigFile f = io::ConfigFile::load(base);
    if (kind == "walk") validateWalkConfig(f.root(), "", robot_override);
    else (void)SimulatedRobotConfig::load(f.root(), "", robot_override);
  }
  toml::table merged = toml::parse_file(base.string());
  mergeInto(merged, overrides);
  absolutizeRobot(merged, overrides, base.parent_path(), fs::path(owner.fileName()).parent_path(), robot_override);
  Merged m{serialize(merged)};
  try {
    validateMerged(kind, m.text, base);
  } catch (const io::ConfigError& e) {
    rethrowInCampaign(e, owner, base.string());
  }
  return m;
}

toml::table parseText(const std::string& text) { return toml::parse(text); }

std::string withSeed(const std::string& text, std::int64_t seed) {
  toml::table t = parseText(text);
  if (toml::table* plant = t["plant"].as_table()) plant->insert_or_assign("seed", seed);
  return serialize(t);
}

const std::vector<std::string> kDirections = {"forward", "backward", "left", "right"};

}  // namespace

std::string engineLabel(const std::string& solver, const std::string& engine) {
  return engine == "simbody" ? solver : solver + "@" + engine;
}

std::pair<std::string, std::string> splitEngineLabel(const std::string& label) {
  const std::string base = label.substr(0, label.find('+'));  // the whole-body mode's suffix off
  const std::size_t at = base.find('@');
  if (at == std::string::npos) return {base, "simbody"};
  return {base.substr(0, at), base.substr(at + 1)};
}

std::string modeLabel(const std::string& label, const std::string& mode) {
  return mode == "velocity" ? label : label + "+" + mode;
}

std::string labelMode(const std::string& label) {
  const std::size_t plus = label.find('+');
  return plus == std::string::npos ? "velocity" : label.substr(plus + 1);
}

std::vector<std::string> runLabels(const CampaignSpec& spec, const std::vector<std::string>& solvers) {
  std::vector<std::string> labels;
  for (const std::string& mode : spec.whole_body_modes)
    for (const std::string& engine : spec.engines)
      for (const std::string& solver : solvers) labels.push_back(modeLabel(engineLabel(solver, engine), mode));
  return labels;
}


std::string withRate(const CampaignSpec& spec, const std::string& text, double rate_hz, const std::string& label) {
  const auto [solver, engine] = splitEngineLabel(label);
  toml::table t = parseText(text);
  const double period_s = 1.0 / rate_hz;
  if (!t["walking"].is_table()) t.insert_or_assign("walking", toml::table{});
  t["walking"].as_table()->insert_or_assign("control_period_s", period_s);
  if (!t["sim"].is_table()) t.insert_or_assign("sim", toml::table{});
  toml::table& sim = *t["sim"].as_table();
  // The plant's integration step may not exceed the period (it integrates to each period boundary).
  const double max_step_s = sim["max_step_s"].value_or(period_s);
  sim.insert_or_assign("max_step_s", std::min(max_step_s, period_s));
  // The campaign's timing replaces the base config's: every job of a campaign runs the same mode. The
  // base's timing keys that mean nothing in that mode go (sim::CycleTimingOptions refuses them: a
  // cpu_scale with "ideal", a profile outside "profile"); the ones that do stay (a scenario may emulate
  // a slower onboard CPU), unless the campaign sets its own.
  sim.insert_or_assign("timing", spec.timing);
  if (spec.timing != "profile")
    for (const char* k : {"timing_profile", "constant_cycle_time_s", "timing_seed"}) sim.erase(k);
  if (spec.timing == "ideal")
    for (const char* k : {"cpu_scale", "deadline_policy"}) sim.erase(k);
  if (!spec.timing_profile.empty() || spec.constant_cycle_time_s > 0)
    for (const char* k : {"timing_profile", "constant_cycle_time_s"}) sim.erase(k);
  if (!spec.deadline_policy.empty()) sim.insert_or_assign("deadline_policy", spec.deadline_policy);
  if (spec.cpu_scale > 0) sim.insert_or_assign("cpu_scale", spec.cpu_scale);
  if (!spec.timing_profile.empty())
    sim.insert_or_assign("timing_profile", timingProfileFor(spec, solver, rate_hz).string());
  if (spec.constant_cycle_time_s > 0) sim.insert_or_assign("constant_cycle_time_s", spec.constant_cycle_time_s);
  // The engine axis: Simbody's jobs keep their configs (and ids) of before.
  if (engine != "simbody") sim.insert_or_assign("engine", engine);
  // The whole-body axis likewise: velocity jobs keep their configs.
  if (const std::string mode = labelMode(label); mode != "velocity") {
    if (!t["whole_body"].is_table()) t.insert_or_assign("whole_body", toml::table{});
    t["whole_body"].as_table()->insert_or_assign("mode", mode);
  }
  return serialize(t);
}

namespace {

/// The config of `kind` at `rate_hz`, validated as its command would load it; an error is reported at
/// the campaign's [campaign] table (the rate and timing come from there) with the scenario named.
void validateAtRate(const CampaignSpec& spec, const io::ConfigTable& campaign, const std::string& kind,
                    const std::string& text, const fs::path& base, double rate_hz, const std::string& what) {
  try {
    for (const std::string& solver : spec.solvers) validateMerged(kind, withRate(spec, text, rate_hz, solver), base);
  } catch (const io::ConfigError& e) {
    const char* key = campaign.has("rates_hz") ? "rates_hz" : campaign.has("rate_hz") ? "rate_hz" : "";
    campaign.fail(key,
                  fmt::format("{} at {} Hz with timing \"{}\": {}", what, rateLabel(rate_hz), spec.timing, e.what()));
  }
}

std::string tail(const std::string& s, std::size_t n) { return s.size() > n ? s.substr(s.size() - n) : s; }

}  // namespace

double directionDeg(const std::string& d) {
  if (d == "forward") return 0;
  if (d == "left") return 90;
  if (d == "backward") return 180;
  if (d == "right") return -90;
  throw std::invalid_argument("unknown push direction '" + d + "'");
}

CampaignSpec CampaignSpec::load(const fs::path& file, const fs::path& robot_override) {
  using io::Range;
  const io::ConfigFile f = io::ConfigFile::load(file);
  const io::ConfigTable root = f.root();
  root.rejectUnknownKeys({"campaign", "push_bisection", "scenarios"});
  CampaignSpec spec;
  spec.file = file;
  const io::ConfigTable c = root.table("campaign");
  readCampaignTable(c, spec);

  const io::ConfigTable scenarios = root.table("scenarios");
  for (const std::string& name : scenarioNames(scenarios)) {
    const io::ConfigTable t = scenarios.table(name);
    Scenario s;
    s.name = name;
    s.description = t.getString("description", "");
    s.kind = t.getChoice("kind", "walk", {"walk", "teleop"});
    s.base_config = t.getFilePath("config");
    s.seeded = t.getBool("seeded", true);
    s.config_text = mergeConfig(t, {"description", "kind", "config", "seeded"}, s.base_config, s.kind, robot_override).text;
    if (s.seeded && !parseText(s.config_text)["plant"].is_table())
      t.fail("seeded", "a seeded scenario needs a [plant] table (the seed is [plant] seed); set seeded = false");
    // Each rate's job config as its command will load it (the period, the timing keys).
    for (double rate : spec.rates_hz) validateAtRate(spec, c, s.kind, s.config_text, s.base_config, rate, name);
    spec.scenarios.push_back(std::move(s));
  }
  if (spec.scenarios.empty()) scenarios.fail("", "expected at least one scenario table");

  if (const auto b = root.optionalTable("push_bisection")) {
    BisectionSpec& p = spec.bisection;
    const std::vector<std::string> own = {"enabled", "config", "directions", "phases", "first_probe_ns", "ceiling_ns",
                                          "tolerance_ns", "max_probes", "earliest_s", "duration_s", "seed", "rate_hz"};
    p.enabled = b->getBool("enabled", true);
    p.base_config = b->getFilePath("config");
    p.directions = b->getStringArray("directions");
    for (const auto& d : p.directions)
      if (std::find(kDirections.begin(), kDirections.end(), d) == kDirections.end())
        b->fail("directions", fmt::format("unknown direction '{}'; expected forward, backward, left or right", d));
    p.phases = b->getStringArray("phases");
    for (const auto& ph : p.phases)
      if (ph != "single" && ph != "double") b->fail("phases", fmt::format("unknown phase '{}'; expected single or double", ph));
    p.ceiling_ns = b->getDouble("ceiling_ns", p.ceiling_ns, Range{0, 2000, true, false});
    p.first_probe_ns = b->getDouble("first_probe_ns", p.first_probe_ns, Range{0, 2000, true, false});
    if (p.first_probe_ns > p.ceiling_ns) b->fail("first_probe_ns", fmt::format("expected at most ceiling_ns = {}", p.ceiling_ns));
    p.tolerance_ns = b->getDouble("tolerance_ns", p.tolerance_ns, Range{1e-3, 100});
    if (p.tolerance_ns >= p.first_probe_ns) b->fail("tolerance_ns", "expected less than first_probe_ns");
    p.max_probes = static_cast<int>(b->getInt("max_probes", p.max_probes, Range{1, 60}));
    p.rate_hz = b->getDouble("rate_hz", p.rate_hz, Range{10, 10000});
    p.earliest_s = b->getDouble("earliest_s", p.earliest_s, Range{0, 3600});
    p.duration_s = b->getDouble("duration_s", p.duration_s, Range{1e-3, 5});
    p.seed = b->getInt("seed", p.seed, Range{0, 9.0e15});
    p.config_text = mergeConfig(*b, own, p.base_config, "walk", robot_override).text;
    if (!parseText(p.config_text)["plant"].is_table())
      b->fail("config", "the bisection's config needs a [plant] table (pushes are [plant.pushes.*])");
    validateAtRate(spec, *b, "walk", p.config_text, p.base_config, p.rate_hz, "push_bisection");
  } else {
    spec.bisection.enabled = false;
  }
  return spec;
}

// ---- jobs ----

namespace {

Job finishJob(Job j) {
  std::string key = j.config_text;
  for (const auto& a : j.args) key += "\x1f" + a;
  j.id += "-" + hash8(key);
  return j;
}

std::vector<std::string> commandArgs(const std::string& kind, const std::string& label) {
  // The engine is in the job's config ([sim] engine, withRate); the command line takes the solver.
  const std::string solver = splitEngineLabel(label).first;
  // The teleop job's scripted operator runs in the robot's process on simulated time: the whole script
  // is covered whatever the machine's speed (in real time a slow plant saw only its first part).
  if (kind == "teleop")
    return {"demo", "--config", "{CONFIG}", "--solver", solver, "--address", "tcp://127.0.0.1:{PORT}", "--log",
            "{DIR}/{ID}.mat", "--operator-clock", "sim", "--json"};
  return {"walk", "--config", "{CONFIG}", "--solver", solver, "--json"};
}

}  // namespace

std::vector<Job> expandScenarioJobs(const CampaignSpec& spec, const std::vector<std::string>& solvers,
                                    const fs::path&) {
  std::vector<Job> jobs;
  const std::vector<std::string> labels = runLabels(spec, solvers);
  for (double rate : spec.rates_hz)
    for (const Scenario& s : spec.scenarios)
      for (const std::string& solver : labels) {
        const std::vector<std::int64_t> seeds = s.seeded ? spec.seeds : std::vector<std::int64_t>{spec.seeds.front()};
        for (std::int64_t seed : seeds) {
          Job j;
          j.scenario = s.name;
          j.solver = solver;
          j.kind = s.kind;
          j.seed = seed;
          j.rate_hz = rate;
          const std::string r = rateLabel(rate);
          j.id = s.seeded ? fmt::format("{}.{}.{}hz.s{}", s.name, solver, r, seed) : fmt::format("{}.{}.{}hz", s.name, solver, r);
          j.config_text = withRate(spec, s.seeded ? withSeed(s.config_text, seed) : s.config_text, rate, solver);
          j.args = commandArgs(s.kind, solver);
          j.timeout_s = spec.timeout_s;
          jobs.push_back(finishJob(std::move(j)));
        }
      }
  return jobs;
}

Job makeProbeJob(const CampaignSpec& spec, const PushChain& chain, double impulse_ns, const fs::path&) {
  const BisectionSpec& b = spec.bisection;
  toml::table t = parseText(b.config_text);
  toml::table* plant = t["plant"].as_table();
  plant->insert_or_assign("seed", b.seed);
  if (!(*plant)["pushes"].is_table()) plant->insert_or_assign("pushes", toml::table{});
  toml::table push;
  push.insert_or_assign("time_s", b.earliest_s);
  push.insert_or_assign("impulse_ns", impulse_ns);
  push.insert_or_assign("duration_s", b.duration_s);
  push.insert_or_assign("direction_deg", directionDeg(chain.direction));
  push.insert_or_assign("at_phase", chain.phase);
  (*plant)["pushes"].as_table()->insert_or_assign("campaign_probe", std::move(push));
  Job j;
  j.scenario = "push";
  j.solver = chain.solver;
  j.direction = chain.direction;
  j.phase = chain.phase;
  j.impulse_ns = impulse_ns;
  j.seed = b.seed;
  j.rate_hz = chain.rate_hz;
  j.id = fmt::format("push.{}.{}hz.{}.{}.{:.3f}", chain.solver, rateLabel(chain.rate_hz), chain.direction, chain.phase,
                     impulse_ns);
  j.config_text = withRate(spec, serialize(t), chain.rate_hz, chain.solver);
  j.args = commandArgs("walk", chain.solver);
  j.timeout_s = spec.timeout_s;
  return finishJob(std::move(j));
}

// ---- bisection ----

PushBisection::PushBisection(double first_ns, double ceiling_ns, double tolerance_ns, int max_probes)
    : first_(std::min(first_ns, ceiling_ns)), ceiling_(ceiling_ns), tol_(tolerance_ns), max_probes_(max_probes) {}

std::optional<double> PushBisection::next() const {
  if (probes_ >= max_probes_ || converged()) return std::nullopt;
  // Rounded to the millinewton second so that the probe's id (and its stored result) is stable.
  auto rounded = [](double v) { return std::round(v * 1000.0) / 1000.0; };
  if (!fell_) {
    // Bracketing: no fall yet. The first probe, then twice the largest survived, never past the ceiling.
    if (probes_ == 0) return rounded(first_);
    return rounded(std::min(2.0 * lo_, ceiling_));
  }
  return rounded(0.5 * (lo_ + hi_));
}

void PushBisection::record(double impulse_ns, bool ok) {
  ++probes_;
  if (ok) {
    lo_ = std::max(lo_, impulse_ns);
  } else if (!fell_ || impulse_ns < hi_) {
    hi_ = impulse_ns;
    fell_ = true;
  }
}

std::vector<PushChain> makeChains(const CampaignSpec& spec, const std::vector<std::string>& solvers) {
  std::vector<PushChain> chains;
  if (!spec.bisection.enabled) return chains;
  const BisectionSpec& b = spec.bisection;
  const std::vector<std::string> labels = runLabels(spec, solvers);
  for (const auto& solver : labels)
    for (const auto& phase : b.phases)
      for (const auto& dir : b.directions)
        chains.push_back({solver, dir, phase, b.rate_hz,
                          PushBisection(b.first_probe_ns, b.ceiling_ns, b.tolerance_ns, b.max_probes), false, {}});
  return chains;
}

std::string chainKey(const PushChain& c) {
  return c.solver + "/" + rateLabel(c.rate_hz) + "/" + c.direction + "/" + c.phase;
}

// ---- results ----

bool succeeded(const JobResult& r, double success_final_error_m) {
  if (!r.completed || r.fell || !r.scenario_completed) return false;
  return !r.has_final_error || r.final_error_m <= success_final_error_m;
}

bool survived(const JobResult& r) { return r.completed && !r.fell && r.pushes_applied > 0; }

namespace {

// `prefix`: where the child's summary sits in `j` ("" for the child's own output, "summary." in a result file).
void fillFromSummary(JobResult& r, const io::FlatJson& j, const std::string& prefix) {
  // demo: the robot's summary has the walk's inside, under "walk".
  const std::string p = j.has(prefix + "walk.solver") ? prefix + "walk." : prefix;
  if (!j.has(p + "solver")) throw io::JsonParseError("not a walk summary (no \"solver\")");
  r.solver_reported = j.string(p + "solver");
  r.fell = j.boolean(p + "fell").value_or(false);
  r.fall_time_s = j.number(p + "fall_time_s", 0);
  r.scenario_completed = j.boolean(p + "scenario_completed").value_or(false);
  if (const auto e = j.number(p + "final_position_error_m")) {
    r.has_final_error = true;
    r.final_error_m = *e;
  }
  r.qp_solves = static_cast<long>(j.number(p + "qp_solves", 0));
  r.qp_failures = static_cast<long>(j.number(p + "qp_failures", 0));
  r.qp_p50_us = j.number(p + "qp_solve_time_us.p50", 0);
  r.qp_p99_us = j.number(p + "qp_solve_time_us.p99", 0);
  r.cycle_p50_us = j.number(p + "cycle_time_us.p50", 0);
  r.cycle_p99_us = j.number(p + "cycle_time_us.p99", 0);
  r.simulated_s = j.number(p + "simulated_s", 0);
  r.has_timing = j.has(p + "timing.mode");
  if (r.has_timing) {
    r.timing_mode = j.string(p + "timing.mode");
    r.timing_cycles = static_cast<long>(j.number(p + "timing.cycles", 0));
    r.deadline_misses = static_cast<long>(j.number(p + "timing.deadline_misses", 0));
    r.dropped_references = static_cast<long>(j.number(p + "timing.dropped_references", 0));
    r.computation_p99_ms = j.number(p + "timing.computation_ms.p99", 0);
    // Time-true: the cycle against the period is the computation as simulated (a profile's times, or the
    // measured ones x cpu_scale), not the wall clock of a run that shared the machine with other jobs.
    if (r.timing_mode == "measured" || r.timing_mode == "profile") r.cycle_p99_us = 1e3 * r.computation_p99_ms;
    r.delay_p99_ms = j.number(p + "timing.measurement_to_reference_ms.p99", 0);
  }
  r.pushes_applied = j.arraySize(p + "pushes_applied");
  if (r.pushes_applied > 0) r.push_time_s = j.number(p + "pushes_applied[0].time_s", -1);
}

std::string resultJson(const JobResult& r, const std::string& summary_json) {
  io::JsonWriter w;
  w.beginObject();
  w.field("id", r.id);
  w.field("completed", r.completed);
  w.field("reason", r.reason);
  w.field("exit_code", r.exit_code);
  w.field("signal", r.signal);
  w.field("timed_out", r.timed_out);
  w.field("wall_s", r.wall_s);
  w.field("stderr_tail", r.stderr_tail);
  std::string out = w.str();
  // The child's own summary, verbatim (it is JSON already).
  if (r.completed && !summary_json.empty()) {
    std::string s = summary_json;
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    out += ",\"summary\":" + s;
  }
  return out + "}\n";
}

}  // namespace

void writeFileAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error(tmp.string() + ": cannot create");
  std::size_t off = 0;
  while (off < text.size()) {
    const ssize_t n = ::write(fd, text.data() + off, text.size() - off);
    if (n <= 0) {
      ::close(fd);
      throw std::runtime_error(tmp.string() + ": cannot write");
    }
    off += static_cast<std::size_t>(n);
  }
  ::fsync(fd);  // the rename must not publish an empty file after a crash
  ::close(fd);
  fs::rename(tmp, path);
}

ResultStore::ResultStore(fs::path dir) : dir_(std::move(dir)) { fs::create_directories(jobsDir()); }

std::optional<JobResult> ResultStore::load(const std::string& id) const {
  const fs::path p = jobsDir() / (id + ".json");
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return std::nullopt;
  JobResult r;
  try {
    const std::string text = readFile(p);
    const io::FlatJson j = io::FlatJson::parse(text);
    r.id = j.string("id", id);
    r.completed = j.boolean("completed").value_or(false);
    r.reason = j.string("reason");
    r.exit_code = static_cast<int>(j.number("exit_code", -1));
    r.signal = static_cast<int>(j.number("signal", 0));
    r.timed_out = j.boolean("timed_out").value_or(false);
    r.wall_s = j.number("wall_s", 0);
    r.stderr_tail = j.string("stderr_tail");
    if (r.completed) fillFromSummary(r, j, "summary.");
  } catch (const io::JsonParseError&) {
    return std::nullopt;  // a damaged file: the job runs again
  }
  return r;
}

void ResultStore::save(const JobResult& r, const std::string& summary_json) const {
  writeFileAtomically(jobsDir() / (r.id + ".json"), resultJson(r, summary_json));
}

void ResultStore::forget(const std::string& id) const {
  std::error_code ec;
  fs::remove(jobsDir() / (id + ".json"), ec);
}

// ---- child processes ----

namespace {

std::string substitute(std::string s, const std::map<std::string, std::string>& vars) {
  for (const auto& [k, v] : vars) {
    for (std::size_t at = s.find(k); at != std::string::npos; at = s.find(k, at + v.size())) s.replace(at, k.size(), v);
  }
  return s;
}

struct Child {
  Job job;
  pid_t pid = -1;
  Clock::time_point start;
  int port = 0;
  fs::path out, err;
};

bool startChild(const Job& job, const fs::path& exe, const ResultStore& store, int port, Child& c) {
  c.job = job;
  c.port = port;
  const fs::path dir = store.jobsDir();
  const fs::path config = dir / (job.id + ".toml");
  if (!job.config_text.empty()) writeFileAtomically(config, job.config_text);
  c.out = dir / (job.id + ".out");
  c.err = dir / (job.id + ".err");
  const std::map<std::string, std::string> vars = {
      {"{CONFIG}", config.string()}, {"{PORT}", std::to_string(port)}, {"{DIR}", dir.string()}, {"{ID}", job.id}};
  std::vector<std::string> args = {exe.string()};
  for (const auto& a : job.args) args.push_back(substitute(a, vars));
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, c.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, c.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // Its own process group: a timeout or Ctrl-C kills the job and whatever it started (demo's operator),
  // and a Ctrl-C on the terminal reaches the campaign only, which then stops its children itself.
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  c.start = Clock::now();
  const int rc = posix_spawn(&c.pid, argv[0], &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  return rc == 0;
}

void killChild(const Child& c) {
  ::kill(-c.pid, SIGKILL);
  int status = 0;
  ::waitpid(c.pid, &status, 0);
}

JobResult finishChild(const Child& c, int status, bool timed_out, const ResultStore& store) {
  JobResult r;
  r.id = c.job.id;
  r.wall_s = std::chrono::duration<double>(Clock::now() - c.start).count();
  r.timed_out = timed_out;
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  r.stderr_tail = tail(readFile(c.err), 2000);
  const std::string out = readFile(c.out);
  // walk/demo exit 1 when the robot fell: a completed run. Anything else without a summary failed.
  if (timed_out) {
    r.reason = fmt::format("timeout after {:.0f} s", c.job.timeout_s);
  } else if (r.signal != 0) {
    r.reason = fmt::format("killed by signal {}", r.signal);
  } else if (r.exit_code != 0 && r.exit_code != 1) {
    r.reason = fmt::format("exit {}", r.exit_code);
  } else {
    try {
      // The summary is the last line that starts an object (warnings may precede it).
      const auto at = out.rfind("\n{");
      const std::string json = at == std::string::npos ? out : out.substr(at + 1);
      fillFromSummary(r, io::FlatJson::parse(json), "");
      r.completed = true;
      store.save(r, json);
    } catch (const io::JsonParseError& e) {
      r.reason = fmt::format("exit {}, no summary ({})", r.exit_code, e.what());
    }
  }
  if (!r.completed) store.save(r, "");
  std::error_code ec;
  fs::remove(c.out, ec);
  fs::remove(store.jobsDir() / (c.job.id + ".mat"), ec);  // teleop jobs' logs: not needed for the table
  return r;
}

}  // namespace

std::optional<JobResult> runJob(const Job& job, const fs::path& exe, const ResultStore& store, int port,
                                const std::function<bool()>& cancel) {
  Child c;
  if (!startChild(job, exe, store, port, c)) {
    JobResult r;
    r.id = job.id;
    r.reason = "could not start " + exe.string();
    store.save(r, "");
    return r;
  }
  while (true) {
    int status = 0;
    const pid_t w = ::waitpid(c.pid, &status, WNOHANG);
    if (w == c.pid) {
      ::kill(-c.pid, SIGKILL);  // leftovers of the group (none normally)
      return finishChild(c, status, false, store);
    }
    if (cancel && cancel()) {
      killChild(c);
      return std::nullopt;
    }
    if (std::chrono::duration<double>(Clock::now() - c.start).count() > job.timeout_s) {
      ::kill(-c.pid, SIGKILL);
      ::waitpid(c.pid, &status, 0);
      return finishChild(c, status, true, store);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

// ---- the local scheduler ----

namespace {

/// Replays a chain from the store: records stored probes until one is missing; returns the missing
/// probe's job (nullopt: the chain is done or broken).
std::optional<Job> advanceChain(const CampaignSpec& spec, PushChain& chain, const ResultStore& store,
                                CampaignResults& res, bool retry_failed, const fs::path& robot_override,
                                int& reused) {
  while (!chain.broken) {
    const auto imp = chain.bisection.next();
    if (!imp) return std::nullopt;
    Job j = makeProbeJob(spec, chain, *imp, robot_override);
    std::optional<JobResult> r = store.load(j.id);
    if (r && !r->completed && retry_failed) r.reset();
    if (!r) return j;
    ++reused;
    res.results[j.id] = *r;
    res.chain_probes[chainKey(chain)].emplace_back(*imp, j.id);
    if (!r->completed) {
      chain.broken = true;
      chain.broken_reason = fmt::format("probe {:.3f} N s failed: {}", *imp, r->reason);
      return std::nullopt;
    }
    chain.bisection.record(*imp, survived(*r));
  }
  return std::nullopt;
}

// A guess for the ETA: two doublings past the first probe, then halving an interval of the first probe's size.
int expectedProbes(const BisectionSpec& b) {
  const int bisect = static_cast<int>(std::ceil(std::log2(std::max(1.0, 2.0 * b.first_probe_ns / b.tolerance_ns))));
  return std::min(b.max_probes, 3 + bisect);
}

}  // namespace

CampaignResults runLocal(const CampaignSpec& spec, const std::vector<std::string>& solvers, const ResultStore& store,
                         const RunOptions& o) {
  CampaignResults res;
  res.scenario_jobs = expandScenarioJobs(spec, solvers, o.robot_override);
  res.chains = makeChains(spec, solvers);
  const fs::path exe = o.executable.empty() ? fs::read_symlink("/proc/self/exe") : o.executable;

  std::vector<const Job*> queue;
  for (const Job& j : res.scenario_jobs) {
    std::optional<JobResult> r = store.load(j.id);
    if (r && !r->completed && o.retry_failed) r.reset();
    if (r) {
      res.results[j.id] = *r;
      ++res.jobs_reused;
    } else {
      queue.push_back(&j);
    }
  }
  std::vector<std::optional<Job>> pending(res.chains.size());
  for (std::size_t k = 0; k < res.chains.size(); ++k)
    pending[k] = advanceChain(spec, res.chains[k], store, res, o.retry_failed, o.robot_override, res.jobs_reused);

  std::size_t next_queue = 0;
  const int per_chain = expectedProbes(spec.bisection);
  auto remaining = [&] {
    int n = static_cast<int>(queue.size() - next_queue);
    for (std::size_t k = 0; k < res.chains.size(); ++k)
      if (pending[k]) n += std::max(1, per_chain - res.chains[k].bisection.probes());
    return n;
  };
  const int reused = res.jobs_reused;
  int done = 0, failed = 0;
  double wall_sum = 0;
  std::vector<Child> running;
  std::vector<int> running_chain;  // chain index, or -1 for scenario jobs
  std::vector<bool> chain_busy(res.chains.size(), false);
  int port_counter = 0;
  bool prefer_chain = true;
  const int jobs = std::max(1, o.jobs);
  const auto t0 = Clock::now();

  auto report = [&](const Job* job, const JobResult* r) {
    if (!o.progress) return;
    ProgressEvent e;
    e.job = job;
    e.result = r;
    e.done = done;
    e.failed = failed;
    e.skipped = reused;
    const int left = remaining() + static_cast<int>(running.size());
    e.total = done + left;
    // Mean wall time of the jobs finished so far, spread over the slots.
    if (done > 0) e.eta_s = wall_sum / done * left / std::min(jobs, std::max(1, left));
    (void)t0;
    o.progress(e);
  };
  report(nullptr, nullptr);

  while (true) {
    // Fill the slots, alternating between chain probes and scenario jobs: both tables fill up as the
    // campaign goes (an interrupted campaign has some of each), and with many slots the chains, which
    // are sequential, start early.
    while (static_cast<int>(running.size()) < jobs) {
      int pick_chain = -1;
      for (std::size_t k = 0; k < res.chains.size(); ++k)
        if (pending[k] && !chain_busy[k]) {
          pick_chain = static_cast<int>(k);
          break;
        }
      const bool have_scenario = next_queue < queue.size();
      if (pick_chain >= 0 && have_scenario && !prefer_chain) pick_chain = -1;
      const Job* job = nullptr;
      if (pick_chain >= 0) job = &*pending[static_cast<std::size_t>(pick_chain)];
      else if (have_scenario) job = queue[next_queue++];
      if (!job) break;
      prefer_chain = pick_chain < 0;
      Child c;
      // Teleop jobs bind a port pair; four apart per job started keeps concurrent ones apart.
      const int port = 24000 + 4 * (port_counter++ % 2000);
      if (!startChild(*job, exe, store, port, c)) {
        JobResult r;
        r.id = job->id;
        r.reason = "could not start " + exe.string();
        store.save(r, "");
        res.results[r.id] = r;
        continue;
      }
      running.push_back(std::move(c));
      running_chain.push_back(pick_chain);
      if (pick_chain >= 0) chain_busy[static_cast<std::size_t>(pick_chain)] = true;
    }
    if (running.empty()) break;
    if (o.cancel && o.cancel()) {
      for (const Child& c : running) killChild(c);
      res.cancelled = true;
      break;
    }
    bool any = false;
    for (std::size_t i = 0; i < running.size(); ++i) {
      Child& c = running[i];
      int status = 0;
      const pid_t w = ::waitpid(c.pid, &status, WNOHANG);
      const bool timed_out = w == 0 && std::chrono::duration<double>(Clock::now() - c.start).count() > c.job.timeout_s;
      if (w == 0 && !timed_out) continue;
      ::kill(-c.pid, SIGKILL);
      if (timed_out) ::waitpid(c.pid, &status, 0);
      const JobResult r = finishChild(c, status, timed_out, store);
      res.results[r.id] = r;
      ++res.jobs_run;
      ++done;
      wall_sum += r.wall_s;
      if (!r.completed) ++failed;
      const int k = running_chain[i];
      const Job job = c.job;
      if (k >= 0) {
        PushChain& chain = res.chains[static_cast<std::size_t>(k)];
        res.chain_probes[chainKey(chain)].emplace_back(job.impulse_ns, job.id);
        if (!r.completed) {
          chain.broken = true;
          chain.broken_reason = fmt::format("probe {:.3f} N s failed: {}", job.impulse_ns, r.reason);
          pending[static_cast<std::size_t>(k)].reset();
        } else {
          chain.bisection.record(job.impulse_ns, survived(r));
          pending[static_cast<std::size_t>(k)] =
              advanceChain(spec, chain, store, res, o.retry_failed, o.robot_override, res.jobs_reused);
        }
        chain_busy[static_cast<std::size_t>(k)] = false;
      }
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(i));
      running_chain.erase(running_chain.begin() + static_cast<std::ptrdiff_t>(i));
      report(&job, &res.results[job.id]);
      any = true;
      break;  // indices changed; poll again
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return res;
}

CampaignResults collect(const CampaignSpec& spec, const std::vector<std::string>& solvers, const ResultStore& store,
                        const fs::path& robot_override) {
  CampaignResults res;
  res.scenario_jobs = expandScenarioJobs(spec, solvers, robot_override);
  res.chains = makeChains(spec, solvers);
  for (const Job& j : res.scenario_jobs)
    if (auto r = store.load(j.id)) {
      res.results[j.id] = *r;
      ++res.jobs_reused;
    }
  for (PushChain& c : res.chains) (void)advanceChain(spec, c, store, res, false, robot_override, res.jobs_reused);
  return res;
}

// ---- the table ----

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

namespace {
// A scenario's deadline misses within the tolerated share of its cycles (0: none tolerated).
bool missesTolerated(const ScenarioRow& row, double max_miss_ratio) {
  return static_cast<double>(row.deadline_misses) <= max_miss_ratio * static_cast<double>(row.timed_cycles);
}
}  // namespace

std::vector<RateRow> perRate(const std::vector<ScenarioRow>& rows, double max_miss_ratio) {
  // In the order of the rows (rate, then solver).
  std::vector<RateRow> out;
  std::map<std::pair<std::string, std::string>, std::size_t> index;
  for (const ScenarioRow& row : rows) {
    const auto key = std::make_pair(rateLabel(row.rate_hz), row.solver);
    if (!index.count(key)) {
      index[key] = out.size();
      RateRow rr;
      rr.solver = row.solver;
      rr.rate_hz = row.rate_hz;
      out.push_back(rr);
    }
    RateRow& rr = out[index[key]];
    ++rr.scenarios;
    if (row.missing == 0 && row.failed_jobs == 0 && row.runs > 0 && row.succeeded == row.runs &&
        missesTolerated(row, max_miss_ratio))
      ++rr.scenarios_survived;
    rr.runs += row.runs;
    rr.succeeded += row.succeeded;
    rr.falls += row.falls;
    rr.failed_jobs += row.failed_jobs;
    rr.missing += row.missing;
    rr.deadline_misses += row.deadline_misses;
    rr.runs_with_misses += row.runs_with_misses;
    rr.runs_timed += row.runs_timed;
    rr.timed_cycles += row.timed_cycles;
    rr.cycle_p99_us = std::max(rr.cycle_p99_us, row.cycle_p99_us);
  }
  return out;
}

std::vector<RateVerdict> decideVerdict(const std::vector<ScenarioRow>& rows, const std::string& timing,
                                       double max_miss_ratio) {
  std::vector<RateVerdict> out;
  for (const RateRow& rr : perRate(rows, max_miss_ratio)) {
    auto it = std::find_if(out.begin(), out.end(),
                           [&](const RateVerdict& v) { return rateLabel(v.rate_hz) == rateLabel(rr.rate_hz); });
    if (it == out.end()) {
      RateVerdict v;
      v.rate_hz = rr.rate_hz;
      v.timing = timing;
      out.push_back(v);
      it = out.end() - 1;
    }
    // Exactly why, scenario by scenario: what fell, what did not succeed, what missed deadlines.
    std::vector<std::string> reasons;
    for (const ScenarioRow& row : rows) {
      if (row.solver != rr.solver || rateLabel(row.rate_hz) != rateLabel(rr.rate_hz)) continue;
      const int measured = row.runs - row.missing - row.failed_jobs;
      if (row.falls > 0) {
        reasons.push_back(fmt::format("fell on {} ({} of {} runs)", row.scenario, row.falls, measured));
      } else if (row.succeeded < measured) {
        reasons.push_back(fmt::format("did not succeed on {} ({} of {} runs: scenario not completed or final error "
                                      "out of bound)", row.scenario, measured - row.succeeded, measured));
      }
      if (!missesTolerated(row, max_miss_ratio))
        reasons.push_back(max_miss_ratio > 0
                              ? fmt::format("{} deadline misses on {} ({} of {} runs with misses; {:.3g} % of its {} "
                                            "cycles, over the {:.3g} % tolerated)",
                                            row.deadline_misses, row.scenario, row.runs_with_misses, row.runs_timed,
                                            100.0 * static_cast<double>(row.deadline_misses) /
                                                static_cast<double>(std::max(row.timed_cycles, 1L)),
                                            row.timed_cycles, 100 * max_miss_ratio)
                              : fmt::format("{} deadline misses on {} ({} of {} runs with misses)", row.deadline_misses,
                                            row.scenario, row.runs_with_misses, row.runs_timed));
      if (row.failed_jobs > 0) reasons.push_back(fmt::format("{} failed job(s) on {}", row.failed_jobs, row.scenario));
      if (row.missing > 0) reasons.push_back(fmt::format("{} run(s) of {} not run yet", row.missing, row.scenario));
      // A time-true campaign whose runs did not report their timing cannot vouch for their deadlines.
      if (timing != "ideal" && row.runs_timed < measured)
        reasons.push_back(fmt::format("{} of {} runs of {} reported no time-true timing (deadline misses unknown)",
                                      measured - row.runs_timed, measured, row.scenario));
    }
    // The cycle against the period: with time-true timing an overrun is a miss already; in ideal
    // mode this is the only sign of a solver too slow for the rate.
    if (rr.cycle_p99_us > rr.periodUs())
      reasons.push_back(fmt::format("cycle p99 {:.1f} us over the {:.0f} us period ({:.0f} %)", rr.cycle_p99_us,
                                    rr.periodUs(), 100 * rr.cycle_p99_us / rr.periodUs()));
    if (reasons.empty() && rr.runs == 0) reasons.push_back("no runs");
    if (reasons.empty())
      it->candidates.push_back({rr.solver, rr.scenarios, rr.cycle_p99_us, rr.deadline_misses});
    else
      it->rejected.emplace_back(rr.solver, std::move(reasons));
  }
  return out;
}

CampaignTable aggregate(const CampaignSpec& spec, const CampaignResults& res) {
  CampaignTable t;
  t.jobs_run = res.jobs_run;
  t.jobs_reused = res.jobs_reused;
  t.timing = spec.timing;
  std::map<std::tuple<std::string, std::string, std::string>, std::size_t> index;
  std::vector<std::vector<double>> p50s, cp50s;
  for (const Job& j : res.scenario_jobs) {
    ++t.jobs_total;
    const auto key = std::make_tuple(rateLabel(j.rate_hz), j.solver, j.scenario);
    if (!index.count(key)) {
      index[key] = t.rows.size();
      ScenarioRow row;
      row.solver = j.solver;
      row.scenario = j.scenario;
      row.kind = j.kind;
      row.rate_hz = j.rate_hz;
      t.rows.push_back(row);
      p50s.emplace_back();
      cp50s.emplace_back();
    }
    const std::size_t k = index[key];
    ScenarioRow& row = t.rows[k];
    ++row.runs;
    const auto it = res.results.find(j.id);
    if (it == res.results.end()) {
      ++row.missing;
      continue;
    }
    const JobResult& r = it->second;
    if (!r.completed) {
      ++row.failed_jobs;
      t.failed.push_back({r.id, r.reason, r.stderr_tail, r.exit_code});
      continue;
    }
    if (succeeded(r, spec.success_final_error_m)) ++row.succeeded;
    if (r.fell) ++row.falls;
    if (r.has_timing) {
      ++row.runs_timed;
      row.deadline_misses += r.deadline_misses;
      row.timed_cycles += r.timing_cycles;
      if (r.deadline_misses > 0) ++row.runs_with_misses;
    }
    row.qp_solves += r.qp_solves;
    row.qp_failures += r.qp_failures;
    if (r.has_final_error && !r.fell) {
      const double n = static_cast<double>(row.runs - row.missing - row.failed_jobs - row.falls);
      row.final_error_mean_m = row.final_error_mean_m < 0 ? r.final_error_m
                                                          : row.final_error_mean_m + (r.final_error_m - row.final_error_mean_m) / n;
      row.final_error_max_m = std::max(row.final_error_max_m, r.final_error_m);
    }
    p50s[k].push_back(r.qp_p50_us);
    cp50s[k].push_back(r.cycle_p50_us);
    row.qp_p99_us = std::max(row.qp_p99_us, r.qp_p99_us);
    row.cycle_p99_us = std::max(row.cycle_p99_us, r.cycle_p99_us);
  }
  for (std::size_t k = 0; k < t.rows.size(); ++k) {
    t.rows[k].qp_p50_us = median(p50s[k]);
    t.rows[k].cycle_p50_us = median(cp50s[k]);
  }
  t.by_rate = perRate(t.rows, spec.max_deadline_miss_ratio);
  t.verdict = decideVerdict(t.rows, spec.timing, spec.max_deadline_miss_ratio);
  t.max_deadline_miss_ratio = spec.max_deadline_miss_ratio;
  for (const PushChain& c : res.chains) {
    PushRow p;
    p.solver = c.solver;
    p.direction = c.direction;
    p.phase = c.phase;
    p.rate_hz = c.rate_hz;
    p.limit_ns = c.bisection.limit();
    p.fell = c.bisection.fellOnce();
    p.first_fall_ns = c.bisection.fellOnce() ? c.bisection.firstFailure() : 0;
    p.at_ceiling = c.bisection.survivedCeiling();
    p.ceiling_ns = c.bisection.ceiling();
    p.complete = !c.broken && c.bisection.converged();
    p.probes = c.bisection.probes();
    p.broken_reason = c.broken_reason;
    t.pushes.push_back(p);
    const auto it = res.chain_probes.find(chainKey(c));
    if (it != res.chain_probes.end())
      for (const auto& [imp, id] : it->second) {
        ++t.jobs_total;
        const auto r = res.results.find(id);
        if (r != res.results.end() && !r->second.completed)
          t.failed.push_back({id, r->second.reason, r->second.stderr_tail, r->second.exit_code});
      }
  }
  return t;
}

namespace {

std::string num(double v, const char* f = "{:.1f}") { return v < 0 ? std::string("-") : fmt::format(fmt::runtime(f), v); }

}  // namespace

namespace {

// "3 (2 runs)", or "-" when no run reported time-true timing (ideal mode: misses are not simulated).
std::string missesCell(long misses, int runs_with, int runs_timed) {
  if (runs_timed == 0) return "-";
  return fmt::format("{} ({} run{})", misses, runs_with, runs_with == 1 ? "" : "s");
}

std::string p99AgainstPeriod(double p99_us, double rate_hz) {
  if (p99_us < 0) return "-";
  const double period_us = 1e6 / rate_hz;
  return fmt::format("{:.1f} / {:.0f} ({:.0f} %)", p99_us, period_us, 100 * p99_us / period_us);
}

std::string missTolerance(double ratio) {
  return ratio > 0 ? fmt::format("at most {:.3g} % of each scenario's cycles missing their deadline", 100 * ratio)
                   : std::string("no deadline miss");
}

}  // namespace

std::string markdownVerdict(const CampaignTable& t) {
  std::string s;
  s += fmt::format("Verdict, per rate (timing \"{}\"): the deploy candidates survived every scenario (every run "
                   "succeeded) with {} and a cycle p99 within the period.\n\n",
                   t.timing, missTolerance(t.max_deadline_miss_ratio));
  for (const RateVerdict& v : t.verdict) {
    s += fmt::format("- **{} Hz** (period {:.0f} us): ", rateLabel(v.rate_hz), 1e6 / v.rate_hz);
    if (v.candidates.empty()) {
      s += "no deploy candidate\n";
    } else {
      s += "deploy candidates ";
      for (std::size_t k = 0; k < v.candidates.size(); ++k) {
        const auto& c = v.candidates[k];
        s += fmt::format("{}{} (cycle p99 {})", k ? ", " : "", c.solver, p99AgainstPeriod(c.cycle_p99_us, v.rate_hz));
      }
      s += "\n";
    }
    for (const auto& [solver, reasons] : v.rejected)
      s += fmt::format("  - {}: not a candidate: {}\n", solver, fmt::join(reasons, "; "));
  }
  return s;
}

std::vector<std::string> engineDifferences(const CampaignTable& t) {
  const auto survivedAll = [](const ScenarioRow& r) { return r.runs > 0 && r.missing == 0 && r.succeeded == r.runs; };
  const auto outcome = [](const ScenarioRow& r) {
    std::string s = fmt::format("{} ({}/{}", splitEngineLabel(r.solver).second, r.succeeded, r.runs - r.missing);
    std::vector<std::string> why;
    if (r.falls) why.push_back(fmt::format("{} fall{}", r.falls, r.falls > 1 ? "s" : ""));
    if (r.failed_jobs) why.push_back(fmt::format("{} failed job{}", r.failed_jobs, r.failed_jobs > 1 ? "s" : ""));
    if (r.missing) why.push_back(fmt::format("{} not run", r.missing));
    if (r.final_error_max_m >= 0) why.push_back(fmt::format("final error max {:.3f} m", r.final_error_max_m));
    return s + (why.empty() || r.succeeded == r.runs ? "" : ": " + fmt::format("{}", fmt::join(why, ", "))) + ")";
  };
  std::vector<std::string> out;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const ScenarioRow& a = t.rows[i];
    const auto [solver, engine] = splitEngineLabel(a.solver);
    if (engine != "simbody") continue;  // each difference once, from Simbody's row (the reference)
    for (const ScenarioRow& b : t.rows) {
      if (&b == &a || b.scenario != a.scenario || rateLabel(b.rate_hz) != rateLabel(a.rate_hz) ||
          splitEngineLabel(b.solver).first != solver || splitEngineLabel(b.solver).second == "simbody")
        continue;
      if (survivedAll(a) == survivedAll(b)) continue;
      const ScenarioRow& yes = survivedAll(a) ? a : b;
      const ScenarioRow& no = survivedAll(a) ? b : a;
      out.push_back(fmt::format("{} Hz, {}, {}: survives on {}, not on {}", rateLabel(a.rate_hz), solver, a.scenario,
                                outcome(yes), outcome(no)));
    }
  }
  return out;
}

std::string markdownTable(const CampaignTable& t) {
  std::string s;
  s += "| rate [Hz] | solver | scenario | success | falls | failed jobs | deadline misses (runs) | final error mean / max [m] | QP failures | QP p50 / p99 [us] | cycle p50 / p99 [us] |\n";
  s += "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const ScenarioRow& r : t.rows) {
    const int measured = r.runs - r.missing;
    s += fmt::format("| {} | {} | {} | {}/{}{} | {} | {} | {} | {} / {} | {} in {} | {} / {} | {} / {} |\n",
                     rateLabel(r.rate_hz), r.solver, r.scenario, r.succeeded, measured,
                     r.missing ? fmt::format(" ({} not run)", r.missing) : "", r.falls, r.failed_jobs,
                     missesCell(r.deadline_misses, r.runs_with_misses, r.runs_timed),
                     num(r.final_error_mean_m, "{:.3f}"), num(r.final_error_max_m, "{:.3f}"), r.qp_failures,
                     r.qp_solves, num(r.qp_p50_us), num(r.qp_p99_us), num(r.cycle_p50_us), num(r.cycle_p99_us));
  }
  if (!t.by_rate.empty()) {
    s += fmt::format("\nPer solver and rate, over the scenarios (survived: every run of the scenario succeeded, with "
                     "{}; cycle p99: the worst run's, against the period):\n\n",
                     missTolerance(t.max_deadline_miss_ratio));
    s += "| rate [Hz] | solver | scenarios survived | runs survived | fell | deadline misses (runs) | cycle p99 / period [us] |\n";
    s += "|---|---|---|---|---|---|---|\n";
    for (const RateRow& r : t.by_rate)
      s += fmt::format("| {} | {} | {}/{} | {}/{}{} | {} | {} | {} |\n", rateLabel(r.rate_hz), r.solver,
                       r.scenarios_survived, r.scenarios, r.succeeded, r.runs - r.missing,
                       r.missing ? fmt::format(" ({} not run)", r.missing) : "", r.falls,
                       missesCell(r.deadline_misses, r.runs_with_misses, r.runs_timed),
                       p99AgainstPeriod(r.cycle_p99_us, r.rate_hz));
  }
  if (const std::vector<std::string> diff = engineDifferences(t); !diff.empty()) {
    s += "\nEngines disagree (a scenario survived on one engine, not on the other; the README explains each):\n\n";
    for (const std::string& d : diff) s += "- " + d + "\n";
  }
  if (!t.pushes.empty()) {
    s += "\nLargest push survived [N s] (from the first probe the impulse doubles until a fall, then bisection; "
         "`>= C (ceiling, not found)`: survived the ceiling C, no limit below it; `?`: unfinished):\n\n";
    std::vector<std::string> cols;
    for (const PushRow& p : t.pushes) {
      const std::string c = p.direction + " " + p.phase;
      if (std::find(cols.begin(), cols.end(), c) == cols.end()) cols.push_back(c);
    }
    s += "| solver | rate [Hz] |";
    for (const auto& c : cols) s += " " + c + " |";
    s += "\n|---|---|";
    for (std::size_t k = 0; k < cols.size(); ++k) s += "---|";
    s += "\n";
    std::vector<std::pair<std::string, std::string>> solvers;  // (solver, rate)
    for (const PushRow& p : t.pushes) {
      const auto key = std::make_pair(p.solver, rateLabel(p.rate_hz));
      if (std::find(solvers.begin(), solvers.end(), key) == solvers.end()) solvers.push_back(key);
    }
    for (const auto& [solver, rate] : solvers) {
      s += "| " + solver + " | " + rate + " |";
      for (const auto& c : cols) {
        std::string cell = " ";
        for (const PushRow& p : t.pushes)
          if (p.solver == solver && rateLabel(p.rate_hz) == rate && p.direction + " " + p.phase == c) {
            if (!p.broken_reason.empty()) cell = " failed job";
            else if (p.probes == 0) cell = " not run";
            else if (p.at_ceiling) cell = fmt::format(" >= {:.1f} (ceiling, not found)", p.ceiling_ns);
            else if (!p.fell) cell = fmt::format(" >= {:.1f} ? (no fall yet)", p.limit_ns);
            // Nothing survived: the smallest probe fell (the robot falls unpushed, or nearly so).
            else if (p.limit_ns <= 0) cell = fmt::format(" < {:.1f} (fell at every probe)", p.first_fall_ns);
            else cell = fmt::format(" {:.1f}{}", p.limit_ns, p.complete ? "" : " ?");
          }
        s += cell + " |";
      }
      s += "\n";
    }
  }
  if (!t.verdict.empty()) s += "\n" + markdownVerdict(t);
  if (!t.failed.empty()) {
    s += fmt::format("\nFailed jobs ({}):\n\n", t.failed.size());
    for (const FailedJob& f : t.failed) s += fmt::format("- `{}`: {}\n", f.id, f.reason);
  }
  return s;
}

namespace {

void writeVerdictArray(const std::vector<RateVerdict>& verdict, io::JsonWriter& w) {
  w.beginArray();
  for (const RateVerdict& v : verdict) {
    w.beginObject();
    w.field("rate_hz", v.rate_hz);
    w.field("period_us", 1e6 / v.rate_hz);
    w.field("timing", v.timing);
    w.key("candidates");
    w.beginArray();
    for (const auto& c : v.candidates) {
      w.beginObject();
      w.field("solver", c.solver);
      w.field("scenarios_survived", c.scenarios);
      w.field("cycle_p99_us", c.cycle_p99_us);
      w.field("deadline_misses", c.deadline_misses);
      w.endObject();
    }
    w.endArray();
    w.key("rejected");
    w.beginArray();
    for (const auto& [solver, reasons] : v.rejected) {
      w.beginObject();
      w.field("solver", solver);
      w.key("reasons");
      w.beginArray();
      for (const auto& r : reasons) w.value(r);
      w.endArray();
      w.endObject();
    }
    w.endArray();
    w.endObject();
  }
  w.endArray();
}

}  // namespace

std::string verdictJson(const CampaignTable& t, const std::string& campaign_file) {
  io::JsonWriter w;
  w.beginObject();
  w.field("format", 1);
  w.field("campaign", campaign_file);
  w.field("timing", t.timing);
  w.field("jobs_total", t.jobs_total);
  w.key("verdict");
  writeVerdictArray(t.verdict, w);
  w.endObject();
  return w.str() + "\n";
}

std::vector<RateVerdict> readVerdict(const fs::path& dir) {
  const fs::path p = dir / "verdict.json";
  std::error_code ec;
  if (!fs::is_regular_file(p, ec))
    throw std::runtime_error(p.string() + ": no campaign verdict here (run `telewalk campaign --dir " + dir.string() +
                             "` first; it writes verdict.json)");
  std::vector<RateVerdict> out;
  try {
    const io::FlatJson j = io::FlatJson::parse(readFile(p));
    if (j.number("format", 0) != 1) throw io::JsonParseError("format is not 1");
    const int n = j.arraySize("verdict");
    for (int k = 0; k < n; ++k) {
      const std::string v = fmt::format("verdict[{}].", k);
      RateVerdict rv;
      rv.rate_hz = j.number(v + "rate_hz", 0);
      rv.timing = j.string(v + "timing");
      for (int c = 0, nc = j.arraySize(v + "candidates"); c < nc; ++c) {
        const std::string cp = fmt::format("{}candidates[{}].", v, c);
        rv.candidates.push_back({j.string(cp + "solver"), static_cast<int>(j.number(cp + "scenarios_survived", 0)),
                                 j.number(cp + "cycle_p99_us", -1),
                                 static_cast<long>(j.number(cp + "deadline_misses", 0))});
      }
      for (int c = 0, nc = j.arraySize(v + "rejected"); c < nc; ++c) {
        const std::string rp = fmt::format("{}rejected[{}].", v, c);
        std::vector<std::string> reasons;
        for (int r = 0, nr = j.arraySize(rp + "reasons"); r < nr; ++r)
          reasons.push_back(j.string(fmt::format("{}reasons[{}]", rp, r)));
        rv.rejected.emplace_back(j.string(rp + "solver"), std::move(reasons));
      }
      if (!(rv.rate_hz > 0)) throw io::JsonParseError(fmt::format("verdict[{}]: no rate_hz", k));
      out.push_back(std::move(rv));
    }
  } catch (const io::JsonParseError& e) {
    throw std::runtime_error(p.string() + ": not a campaign verdict: " + e.what());
  }
  return out;
}

void writeJson(const CampaignTable& t, const ReportContext& ctx, io::JsonWriter& w) {
  w.beginObject();
  w.field("telewalk_version", telewalkVersion());
  w.field("command", ctx.command);
  w.field("engine", ctx.engine);
  w.field("jobs", ctx.jobs);
  w.field("cpu", ctx.cpu);
  w.key("libraries");
  w.beginObject();
  for (const auto& [k, v] : ctx.libraries) w.field(k, v);
  w.endObject();
  w.field("wall_s", ctx.wall_s);
  w.field("jobs_total", t.jobs_total);
  w.field("jobs_run", t.jobs_run);
  w.field("jobs_reused", t.jobs_reused);
  w.key("engine_differences");
  w.beginArray();
  for (const std::string& d : engineDifferences(t)) w.value(d);
  w.endArray();
  auto opt = [&w](const char* k, double v) {
    if (v < 0) {
      w.key(k);
      w.null();
    } else {
      w.field(k, v);
    }
  };
  w.key("results");
  w.beginArray();
  for (const ScenarioRow& r : t.rows) {
    w.beginObject();
    w.field("solver", r.solver);
    w.field("scenario", r.scenario);
    w.field("kind", r.kind);
    w.field("runs", r.runs);
    w.field("succeeded", r.succeeded);
    w.field("success_rate", r.successRate());
    w.field("falls", r.falls);
    w.field("failed_jobs", r.failed_jobs);
    w.field("not_run", r.missing);
    opt("final_error_mean_m", r.final_error_mean_m);
    opt("final_error_max_m", r.final_error_max_m);
    w.field("qp_solves", r.qp_solves);
    w.field("qp_failures", r.qp_failures);
    opt("qp_p50_us", r.qp_p50_us);
    opt("qp_p99_us", r.qp_p99_us);
    opt("cycle_p50_us", r.cycle_p50_us);
    opt("cycle_p99_us", r.cycle_p99_us);
    w.field("rate_hz", r.rate_hz);
    w.field("period_us", 1e6 / r.rate_hz);
    w.field("runs_timed", r.runs_timed);
    w.field("deadline_misses", r.deadline_misses);
    w.field("runs_with_misses", r.runs_with_misses);
    w.endObject();
  }
  w.endArray();
  w.field("timing", t.timing);
  w.key("by_rate");
  w.beginArray();
  for (const RateRow& r : t.by_rate) {
    w.beginObject();
    w.field("rate_hz", r.rate_hz);
    w.field("solver", r.solver);
    w.field("scenarios", r.scenarios);
    w.field("scenarios_survived", r.scenarios_survived);
    w.field("runs", r.runs);
    w.field("succeeded", r.succeeded);
    w.field("falls", r.falls);
    w.field("failed_jobs", r.failed_jobs);
    w.field("not_run", r.missing);
    w.field("runs_timed", r.runs_timed);
    w.field("deadline_misses", r.deadline_misses);
    w.field("runs_with_misses", r.runs_with_misses);
    opt("cycle_p99_us", r.cycle_p99_us);
    w.field("period_us", r.periodUs());
    w.endObject();
  }
  w.endArray();
  w.key("verdict");
  writeVerdictArray(t.verdict, w);
  w.key("push_limits");
  w.beginArray();
  for (const PushRow& p : t.pushes) {
    w.beginObject();
    w.field("solver", p.solver);
    w.field("direction", p.direction);
    w.field("phase", p.phase);
    w.field("rate_hz", p.rate_hz);
    // A limit is a measurement only when a fall bracketed it: at the ceiling it is a lower bound.
    if (p.fell) w.field("limit_ns", p.limit_ns);
    else {
      w.key("limit_ns");
      w.null();
    }
    w.field("survived_ns", p.limit_ns);
    if (p.fell) w.field("first_fall_ns", p.first_fall_ns);
    else {
      w.key("first_fall_ns");
      w.null();
    }
    w.field("at_ceiling", p.at_ceiling);
    w.field("ceiling_ns", p.ceiling_ns);
    w.field("complete", p.complete);
    w.field("probes", p.probes);
    if (!p.broken_reason.empty()) w.field("failed", p.broken_reason);
    w.endObject();
  }
  w.endArray();
  w.key("failed_jobs");
  w.beginArray();
  for (const FailedJob& f : t.failed) {
    w.beginObject();
    w.field("id", f.id);
    w.field("reason", f.reason);
    w.field("exit_code", f.exit_code);
    w.field("stderr_tail", f.stderr_tail);
    w.endObject();
  }
  w.endArray();
  w.endObject();
}

namespace {

constexpr const char* kPlotScript = R"PY(# Written by `telewalk campaign --report`: the campaign's figures from its CSV files.
import csv, math, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/results.csv")))
# One line per solver and control rate ("active-set 1000 Hz").
for r in rows:
    r["solver"] = "%s %s Hz" % (r["solver"], r["rate_hz"])
solvers = list(dict.fromkeys(r["solver"] for r in rows))
scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
rate = {(r["solver"], r["scenario"]): float(r["success_rate"]) for r in rows}
fig, ax = plt.subplots(figsize=(1.1 * len(scenarios) + 2.5, 0.6 * len(solvers) + 2))
grid = [[rate.get((s, c), float("nan")) for c in scenarios] for s in solvers]
im = ax.imshow(grid, vmin=0, vmax=1, cmap="RdYlGn", aspect="auto")
for i, s in enumerate(solvers):
    for j, c in enumerate(scenarios):
        v = rate.get((s, c))
        if v is not None:
            ax.text(j, i, "%.0f%%" % (100 * v), ha="center", va="center", fontsize=8)
ax.set_xticks(range(len(scenarios)))
ax.set_xticklabels(scenarios, rotation=35, ha="right")
ax.set_yticks(range(len(solvers)))
ax.set_yticklabels(solvers)
ax.set_title("success rate over seeds")
fig.colorbar(im, ax=ax)
fig.tight_layout()
fig.savefig(d + "/success.png", dpi=110, bbox_inches="tight")

pushes = list(csv.DictReader(open(d + "/push_limits.csv")))
for p in pushes:
    p["solver"] = "%s %s Hz" % (p["solver"], p["rate_hz"])
    # No fall bracketed it (the ceiling, or no fall yet): survived_ns is a lower bound ">=", drawn hollow.
    p["bound"] = p["limit_ns"] == ""
    p["limit_ns"] = p["survived_ns"]
if pushes:
    phases = list(dict.fromkeys(p["phase"] for p in pushes))
    fig, axes = plt.subplots(1, len(phases), subplot_kw={"projection": "polar"}, figsize=(5 * len(phases), 5))
    if len(phases) == 1:
        axes = [axes]
    for ax, ph in zip(axes, phases):
        for i, s in enumerate(dict.fromkeys(p["solver"] for p in pushes)):
            pts = sorted((float(p["direction_deg"]), float(p["limit_ns"]), p["bound"]) for p in pushes
                         if p["phase"] == ph and p["solver"] == s)
            th = [math.radians(a) for a, _, _ in pts]
            r = [v for _, v, _ in pts]
            if len(pts) > 2:
                th.append(th[0]); r.append(r[0])
            # Thinner lines for later solvers: identical limits stay visible on top of each other.
            line, = ax.plot(th, r, lw=max(0.8, 5 - 1.3 * i), label=s)
            ms = max(3, 9 - 2 * i)
            measured = [(math.radians(a), v) for a, v, b in pts if not b]
            bounds = [(math.radians(a), v) for a, v, b in pts if b]
            if measured:
                ax.plot([a for a, _ in measured], [v for _, v in measured], "o", ms=ms, color=line.get_color())
            if bounds:  # a lower bound: hollow, pointing outwards (the limit is at least there)
                ax.plot([a for a, _ in bounds], [v for _, v in bounds], "^", ms=ms + 2, mfc="none", mew=1.5,
                        color=line.get_color())
        ax.plot([], [], "o", color="gray", label="limit measured (a fall above it)")
        ax.plot([], [], "^", mfc="none", color="gray", label=">= lower bound (no fall found)")
        ax.set_theta_zero_location("N")  # forward up, left to the left
        ax.set_title("largest push survived [N s], %s support\n(0 deg forward, 90 deg left)" % ph, pad=20)
        ax.legend(fontsize=7, loc="lower left", bbox_to_anchor=(-0.15, -0.2))
    fig.tight_layout()
    fig.savefig(d + "/push_limits.png", dpi=110, bbox_inches="tight")

runs = list(csv.DictReader(open(d + "/runs.csv")))
for r in runs:
    r["solver"] = "%s %s Hz" % (r["solver"], r["rate_hz"])
fig, ax = plt.subplots(figsize=(9, 4.5))
data, labels = [], []
for s in solvers:
    for key, name in (("qp_p50_us", "p50"), ("qp_p99_us", "p99")):
        v = [float(r[key]) for r in runs if r["solver"] == s and r[key] not in ("", "nan") and float(r[key]) > 0]
        if v:
            data.append(v)
            labels.append("%s %s" % (s, name))
# A box says quartiles: from fewer than 5 runs there are none to draw, so each run is a point.
MIN_RUNS_FOR_BOX = 5
if data:
    for i, v in enumerate(data, start=1):
        if len(v) >= MIN_RUNS_FOR_BOX:
            ax.boxplot([v], positions=[i], vert=False, showfliers=True, widths=0.6)
        else:
            ax.plot(v, [i] * len(v), "o", ms=5, color="C0", alpha=0.8)
    ax.set_yticks(range(1, len(labels) + 1))
    ax.set_yticklabels(labels)
    ax.set_ylim(0.5, len(labels) + 0.5)
    ax.set_xscale("log")
ax.set_xlabel("whole-body QP solve time [us], each run's p50 and p99 (a box over >= %d runs, else a point per run)"
              % MIN_RUNS_FOR_BOX, fontsize=9)
ax.set_title("QP time distribution per solver")
fig.tight_layout()
fig.savefig(d + "/qp_time.png", dpi=110, bbox_inches="tight")
)PY";

}  // namespace

bool writeReport(const fs::path& dir, const CampaignTable& t, const CampaignResults& res, const ReportContext& ctx) {
  fs::create_directories(dir);
  {
    std::ofstream csv(dir / "results.csv");
    csv << "solver,scenario,kind,runs,succeeded,success_rate,falls,failed_jobs,final_error_mean_m,final_error_max_m,"
           "qp_solves,qp_failures,qp_p50_us,qp_p99_us,cycle_p50_us,cycle_p99_us,rate_hz,deadline_misses,runs_with_misses\n";
    for (const ScenarioRow& r : t.rows)
      csv << fmt::format("{},{},{},{},{},{:.4f},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.solver, r.scenario, r.kind,
                         r.runs, r.succeeded, r.successRate(), r.falls, r.failed_jobs, r.final_error_mean_m,
                         r.final_error_max_m, r.qp_solves, r.qp_failures, r.qp_p50_us, r.qp_p99_us, r.cycle_p50_us,
                         r.cycle_p99_us, rateLabel(r.rate_hz), r.deadline_misses, r.runs_with_misses);
  }
  {
    std::ofstream csv(dir / "push_limits.csv");
    // limit_ns is empty when no fall bracketed it (at the ceiling: survived_ns is a lower bound).
    csv << "solver,rate_hz,direction,direction_deg,phase,limit_ns,survived_ns,first_fall_ns,at_ceiling,ceiling_ns,"
           "complete,probes\n";
    for (const PushRow& p : t.pushes)
      csv << fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", p.solver, rateLabel(p.rate_hz), p.direction,
                         directionDeg(p.direction), p.phase, p.fell ? fmt::format("{}", p.limit_ns) : "", p.limit_ns,
                         p.fell ? fmt::format("{}", p.first_fall_ns) : "", p.at_ceiling ? 1 : 0, p.ceiling_ns,
                         p.complete ? 1 : 0, p.probes);
  }
  {
    std::ofstream csv(dir / "runs.csv");
    csv << "id,solver,scenario,seed,direction,phase,impulse_ns,completed,fell,final_error_m,qp_p50_us,qp_p99_us,"
           "cycle_p50_us,cycle_p99_us,wall_s,rate_hz,timing,deadline_misses,computation_p99_ms,delay_p99_ms\n";
    auto line = [&](const Job& j, const JobResult& r) {
      csv << fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.1f},{},{},{},{},{}\n", j.id, j.solver, j.scenario,
                         j.seed, j.direction, j.phase, j.impulse_ns, r.completed ? 1 : 0, r.fell ? 1 : 0,
                         r.has_final_error ? r.final_error_m : -1.0, r.qp_p50_us, r.qp_p99_us, r.cycle_p50_us,
                         r.cycle_p99_us, r.wall_s, rateLabel(j.rate_hz), r.has_timing ? r.timing_mode : "ideal",
                         r.deadline_misses, r.computation_p99_ms, r.delay_p99_ms);
    };
    for (const Job& j : res.scenario_jobs)
      if (auto it = res.results.find(j.id); it != res.results.end()) line(j, it->second);
  }
  std::ofstream(dir / "plot.py") << kPlotScript;
  const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}' > '{}' 2>&1", (dir / "plot.py").string(),
                                      dir.string(), (dir / "plot.log").string());
  const bool plotted = std::system(cmd.c_str()) == 0;

  std::ofstream md(dir / "report.md");
  md << "# Robustness campaign\n\n";
  md << fmt::format("Command: `{}`\n\nEngine: {} ({} parallel jobs); wall time {:.0f} s; {} jobs ({} run now, {} "
                    "from earlier runs of the same campaign)\n\nCPU: {}\n\nLibraries: ",
                    ctx.command, ctx.engine, ctx.jobs, ctx.wall_s, t.jobs_total, t.jobs_run, t.jobs_reused, ctx.cpu);
  for (std::size_t k = 0; k < ctx.libraries.size(); ++k)
    md << (k ? ", " : "") << ctx.libraries[k].first << " = " << ctx.libraries[k].second;
  md << "\n\nA run succeeds when it completes its scenario without a fall (and, for scripted walks, ends within the "
        "campaign's `success_final_error_m` of the goal). Final error: the true mid-feet frame against the goal, over "
        "the runs that did not fall. QP and cycle times: the median of the runs' p50 and the worst of their p99. A "
        "failed job crashed, timed out or printed no summary; it is listed, not counted as a fall.\n\n";
  md << "Control rates: each job's `[walking] control_period_s` is 1 / rate; `[sim] timing = \"" << t.timing
     << "\"` (time-true unless \"ideal\": a cycle's references reach the servos only when its computation ends, and "
        "a computation longer than the period is a deadline miss).\n\n";
  md << markdownTable(t) << "\n";
  if (plotted) {
    md << "![success rate per solver and scenario](success.png)\n\n";
    if (!t.pushes.empty()) md << "![push limits](push_limits.png)\n\n";
    md << "![QP time distribution](qp_time.png)\n\n";
  } else {
    md << "Plots not made (see plot.log; needs /usr/bin/python3 with matplotlib).\n\n";
  }
  md << "Data: `results.csv`, `push_limits.csv`, `runs.csv`; every job's summary in the campaign folder's `jobs/`.\n";
  md.flush();
  if (!md) throw std::runtime_error((dir / "report.md").string() + ": cannot write");
  return plotted;
}

}  // namespace telewalk::runtime::campaign
