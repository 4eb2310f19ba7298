// Issue 15, the campaign's machinery without the robot: the campaign TOML's validation (file, line,
// key), the job expansion, the bisection on a fake survival oracle, the results store, the JSON
// reader, and the local scheduler driving a fake `telewalk` (a shell script that prints walk summaries
// and falls above an impulse threshold): failed and timed-out jobs, resume without rerunning.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <set>
#include <sstream>

#include "io/config.hpp"
#include "io/json_reader.hpp"
#include "runtime/campaign.hpp"
#include "runtime/campaign_slurm.hpp"

namespace telewalk::runtime::campaign {
namespace {

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("telewalk_campaign_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string kWalkShort = TELEWALK_SOURCE_DIR "/config/walk_short.toml";

// A campaign file whose scenarios start from the shipped short walk (absolute path).
fs::path writeCampaign(const fs::path& dir, const std::string& body) {
  const fs::path p = dir / "campaign.toml";
  std::ofstream(p) << body;
  return p;
}

const std::string kHeader = "[campaign]\nsolvers = [\"active-set\", \"ipopt\"]\nseeds = [1, 2, 3]\n";

// ---- validation ----

io::ConfigError loadError(const fs::path& file) {
  try {
    (void)CampaignSpec::load(file);
  } catch (const io::ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for " << file;
  return io::ConfigError("", 0, 0, "", "");
}

TEST(CampaignSpec, AnOverrideErrorNamesTheCampaignFileLineAndKey) {
  const fs::path d = tempDir("spec_errors");
  // A misspelt terrain key: rejected by the plant's own validation, reported at the override's line.
  auto f = writeCampaign(d, kHeader + "[scenarios.a]\nconfig = \"" + kWalkShort +
                                "\"\n[scenarios.a.plant.terrain]\nslope_dg = 3.0\n");
  io::ConfigError e = loadError(f);
  EXPECT_EQ(e.file(), f.string());
  EXPECT_EQ(e.line(), 7);
  EXPECT_EQ(e.key(), "scenarios.a.plant.terrain.slope_dg");
  // Out of range: the plant's range in the message, the campaign's line.
  f = writeCampaign(d, kHeader + "[scenarios.a]\nconfig = \"" + kWalkShort +
                           "\"\n[scenarios.a.plant.terrain]\nslope_deg = 40.0\n");
  e = loadError(f);
  EXPECT_EQ(e.line(), 7);
  EXPECT_EQ(e.key(), "scenarios.a.plant.terrain.slope_deg");
  EXPECT_NE(e.reason().find("15"), std::string::npos) << e.what();
  // A scalar that is neither a scenario key nor an override table.
  f = writeCampaign(d, kHeader + "[scenarios.a]\nconfig = \"" + kWalkShort + "\"\nseed = 4\n");
  e = loadError(f);
  EXPECT_EQ(e.key(), "scenarios.a.seed");
  EXPECT_EQ(e.line(), 6);
  // Unknown solver, missing base config, unknown push direction.
  f = writeCampaign(d, "[campaign]\nsolvers = [\"active-set\", \"osqp\"]\nseeds = [1]\n[scenarios.a]\nconfig = \"" +
                           kWalkShort + "\"\n");
  e = loadError(f);
  EXPECT_EQ(e.key(), "campaign.solvers");
  EXPECT_NE(std::string(e.what()).find("osqp"), std::string::npos);
  f = writeCampaign(d, kHeader + "[scenarios.a]\nconfig = \"no_such_walk.toml\"\n");
  EXPECT_EQ(loadError(f).key(), "scenarios.a.config");
  f = writeCampaign(d, kHeader + "[scenarios.a]\nconfig = \"" + kWalkShort + "\"\n[push_bisection]\nconfig = \"" +
                           kWalkShort + "\"\ndirections = [\"up\"]\nphases = [\"single\"]\n");
  EXPECT_EQ(loadError(f).key(), "push_bisection.directions");
  // Seeded scenarios need [plant] (the seed goes there); the ideal plant is a config without one.
  const fs::path no_plant = d / "no_plant.toml";
  {
    std::string t = readAll(kWalkShort);
    t.replace(t.find("\"../models/icub/robot.toml\""), 27, "\"" TELEWALK_SOURCE_DIR "/models/icub/robot.toml\"");
    const auto a = t.find("[plant]"), b = t.find("[sim]");
    t.erase(a, b - a);
    std::ofstream(no_plant) << t;
  }
  f = writeCampaign(d, kHeader + "[scenarios.a]\nconfig = \"" + no_plant.string() + "\"\n");
  EXPECT_EQ(loadError(f).key(), "scenarios.a.seeded");
  fs::remove_all(d);
}

TEST(CampaignSpec, ShippedCampaignsLoadAndExpand) {
  const CampaignSpec spec = CampaignSpec::load(TELEWALK_SOURCE_DIR "/config/campaign.toml");
  EXPECT_EQ(spec.solvers.size(), 4u);
  ASSERT_EQ(spec.scenarios.size(), 9u);
  int seeded = 0;
  for (const auto& s : spec.scenarios) seeded += s.seeded;
  const std::size_t seeds = spec.seeds.size();
  const auto jobs = expandScenarioJobs(spec, spec.solvers);
  EXPECT_EQ(jobs.size(), (seeded * seeds + (9 - seeded)) * 4);
  const auto two = expandScenarioJobs(spec, {"active-set", "ceres"});
  EXPECT_EQ(two.size(), jobs.size() / 2);
  std::set<std::string> ids;
  for (const Job& j : jobs) {
    EXPECT_TRUE(ids.insert(j.id).second) << j.id;
    if (j.kind == "teleop") {
      EXPECT_EQ(j.args.front(), "demo");
    } else {
      EXPECT_EQ(j.args.front(), "walk");
    }
    // The job's own config: the robot as an absolute path, the seed in [plant].
    EXPECT_NE(j.config_text.find("description = '" TELEWALK_SOURCE_DIR), std::string::npos) << j.config_text.substr(0, 300);
    const auto* sc = &*std::find_if(spec.scenarios.begin(), spec.scenarios.end(), [&](const Scenario& s) { return s.name == j.scenario; });
    if (sc->seeded) {
      EXPECT_NE(j.config_text.find("seed = " + std::to_string(j.seed)), std::string::npos);
    }
  }
  // The overrides reach the job: slope_up's terrain, the nominal's ideal profile.
  for (const Job& j : jobs) {
    if (j.scenario == "slope_up") {
      EXPECT_NE(j.config_text.find("slope_deg = 3.0"), std::string::npos);
    }
    if (j.scenario == "nominal") {
      EXPECT_NE(j.config_text.find("profile = 'ideal'"), std::string::npos);
    }
  }
  // Bisection: solver x direction x phase chains; a probe carries one phase-triggered push.
  const auto chains = makeChains(spec, spec.solvers);
  EXPECT_EQ(chains.size(), 4u * spec.bisection.directions.size() * spec.bisection.phases.size());
  const Job probe = makeProbeJob(spec, chains.front(), 8.0);
  EXPECT_NE(probe.config_text.find("impulse_ns = 8.0"), std::string::npos) << probe.config_text;
  EXPECT_NE(probe.config_text.find("at_phase = '" + chains.front().phase + "'"), std::string::npos);
  EXPECT_NE(makeProbeJob(spec, chains.front(), 4.0).id, probe.id);
  // The same content gives the same id (what resume relies on); different content a different one.
  EXPECT_EQ(makeProbeJob(spec, chains.front(), 8.0).id, probe.id);

  const CampaignSpec ci = CampaignSpec::load(TELEWALK_SOURCE_DIR "/config/campaign_ci.toml");
  EXPECT_EQ(expandScenarioJobs(ci, ci.solvers).size(), 2u);
  EXPECT_FALSE(ci.bisection.enabled);
}

// ---- bisection ----

// Runs a chain against "survives below threshold" and returns it.
PushBisection bisect(double threshold, double max = 16, double tol = 1, int max_probes = 6) {
  PushBisection b(max, tol, max_probes);
  while (auto imp = b.next()) b.record(*imp, *imp <= threshold);
  return b;
}

TEST(PushBisection, FindsTheThresholdWithinToleranceOnAFakeOracle) {
  for (double threshold : {0.3, 2.0, 5.2, 7.77, 9.99, 12.5, 15.5}) {
    const PushBisection b = bisect(threshold);
    EXPECT_LE(b.limit(), threshold) << threshold;
    EXPECT_GT(b.firstFailure(), threshold) << threshold;
    EXPECT_LE(b.firstFailure() - b.limit(), 1.0 + 1e-9) << threshold;
    EXPECT_LE(b.probes(), 6);
    EXPECT_FALSE(b.survivedMax());
  }
  const PushBisection strong = bisect(100);
  EXPECT_TRUE(strong.survivedMax());
  EXPECT_EQ(strong.probes(), 1);  // the largest impulse first: nothing to bisect
  EXPECT_DOUBLE_EQ(strong.limit(), 16);
  const PushBisection weak = bisect(-1);  // falls at any push: the limit stays 0
  EXPECT_DOUBLE_EQ(weak.limit(), 0);
  EXPECT_LE(weak.firstFailure(), 1.0);
  // The probe budget bounds the chain even when the tolerance would need more.
  const PushBisection bounded = bisect(3.3, 16, 0.01, 4);
  EXPECT_EQ(bounded.probes(), 4);
  EXPECT_TRUE(bounded.done());
  EXPECT_LE(bounded.limit(), 3.3);
}

TEST(PushBisection, ReplayingRecordedOutcomesGivesTheSameProbes) {
  PushBisection a(16, 1, 6), b(16, 1, 6);
  std::vector<double> seq;
  while (auto imp = a.next()) {
    seq.push_back(*imp);
    a.record(*imp, *imp <= 6.4);
  }
  for (double imp : seq) {
    ASSERT_TRUE(b.next().has_value());
    EXPECT_DOUBLE_EQ(*b.next(), imp);
    b.record(imp, imp <= 6.4);
  }
  EXPECT_TRUE(b.done());
  EXPECT_DOUBLE_EQ(a.limit(), b.limit());
}

// ---- JSON reader and store ----

TEST(FlatJson, FlattensObjectsAndArrays) {
  const auto j = io::FlatJson::parse(
      R"({"a": 1.5, "b": {"c": true, "d": [1, {"e": "x\"y"}]}, "n": null, "s": "\u00e9"})");
  EXPECT_DOUBLE_EQ(*j.number("a"), 1.5);
  EXPECT_TRUE(*j.boolean("b.c"));
  EXPECT_EQ(j.arraySize("b.d"), 2);
  EXPECT_DOUBLE_EQ(*j.number("b.d[0]"), 1);
  EXPECT_EQ(j.string("b.d[1].e"), "x\"y");
  EXPECT_TRUE(j.has("n"));
  EXPECT_FALSE(j.number("n").has_value());
  EXPECT_EQ(j.string("s"), "\xc3\xa9");
  EXPECT_THROW(io::FlatJson::parse("{\"a\": 1"), io::JsonParseError);
  EXPECT_THROW(io::FlatJson::parse("{\"a\": 1} x"), io::JsonParseError);
  EXPECT_THROW(io::FlatJson::parse(std::string(100, '[')), io::JsonParseError);
}

