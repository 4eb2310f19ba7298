// Issues 15 and 30, the campaign's machinery without the robot: the campaign TOML's validation (file,
// line, key), the job expansion (with the rate axis), the bisection on a fake survival oracle
// (doubling to a fall, the ceiling), the verdict, the results store, the JSON reader, and the local
// scheduler driving a fake `telewalk` (a shell script that prints walk summaries, falls above an
// impulse threshold and misses deadlines at 1 kHz): failed and timed-out jobs, resume without rerunning.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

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
  EXPECT_EQ(spec.rates_hz, (std::vector<double>{100, 500, 1000}));
  EXPECT_EQ(spec.timing, "measured");
  int seeded = 0;
  for (const auto& s : spec.scenarios) seeded += s.seeded;
  const std::size_t seeds = spec.seeds.size();
  const auto jobs = expandScenarioJobs(spec, spec.solvers);
  EXPECT_EQ(jobs.size(), (seeded * seeds + (9 - seeded)) * 4 * 3);
  const auto two = expandScenarioJobs(spec, {"active-set", "ceres"});
  EXPECT_EQ(two.size(), jobs.size() / 2);
  // Each rate's jobs carry its period and the campaign's timing.
  std::map<std::string, int> per_rate;
  for (const Job& j : jobs) {
    ++per_rate[rateLabel(j.rate_hz)];
    const toml::table t = toml::parse(j.config_text);
    EXPECT_DOUBLE_EQ(t["walking"]["control_period_s"].value_or(0.0), 1.0 / j.rate_hz) << j.id;
    EXPECT_EQ(t["sim"]["timing"].value_or(std::string()), "measured") << j.id;
    EXPECT_LE(t["sim"]["max_step_s"].value_or(1.0), 1.0 / j.rate_hz + 1e-15) << j.id;
    EXPECT_NE(j.id.find("." + rateLabel(j.rate_hz) + "hz"), std::string::npos) << j.id;
  }
  EXPECT_EQ(per_rate.size(), 3u);
  EXPECT_EQ(per_rate["100"], per_rate["1000"]);
  std::set<std::string> ids;
  for (const Job& j : jobs) {
    EXPECT_TRUE(ids.insert(j.id).second) << j.id;
    if (j.kind == "teleop") {
      EXPECT_EQ(j.args.front(), "demo");
      // The scripted operator on simulated time: the whole script whatever the machine's speed.
      const auto clock = std::find(j.args.begin(), j.args.end(), "--operator-clock");
      ASSERT_NE(clock, j.args.end());
      EXPECT_EQ(*(clock + 1), "sim");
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
  EXPECT_DOUBLE_EQ(spec.bisection.ceiling_ns, 200);
  EXPECT_DOUBLE_EQ(spec.bisection.tolerance_ns, 0.5);
  const Job probe = makeProbeJob(spec, chains.front(), 8.0);
  EXPECT_DOUBLE_EQ(toml::parse(probe.config_text)["walking"]["control_period_s"].value_or(0.0), 1.0 / spec.bisection.rate_hz);
  EXPECT_NE(probe.config_text.find("impulse_ns = 8.0"), std::string::npos) << probe.config_text;
  EXPECT_NE(probe.config_text.find("at_phase = '" + chains.front().phase + "'"), std::string::npos);
  EXPECT_NE(makeProbeJob(spec, chains.front(), 4.0).id, probe.id);
  // The same content gives the same id (what resume relies on); different content a different one.
  EXPECT_EQ(makeProbeJob(spec, chains.front(), 8.0).id, probe.id);

  const CampaignSpec ci = CampaignSpec::load(TELEWALK_SOURCE_DIR "/config/campaign_ci.toml");
  EXPECT_EQ(expandScenarioJobs(ci, ci.solvers).size(), 2u);
  EXPECT_EQ(ci.rates_hz, (std::vector<double>{100}));
  EXPECT_FALSE(ci.bisection.enabled);
}

TEST(CampaignSpec, TheRateAxisMultipliesTheJobsAndIsValidated) {
  const fs::path d = tempDir("rates");
  const std::string scenarios = "[scenarios.a]\nconfig = \"" + kWalkShort + "\"\n[scenarios.b]\nconfig = \"" + kWalkShort +
                                "\"\nseeded = false\n[scenarios.b.plant]\nprofile = \"ideal\"\n";
  auto f = writeCampaign(d, "[campaign]\nsolvers = [\"active-set\", \"ipopt\"]\nseeds = [1, 2, 3]\nrates_hz = [100, 500]\n"
                            "timing = \"ideal\"\n" + scenarios);
  const CampaignSpec spec = CampaignSpec::load(f);
  const auto jobs = expandScenarioJobs(spec, spec.solvers);
  // (3 seeds of a + 1 run of b) x 2 solvers x 2 rates.
  ASSERT_EQ(jobs.size(), 16u);
  std::set<std::string> ids;
  int at500 = 0;
  for (const Job& j : jobs) {
    EXPECT_TRUE(ids.insert(j.id).second) << j.id;
    if (j.rate_hz == 500) {
      ++at500;
      EXPECT_NE(j.config_text.find("control_period_s = 0.002"), std::string::npos) << j.config_text;
    }
    EXPECT_NE(j.config_text.find("timing = 'ideal'"), std::string::npos);
  }
  EXPECT_EQ(at500, 8);
  // The same scenario, solver and seed at two rates: two jobs, two results.
  EXPECT_NE(jobs.front().id.substr(jobs.front().id.find('-')), jobs[8].id.substr(jobs[8].id.find('-')));
  // Rates out of the period's range, repeated, an unknown timing, a profile without its times.
  const std::string head = "[campaign]\nsolvers = [\"active-set\"]\nseeds = [1]\n";
  f = writeCampaign(d, head + "rates_hz = [100, 5]\n" + scenarios);
  io::ConfigError e = loadError(f);
  EXPECT_EQ(e.key(), "campaign.rates_hz[1]");  // the offending element
  EXPECT_EQ(e.line(), 4);
  f = writeCampaign(d, head + "rates_hz = [100, 100.0]\n" + scenarios);
  EXPECT_EQ(loadError(f).key(), "campaign.rates_hz");
  f = writeCampaign(d, head + "timing = \"fast\"\n" + scenarios);
  EXPECT_EQ(loadError(f).key(), "campaign.timing");
  f = writeCampaign(d, head + "timing = \"profile\"\n" + scenarios);
  EXPECT_EQ(loadError(f).key(), "campaign.timing");
  f = writeCampaign(d, head + "constant_cycle_time_s = 0.001\n" + scenarios);
  EXPECT_EQ(loadError(f).key(), "campaign.constant_cycle_time_s");
  f = writeCampaign(d, head + scenarios + "[push_bisection]\nconfig = \"" + kWalkShort +
                           "\"\ndirections = [\"left\"]\nphases = [\"single\"]\nfirst_probe_ns = 300.0\n");
  EXPECT_EQ(loadError(f).key(), "push_bisection.first_probe_ns");
  // A profile per solver and rate (as bench budget --write-profile names them): each job gets its own.
  const std::string profile_text = "[cycle_time_profile]\nperiod_s = 0.01\ncycle_times_s = [0.001]\n";
  for (const char* name : {"cycle-active-set-100hz.toml", "cycle-active-set-500hz.toml", "cycle-ipopt-100hz.toml"})
    std::ofstream(d / name) << profile_text;
  const std::string per_solver = "[campaign]\nsolvers = [\"active-set\", \"ipopt\"]\nseeds = [1]\nrates_hz = [100, 500]\n"
                                 "timing = \"profile\"\ntiming_profile = \"cycle-{solver}-{rate}hz.toml\"\n";
  f = writeCampaign(d, per_solver + scenarios);
  e = loadError(f);  // ipopt at 500 Hz has none
  EXPECT_EQ(e.key(), "campaign.timing_profile");
  EXPECT_NE(std::string(e.what()).find("ipopt at 500 Hz"), std::string::npos) << e.what();
  std::ofstream(d / "cycle-ipopt-500hz.toml") << profile_text;
  const CampaignSpec profiled = CampaignSpec::load(f);
  for (const Job& j : expandScenarioJobs(profiled, profiled.solvers)) {
    const std::string expected = "cycle-" + j.solver + "-" + rateLabel(j.rate_hz) + "hz.toml";
    EXPECT_NE(j.config_text.find(expected), std::string::npos) << j.id << "\n" << j.config_text;
  }
  fs::remove_all(d);
}

// ---- bisection ----

// Runs a chain against "survives up to threshold" and returns it with its probes.
PushBisection bisect(double threshold, std::vector<double>* probes = nullptr, double first = 8, double ceiling = 200,
                     double tol = 0.5, int max_probes = 16) {
  PushBisection b(first, ceiling, tol, max_probes);
  while (auto imp = b.next()) {
    if (probes) probes->push_back(*imp);
    b.record(*imp, *imp <= threshold);
  }
  return b;
}

// Issue 25: the engine axis doubles the jobs and chains; MuJoCo's carry [sim] engine and "@mujoco" in
// their ids and rows, Simbody's jobs are the ones of before (same ids: a stored campaign resumes).
TEST(CampaignSpec, TheEngineAxisMultipliesTheJobsAndIsValidated) {
  const fs::path d = tempDir("engines");
  const std::string scenarios = "[scenarios.a]\nconfig = \"" + kWalkShort + "\"\n";
  const std::string head = "[campaign]\nsolvers = [\"active-set\"]\nseeds = [1, 2]\ntiming = \"ideal\"\n";
  const CampaignSpec simbody = CampaignSpec::load(writeCampaign(d, head + scenarios));
  const auto before = expandScenarioJobs(simbody, simbody.solvers);
  const CampaignSpec both = CampaignSpec::load(writeCampaign(d, head + "engines = [\"simbody\", \"mujoco\"]\n" + scenarios));
  const auto jobs = expandScenarioJobs(both, both.solvers);
  ASSERT_EQ(before.size(), 2u);
  ASSERT_EQ(jobs.size(), 4u);
  int on_mujoco = 0;
  for (const Job& j : jobs) {
    const bool mj = j.solver == "active-set@mujoco";
    on_mujoco += mj;
    EXPECT_EQ(j.config_text.find("engine = 'mujoco'") != std::string::npos, mj) << j.config_text;
    EXPECT_EQ(j.id.find("@mujoco") != std::string::npos, mj) << j.id;
    // The command line names the solver; the engine is the config's.
    const auto solver = std::find(j.args.begin(), j.args.end(), "--solver");
    ASSERT_NE(solver, j.args.end());
    EXPECT_EQ(*(solver + 1), "active-set");
    if (!mj) {
      EXPECT_TRUE(std::any_of(before.begin(), before.end(), [&](const Job& b) { return b.id == j.id; })) << j.id;
    }
  }
  EXPECT_EQ(on_mujoco, 2);
  EXPECT_EQ(splitEngineLabel("ipopt@mujoco"), std::make_pair(std::string("ipopt"), std::string("mujoco")));
  EXPECT_EQ(splitEngineLabel("ipopt"), std::make_pair(std::string("ipopt"), std::string("simbody")));
  io::ConfigError e = loadError(writeCampaign(d, head + "engines = [\"bullet\"]\n" + scenarios));
  EXPECT_EQ(e.key(), "campaign.engines");
  EXPECT_EQ(e.line(), 5);
  EXPECT_EQ(loadError(writeCampaign(d, head + "engines = [\"mujoco\", \"mujoco\"]\n" + scenarios)).key(), "campaign.engines");
  EXPECT_EQ(loadError(writeCampaign(d, head + "engines = []\n" + scenarios)).key(), "campaign.engines");
}

// Issue 24: the whole-body axis: every job once per mode, the torque jobs' configs with [whole_body]
// mode = "torque" and labels ending "+torque", the velocity jobs as before; modes validated.
TEST(CampaignSpec, TheWholeBodyAxisMultipliesTheJobsAndIsValidated) {
  const fs::path d = tempDir("modes");
  const std::string scenarios = "[scenarios.a]\nconfig = \"" + kWalkShort + "\"\n";
  const std::string head = "[campaign]\nsolvers = [\"active-set\"]\nseeds = [1, 2]\ntiming = \"ideal\"\n";
  const CampaignSpec velocity = CampaignSpec::load(writeCampaign(d, head + scenarios));
  const auto before = expandScenarioJobs(velocity, velocity.solvers);
  const CampaignSpec both = CampaignSpec::load(
      writeCampaign(d, head + "whole_body_modes = [\"velocity\", \"torque\"]\nengines = [\"simbody\", \"mujoco\"]\n" + scenarios));
  const auto jobs = expandScenarioJobs(both, both.solvers);
  ASSERT_EQ(before.size(), 2u);
  ASSERT_EQ(jobs.size(), 8u);  // 2 seeds x 2 engines x 2 modes
  int torque = 0;
  for (const Job& j : jobs) {
    const bool tq = labelMode(j.solver) == "torque";
    torque += tq;
    EXPECT_EQ(j.config_text.find("mode = 'torque'") != std::string::npos, tq) << j.config_text;
    EXPECT_EQ(j.id.find("+torque") != std::string::npos, tq) << j.id;
    const auto solver = std::find(j.args.begin(), j.args.end(), "--solver");
    ASSERT_NE(solver, j.args.end());
    EXPECT_EQ(*(solver + 1), "active-set");
    if (!tq && splitEngineLabel(j.solver).second == "simbody") {
      EXPECT_TRUE(std::any_of(before.begin(), before.end(), [&](const Job& b) { return b.id == j.id; })) << j.id;
    }
  }
  EXPECT_EQ(torque, 4);
  EXPECT_EQ(splitEngineLabel("ipopt@mujoco+torque"), std::make_pair(std::string("ipopt"), std::string("mujoco")));
  EXPECT_EQ(labelMode("ipopt@mujoco+torque"), "torque");
  EXPECT_EQ(labelMode("ipopt"), "velocity");
  EXPECT_EQ(loadError(writeCampaign(d, head + "whole_body_modes = [\"force\"]\n" + scenarios)).key(), "campaign.whole_body_modes");
  EXPECT_EQ(loadError(writeCampaign(d, head + "whole_body_modes = [\"torque\", \"torque\"]\n" + scenarios)).key(),
            "campaign.whole_body_modes");
  EXPECT_EQ(loadError(writeCampaign(d, head + "whole_body_modes = []\n" + scenarios)).key(), "campaign.whole_body_modes");
}

TEST(PushBisection, DoublesUntilAFallThenBisectsToTheTolerance) {
  for (double threshold : {0.3, 2.0, 5.2, 7.77, 9.99, 12.5, 15.5, 37.0, 90.0, 150.0, 199.0}) {
    std::vector<double> probes;
    const PushBisection b = bisect(threshold, &probes);
    EXPECT_TRUE(b.fellOnce()) << threshold;
    EXPECT_FALSE(b.survivedCeiling()) << threshold;
    EXPECT_TRUE(b.converged()) << threshold;
    EXPECT_LE(b.limit(), threshold) << threshold;
    EXPECT_GT(b.firstFailure(), threshold) << threshold;
    EXPECT_LE(b.firstFailure() - b.limit(), 0.5 + 1e-9) << threshold;
    // The bracket: 8, 16, 32, ... while surviving (never past the ceiling), the first fall ends it.
    ASSERT_FALSE(probes.empty());
    EXPECT_DOUBLE_EQ(probes.front(), 8.0);
    std::size_t k = 1;
    for (; k < probes.size() && probes[k - 1] <= threshold; ++k)
      EXPECT_DOUBLE_EQ(probes[k], std::min(2 * probes[k - 1], 200.0)) << threshold << " probe " << k;
  }
  // A limit far above the old fixed maximum of 16 N s is found, not reported as ">= 16".
  std::vector<double> probes;
  const PushBisection strong = bisect(37.0, &probes);
  EXPECT_EQ(std::vector<double>(probes.begin(), probes.begin() + 4), (std::vector<double>{8, 16, 32, 64}));
  EXPECT_GE(strong.limit(), 36.5);
  EXPECT_EQ(strong.probes(), 4 + 6);  // [32, 64] halved six times to 0.5 N s
  const PushBisection weak = bisect(-1);  // falls at any push: the limit stays 0
  EXPECT_DOUBLE_EQ(weak.limit(), 0);
  EXPECT_TRUE(weak.fellOnce());
  EXPECT_LE(weak.firstFailure(), 0.5 + 1e-9);
}

TEST(PushBisection, SurvivingTheCeilingIsALowerBoundNotALimit) {
  std::vector<double> probes;
  const PushBisection b = bisect(1e6, &probes);
  EXPECT_EQ(probes, (std::vector<double>{8, 16, 32, 64, 128, 200}));  // the last doubling clipped to the ceiling
  EXPECT_TRUE(b.survivedCeiling());
  EXPECT_FALSE(b.fellOnce());
  EXPECT_TRUE(b.done());
  EXPECT_DOUBLE_EQ(b.limit(), 200);
  // Out of probes before the ceiling: neither a limit nor the ceiling (unfinished).
  const PushBisection bounded = bisect(1e6, nullptr, 8, 200, 0.5, 3);
  EXPECT_TRUE(bounded.done());
  EXPECT_FALSE(bounded.converged());
  EXPECT_FALSE(bounded.survivedCeiling());
  EXPECT_DOUBLE_EQ(bounded.limit(), 32);
  // The probe budget bounds the bisection too.
  const PushBisection short_budget = bisect(3.3, nullptr, 8, 200, 0.01, 4);
  EXPECT_EQ(short_budget.probes(), 4);
  EXPECT_FALSE(short_budget.converged());
  EXPECT_LE(short_budget.limit(), 3.3);
}

TEST(PushBisection, ReplayingRecordedOutcomesGivesTheSameProbes) {
  PushBisection a(8, 200, 0.5, 16), b(8, 200, 0.5, 16);
  std::vector<double> seq;
  while (auto imp = a.next()) {
    seq.push_back(*imp);
    a.record(*imp, *imp <= 26.4);
  }
  for (double imp : seq) {
    ASSERT_TRUE(b.next().has_value());
    EXPECT_DOUBLE_EQ(*b.next(), imp);
    b.record(imp, imp <= 26.4);
  }
  EXPECT_TRUE(b.done());
  EXPECT_DOUBLE_EQ(a.limit(), b.limit());
}

// ---- the verdict ----

ScenarioRow row(const std::string& solver, const std::string& scenario, double rate, int runs, int succeeded, int falls,
                long misses = 0, int runs_with_misses = 0, double cycle_p99_us = 100) {
  ScenarioRow r;
  r.solver = solver;
  r.scenario = scenario;
  r.rate_hz = rate;
  r.runs = runs;
  r.succeeded = succeeded;
  r.falls = falls;
  r.deadline_misses = misses;
  r.runs_with_misses = runs_with_misses;
  r.runs_timed = runs;
  r.cycle_p99_us = cycle_p99_us;
  return r;
}

const RateVerdict* at(const std::vector<RateVerdict>& v, double rate) {
  for (const RateVerdict& x : v)
    if (x.rate_hz == rate) return &x;
  return nullptr;
}

std::vector<std::string> candidates(const RateVerdict& v) {
  std::vector<std::string> out;
  for (const auto& c : v.candidates) out.push_back(c.solver);
  return out;
}

std::string reasonsOf(const RateVerdict& v, const std::string& solver) {
  for (const auto& [s, r] : v.rejected)
    if (s == solver) {
      std::string all;
      for (const auto& x : r) all += x + "; ";
      return all;
    }
  return "";
}

// The engine axis's report: a scenario that survives on one engine and not on the other is listed, once,
// with both outcomes; agreements are not.
TEST(CampaignTable, EngineDifferencesListWhatSurvivesOnOneEngineOnly) {
  CampaignTable t;
  t.rows = {row("active-set", "step_up", 100, 2, 2, 0), row("active-set@mujoco", "step_up", 100, 2, 0, 1),
            row("active-set", "nominal", 100, 1, 1, 0), row("active-set@mujoco", "nominal", 100, 1, 1, 0),
            row("ipopt", "slope", 100, 2, 1, 1), row("ipopt@mujoco", "slope", 100, 2, 2, 0)};
  for (ScenarioRow& r : t.rows) r.final_error_max_m = r.falls ? 0.174 : 0.02;
  const std::vector<std::string> d = engineDifferences(t);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0], "100 Hz, active-set, step_up: survives on simbody (2/2), not on mujoco (0/2: 1 fall, final error max 0.174 m)");
  EXPECT_EQ(d[1], "100 Hz, ipopt, slope: survives on mujoco (2/2), not on simbody (1/2: 1 fall, final error max 0.174 m)");
  EXPECT_NE(markdownTable(t).find("Engines disagree"), std::string::npos);
  t.rows.resize(4);
  t.rows.erase(t.rows.begin(), t.rows.begin() + 2);
  EXPECT_TRUE(engineDifferences(t).empty());
  EXPECT_EQ(markdownTable(t).find("Engines disagree"), std::string::npos);
}