TEST(ResultStore, SavesAtomicallyAndSkipsDamagedFiles) {
  const fs::path d = tempDir("store");
  const ResultStore store(d);
  JobResult r;
  r.id = "nominal.active-set-0000";
  r.reason = "exit 2";
  r.exit_code = 2;
  r.stderr_tail = "telewalk walk: bad \"thing\"\n";
  store.save(r, "");
  const auto back = store.load(r.id);
  ASSERT_TRUE(back.has_value());
  EXPECT_FALSE(back->completed);
  EXPECT_EQ(back->exit_code, 2);
  EXPECT_EQ(back->stderr_tail, r.stderr_tail);
  for (const auto& e : fs::directory_iterator(store.jobsDir()))
    EXPECT_EQ(e.path().extension(), ".json") << "a temporary file was left: " << e.path();
  std::ofstream(store.jobsDir() / "broken.json") << "{\"id\": \"broken\", \"completed\": tr";
  EXPECT_FALSE(store.load("broken").has_value());  // runs again rather than poisoning the table
  EXPECT_FALSE(store.load("absent").has_value());
  fs::remove_all(d);
}

TEST(SlurmJobList, LinesRoundTrip) {
  const fs::path d = tempDir("joblist");
  Job j;
  j.id = "a.b-1234";
  j.timeout_s = 12.5;
  j.args = {"walk", "--config", "{CONFIG}", "--json"};
  std::ofstream(d / "list") << "x\t1\twalk\n" << jobListLine(j) << "\n";
  const Job back = readJobListLine(d / "list", 1);
  EXPECT_EQ(back.id, j.id);
  EXPECT_DOUBLE_EQ(back.timeout_s, 12.5);
  EXPECT_EQ(back.args, j.args);
  EXPECT_THROW(readJobListLine(d / "list", 2), std::runtime_error);
  fs::remove_all(d);
}

// ---- the scheduler, with a fake telewalk ----

// A stand-in for build/bin/telewalk: logs each call, fails on request, and prints a walk summary
// that falls when the config's push is above 7.3 N s.
fs::path writeFakeTelewalk(const fs::path& dir) {
  const fs::path p = dir / "fake_telewalk.sh";
  std::ofstream(p) << R"SH(#!/bin/sh
cfg=""; solver=""
while [ $# -gt 0 ]; do
  case "$1" in --config) cfg="$2"; shift;; --solver) solver="$2"; shift;; esac; shift
done
echo "$cfg" >> "$(dirname "$0")/calls.log"
if grep -q "crash_me" "$cfg"; then echo "fake: crashing" >&2; kill -9 $$; fi
if grep -q "hang_me" "$cfg"; then sleep 30; fi
imp=$(sed -n 's/^ *impulse_ns *= *//p' "$cfg" | head -1)
fell=false; pushes="[]"
if [ -n "$imp" ]; then
  pushes='[{"name": "campaign_probe", "time_s": 2.4}]'
  fell=$(awk -v i="$imp" 'BEGIN { print (i > 7.3) ? "true" : "false" }')
fi
echo "warning: a line before the summary"
printf '{"solver": "%s", "fell": %s, "scenario_completed": true, "final_position_error_m": 0.02, "qp_solves": 100, "qp_failures": 1, "qp_solve_time_us": {"p50": 40, "p99": 90, "max": 120}, "cycle_time_us": {"p50": 70, "p99": 150, "max": 200}, "simulated_s": 8, "pushes_applied": %s}\n' "$solver" "$fell" "$pushes"
[ "$fell" = true ] && exit 1
exit 0
)SH";
  ::chmod(p.c_str(), 0755);
  return p;
}