TEST(CampaignVerdict, OneFallOrOneDeadlineMissAtARateIsNotACandidateThere) {
  std::vector<ScenarioRow> rows = {
      row("active-set", "nominal", 100, 1, 1, 0), row("active-set", "slope", 100, 2, 2, 0),
      row("ipopt", "nominal", 100, 1, 1, 0),      row("ipopt", "slope", 100, 2, 1, 1),        // one fall
      row("ceres", "nominal", 100, 1, 1, 0),      row("ceres", "slope", 100, 2, 2, 0, 3, 1),  // 3 misses, no fall
      row("active-set", "nominal", 1000, 1, 1, 0), row("active-set", "slope", 1000, 2, 2, 0, 1, 1, 900),
  };
  const auto v = decideVerdict(rows, "measured");
  ASSERT_EQ(v.size(), 2u);
  const RateVerdict* v100 = at(v, 100);
  const RateVerdict* v1000 = at(v, 1000);
  ASSERT_TRUE(v100 && v1000);
  EXPECT_EQ(candidates(*v100), (std::vector<std::string>{"active-set"}));
  EXPECT_NE(reasonsOf(*v100, "ipopt").find("fell on slope (1 of 2 runs)"), std::string::npos) << reasonsOf(*v100, "ipopt");
  EXPECT_NE(reasonsOf(*v100, "ceres").find("3 deadline misses on slope (1 of 2 runs with misses)"), std::string::npos)
      << reasonsOf(*v100, "ceres");
  EXPECT_EQ(reasonsOf(*v100, "ceres").find("fell"), std::string::npos);
  // The same solver at another rate: one miss is enough.
  EXPECT_TRUE(candidates(*v1000).empty());
  EXPECT_NE(reasonsOf(*v1000, "active-set").find("1 deadline misses on slope"), std::string::npos);
  EXPECT_EQ(v100->candidates.front().scenarios, 2);
  EXPECT_DOUBLE_EQ(v100->candidates.front().cycle_p99_us, 100);

  // Ideal timing sees no misses: a cycle p99 over the period still disqualifies; a failed or missing run too.
  rows = {row("ipopt", "nominal", 100, 1, 1, 0, 0, 0, 41000), row("active-set", "nominal", 100, 1, 1, 0)};
  rows[0].runs_timed = rows[1].runs_timed = 0;
  ScenarioRow unfinished = row("nlopt-slsqp", "nominal", 100, 2, 1, 0);
  unfinished.missing = 1;
  rows.push_back(unfinished);
  const auto ideal = decideVerdict(rows, "ideal");
  ASSERT_EQ(ideal.size(), 1u);
  EXPECT_EQ(candidates(ideal[0]), (std::vector<std::string>{"active-set"}));
  EXPECT_NE(reasonsOf(ideal[0], "ipopt").find("cycle p99 41000.0 us over the 10000 us period"), std::string::npos)
      << reasonsOf(ideal[0], "ipopt");
  EXPECT_NE(reasonsOf(ideal[0], "nlopt-slsqp").find("not run"), std::string::npos);
  // The same untimed runs in a time-true campaign: their deadlines are unknown, so no candidate.
  const auto unknown = decideVerdict(rows, "measured");
  EXPECT_TRUE(candidates(unknown[0]).empty());
  EXPECT_NE(reasonsOf(unknown[0], "active-set").find("1 of 1 runs of nominal reported no time-true timing"),
            std::string::npos) << reasonsOf(unknown[0], "active-set");
}