int countLines(const fs::path& p) {
  std::ifstream in(p);
  std::string l;
  int n = 0;
  while (std::getline(in, l)) ++n;
  return n;
}

TEST(CampaignRunner, RunsBisectsRecordsFailuresAndResumesWithoutRerunning) {
  const fs::path d = tempDir("runner");
  const fs::path fake = writeFakeTelewalk(d);
  const auto f = writeCampaign(
      d, "[campaign]\nsolvers = [\"active-set\"]\nseeds = [1, 2]\ntimeout_s = 2\n"
         "[scenarios.flat]\nconfig = \"" + kWalkShort + "\"\n"
         "[scenarios.crash]\nconfig = \"" + kWalkShort + "\"\nseeded = false\n[scenarios.crash.scenario]\nsequence = [\"walk 0.1\", \"stop\"]\n"
         "[scenarios.crash.plant.pushes.crash_me]\ntime_s = 1.0\nimpulse_ns = 0.0\n"
         "[scenarios.hang]\nconfig = \"" + kWalkShort + "\"\nseeded = false\n[scenarios.hang.plant.pushes.hang_me]\ntime_s = 1.0\nimpulse_ns = 0.0\n"
         "[push_bisection]\nconfig = \"" + kWalkShort + "\"\ndirections = [\"forward\", \"left\"]\nphases = [\"single\"]\n"
         "max_impulse_ns = 16.0\ntolerance_ns = 1.0\nmax_probes = 6\n");
  const CampaignSpec spec = CampaignSpec::load(f);
  const ResultStore store(d / "store");
  RunOptions o;
  o.jobs = 2;
  o.executable = fake;
  // Interrupted after three jobs (as Ctrl-C would): the finished ones stay, nothing half-written.
  int seen = 0;
  o.progress = [&](const ProgressEvent& e) { seen = e.done; };
  o.cancel = [&] { return seen >= 3; };
  const CampaignResults first = runLocal(spec, spec.solvers, store, o);
  EXPECT_TRUE(first.cancelled);
  const int calls_first = countLines(d / "calls.log");
  EXPECT_GE(calls_first, 3);
  std::map<std::string, std::string> stored;
  for (const auto& e : fs::directory_iterator(store.jobsDir()))
    if (e.path().extension() == ".json") stored[e.path().filename().string()] = readAll(e.path());
  EXPECT_GE(stored.size(), 3u);

  o.cancel = {};
  const CampaignResults second = runLocal(spec, spec.solvers, store, o);
  EXPECT_FALSE(second.cancelled);
  EXPECT_EQ(second.jobs_reused, static_cast<int>(stored.size()));
  // Finished jobs were not run again, and their files are unchanged.
  EXPECT_EQ(countLines(d / "calls.log"), calls_first + second.jobs_run - 0);
  for (const auto& [name, text] : stored) EXPECT_EQ(readAll(store.jobsDir() / name), text) << name;

  const CampaignTable t = aggregate(spec, second);
  ASSERT_EQ(t.rows.size(), 3u);
  const ScenarioRow& flat = t.rows[0];
  EXPECT_EQ(flat.scenario, "flat");
  EXPECT_EQ(flat.runs, 2);
  EXPECT_EQ(flat.succeeded, 2);
  EXPECT_EQ(flat.qp_failures, 2);
  EXPECT_DOUBLE_EQ(flat.qp_p50_us, 40);
  EXPECT_DOUBLE_EQ(flat.final_error_max_m, 0.02);
  // The crash and the hang are failed jobs with their cause, not falls.
  EXPECT_EQ(t.rows[1].failed_jobs, 1);
  EXPECT_EQ(t.rows[1].falls, 0);
  EXPECT_EQ(t.rows[2].failed_jobs, 1);
  ASSERT_EQ(t.failed.size(), 2u);
  std::string reasons = t.failed[0].reason + " | " + t.failed[1].reason;
  EXPECT_NE(reasons.find("signal 9"), std::string::npos) << reasons;
  EXPECT_NE(reasons.find("timeout"), std::string::npos) << reasons;
  EXPECT_NE((t.failed[0].stderr_tail + t.failed[1].stderr_tail).find("fake: crashing"), std::string::npos);
  // The fake falls above 7.3 N s: the bisection brackets it within the tolerance.
  ASSERT_EQ(t.pushes.size(), 2u);
  for (const PushRow& p : t.pushes) {
    EXPECT_TRUE(p.complete);
    EXPECT_LE(p.limit_ns, 7.3);
    EXPECT_GT(p.first_fall_ns, 7.3);
    EXPECT_LE(p.first_fall_ns - p.limit_ns, 1.0);
  }
  // A third run finds everything done and runs nothing; --retry-failed runs the two failures again.
  const int calls_done = countLines(d / "calls.log");
  EXPECT_EQ(runLocal(spec, spec.solvers, store, o).jobs_run, 0);
  EXPECT_EQ(countLines(d / "calls.log"), calls_done);
  o.retry_failed = true;
  EXPECT_EQ(runLocal(spec, spec.solvers, store, o).jobs_run, 2);

  // The report's files; the markdown has the table and names the failures.
  ReportContext ctx;
  ctx.command = "test";
  const fs::path report = d / "report";
  writeReport(report, t, second, ctx);
  const std::string md = readAll(report / "report.md");
  EXPECT_NE(md.find("| active-set | flat | 2/2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Failed jobs (2)"), std::string::npos);
  for (const char* f : {"results.csv", "push_limits.csv", "runs.csv"}) EXPECT_GT(fs::file_size(report / f), 50u) << f;
  fs::remove_all(d);
}

}  // namespace
}  // namespace telewalk::runtime::campaign