TEST(CampaignVerdict, ATolerancePassesRareMissesAndNotSystematicOnes) {
  // 1 miss in 8000 cycles (a hiccup of the machine) against 400 in 800 (a solver too slow for the rate).
  std::vector<ScenarioRow> rows = {row("active-set", "nominal", 1000, 1, 1, 0, 1, 1),
                                   row("nlopt-slsqp", "nominal", 1000, 1, 1, 0, 400, 1)};
  rows[0].timed_cycles = 8000;
  rows[1].timed_cycles = 800;
  const auto strict = decideVerdict(rows, "profile");
  EXPECT_TRUE(candidates(strict[0]).empty());
  const auto tolerant = decideVerdict(rows, "profile", 0.001);
  EXPECT_EQ(candidates(tolerant[0]), (std::vector<std::string>{"active-set"}));
  EXPECT_NE(reasonsOf(tolerant[0], "nlopt-slsqp").find("over the 0.1 % tolerated"), std::string::npos)
      << reasonsOf(tolerant[0], "nlopt-slsqp");
  EXPECT_EQ(perRate(rows, 0.001)[0].scenarios_survived + perRate(rows, 0.001)[1].scenarios_survived, 1);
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
// that falls when the config's push is above 7.3 N s, and whose timing has 4 deadline misses when the
// config's control period is under 2 ms (ipopt: at every rate) and none otherwise.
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
period=$(sed -n 's/^ *control_period_s *= *//p' "$cfg" | head -1)
misses=$(awk -v p="$period" -v s="$solver" 'BEGIN { print (p < 0.002 || s == "ipopt") ? 4 : 0 }')
echo "warning: a line before the summary"
printf '{"solver": "%s", "fell": %s, "scenario_completed": true, "final_position_error_m": 0.02, "qp_solves": 100, "qp_failures": 1, "qp_solve_time_us": {"p50": 40, "p99": 90, "max": 120}, "cycle_time_us": {"p50": 70, "p99": 150, "max": 200}, "simulated_s": 8, "timing": {"mode": "measured", "deadline_policy": "hold", "cpu_scale": 1.0, "cycles": 800, "deadline_misses": %s, "dropped_references": 0, "computation_ms": {"p50": 0.07, "p99": 0.15, "max": 0.2}, "measurement_to_reference_ms": {"p50": 0.07, "p99": 0.15, "max": 0.2}}, "pushes_applied": %s}\n' "$solver" "$fell" "$misses" "$pushes"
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
         "first_probe_ns = 16.0\nceiling_ns = 64.0\ntolerance_ns = 1.0\nmax_probes = 12\n");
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
    EXPECT_TRUE(p.fell);
    EXPECT_FALSE(p.at_ceiling);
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

TEST(CampaignRunner, RatesGiveOneVerdictEachAndTheVerdictFileRoundTrips) {
  const fs::path d = tempDir("rates_runner");
  const fs::path fake = writeFakeTelewalk(d);
  const auto f = writeCampaign(
      d, "[campaign]\nsolvers = [\"active-set\", \"ipopt\"]\nseeds = [1]\ntimeout_s = 10\nrates_hz = [100, 1000]\n"
         "[scenarios.flat]\nconfig = \"" + kWalkShort + "\"\n"
         "[push_bisection]\nconfig = \"" + kWalkShort + "\"\ndirections = [\"forward\"]\nphases = [\"double\"]\n"
         "first_probe_ns = 1.0\nceiling_ns = 5.0\ntolerance_ns = 0.5\nrate_hz = 1000\n");
  const CampaignSpec spec = CampaignSpec::load(f);
  const ResultStore store(d / "store");
  RunOptions o;
  o.jobs = 2;
  o.executable = fake;
  const CampaignResults res = runLocal(spec, {"active-set", "ipopt"}, store, o);
  EXPECT_EQ(res.scenario_jobs.size(), 4u);
  const CampaignTable t = aggregate(spec, res);
  ASSERT_EQ(t.rows.size(), 4u);
  for (const ScenarioRow& r : t.rows) {
    EXPECT_EQ(r.runs_timed, 1) << r.solver << " " << r.rate_hz;
    EXPECT_EQ(r.deadline_misses, r.rate_hz == 1000 || r.solver == "ipopt" ? 4 : 0) << r.solver << " " << r.rate_hz;
  }
  // active-set: a candidate at 100 Hz, not at 1 kHz (the fake misses deadlines there); ipopt at neither.
  ASSERT_EQ(t.verdict.size(), 2u);
  const RateVerdict* v100 = at(t.verdict, 100);
  const RateVerdict* v1000 = at(t.verdict, 1000);
  ASSERT_TRUE(v100 && v1000);
  EXPECT_EQ(candidates(*v100), (std::vector<std::string>{"active-set"}));
  EXPECT_TRUE(candidates(*v1000).empty());
  EXPECT_NE(reasonsOf(*v1000, "active-set").find("4 deadline misses on flat"), std::string::npos);
  // The bisection at its one rate: every probe survives (the fake falls above 7.3), so the chain
  // doubles 1, 2, 4 and stops at the ceiling 5: reported as not found.
  ASSERT_EQ(t.pushes.size(), 2u);
  for (const PushRow& p : t.pushes) {
    EXPECT_DOUBLE_EQ(p.rate_hz, 1000);
    EXPECT_TRUE(p.at_ceiling);
    EXPECT_FALSE(p.fell);
    EXPECT_EQ(p.probes, 4);
  }
  const std::string md = markdownTable(t);
  EXPECT_NE(md.find(">= 5.0 (ceiling, not found)"), std::string::npos) << md;
  EXPECT_NE(md.find("**100 Hz** (period 10000 us): deploy candidates active-set (cycle p99 150.0 / 10000 (2 %))"),
            std::string::npos) << md;
  EXPECT_NE(md.find("**1000 Hz** (period 1000 us): no deploy candidate"), std::string::npos) << md;
  EXPECT_NE(md.find("| 1000 | active-set | 0/1 | 1/1 | 0 | 4 (1 run) | 150.0 / 1000 (15 %) |"), std::string::npos) << md;
  // What deploy --campaign reads.
  writeFileAtomically(store.dir() / "verdict.json", verdictJson(t, f.string()));
  const auto back = readVerdict(store.dir());
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(candidates(*at(back, 100)), (std::vector<std::string>{"active-set"}));
  EXPECT_EQ(at(back, 100)->timing, "measured");
  EXPECT_EQ(reasonsOf(*at(back, 1000), "ipopt"), reasonsOf(*v1000, "ipopt"));
  EXPECT_THROW(readVerdict(d), std::runtime_error);  // no verdict.json there
  // Resume keeps the rate in the id: nothing runs again.
  EXPECT_EQ(runLocal(spec, {"active-set", "ipopt"}, store, o).jobs_run, 0);
  fs::remove_all(d);
}

}  // namespace
}  // namespace telewalk::runtime::campaign
