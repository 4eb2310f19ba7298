// telewalk deploy: accepts the active-set solver (recording on the fly, or a recorded folder) and
// writes a loadable controller configuration; refuses a starved solver, a too-tight accuracy and an
// impossible period, naming the failed check, and then writes nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "cli_support.hpp"
#include "runtime/campaign.hpp"
#include "runtime/deploy_bundle.hpp"
#include "control/solver_config.hpp"
#include "io/config.hpp"

namespace {

namespace fs = std::filesystem;
using telewalk::testing::runTelewalk;

const std::string kRobot = TELEWALK_SOURCE_DIR "/models/icub/robot.toml";
// The cycle check is paced at the period (10 ms): 300 cycles are 3 s, the shipped 2000 are 20 s (the
// accepted deploy keeps the shipped config).
constexpr const char* kShortCycleCheck = "[timing]\ncycles = 300\n";

fs::path writeConfig(const std::string& name, const std::string& body) {
  const fs::path p = fs::temp_directory_path() / name;
  std::ofstream(p) << "walk_config = \"" TELEWALK_SOURCE_DIR "/config/walk_short.toml\"\n" << body;
  return p;
}

std::string deployArgs(const std::string& solver, const fs::path& out, const fs::path& config, const fs::path& problems) {
  std::string a = "deploy --solver " + solver + " --robot " + kRobot + " --out " + out.string() + " --config " + config.string();
  if (!problems.empty()) a += " --problems " + problems.string();
  return a;
}

// One test (one process): the recording walks take ~10 s each.
TEST(Deploy, AcceptsActiveSetAndRefusesStarvedSettings) {
  const fs::path tmp = fs::temp_directory_path() / ("telewalk_deploy_test_" + std::to_string(::getpid()) + "");
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const fs::path recorded = tmp / "qps";
  auto r = runTelewalk("walk --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --record-qp " + recorded.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;

  {
    SCOPED_TRACE("accepts active-set with the shipped config (recorded folder)");
    const fs::path out = tmp / "accepted";
    r = runTelewalk(deployArgs("active-set", out, TELEWALK_SOURCE_DIR "/config/deploy.toml", recorded));
    EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
    EXPECT_NE(r.out.find("ACCEPTED active-set"), std::string::npos) << r.out;
    ASSERT_TRUE(fs::exists(out / "controller.toml"));
    EXPECT_TRUE(fs::exists(out / "deploy_report.md"));
    const auto cfg = telewalk::io::ConfigFile::load(out / "controller.toml");
    const auto solver = telewalk::control::makeSolverFromConfig(cfg.root().table("solver"));
    EXPECT_EQ(solver->name(), "active-set");
    EXPECT_EQ(cfg.root().table("walking").getDouble("control_period_s"), 0.01);
    // A bundle: relative robot path, the writer's version, CPU and checks.
    EXPECT_EQ(fs::path(cfg.root().table("robot").getString("description")).is_relative(), true);
    EXPECT_EQ(cfg.root().table("deploy").getString("telewalk_version"), telewalk::runtime::telewalkVersion());
    EXPECT_EQ(cfg.root().table("deploy").getStringArray("checks").size(), 2u);
    EXPECT_FALSE(cfg.root().optionalTable("scenario"));
  }
  {
    SCOPED_TRACE("walk accepts the bundle; an incompatible one is a clear error");
    const fs::path bundle = tmp / "accepted" / "controller.toml";
    r = runTelewalk("walk --config " + bundle.string() + " --json");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("\"scenario_completed\":true"), std::string::npos) << r.out;
    const std::string text = telewalk::testing::readAll(bundle);
    auto variant = [&](const std::string& from, const std::string& to) {
      std::string t = text;
      const auto at = t.find(from);
      EXPECT_NE(at, std::string::npos) << from;
      if (at != std::string::npos) t.replace(at, from.size(), to);
      const fs::path p = tmp / "accepted" / "variant.toml";
      std::ofstream(p) << t;
      return runTelewalk("walk --config " + p.string());
    };
    r = variant("telewalk_version = '" + telewalk::runtime::telewalkVersion() + "'", "telewalk_version = '0.1.0'");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("deploy.telewalk_version"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("written by telewalk 0.1.0"), std::string::npos) << r.err;
    r = variant("format = 3", "format = 2");  // format 2 pointed back into the checkout for its robot
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("bundle format 2"), std::string::npos) << r.err;
    // The text summary says that a bundle runs, checked by whom and when (issue 28).
    r = runTelewalk("walk --config " + bundle.string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("deploy bundle        " + bundle.string() + ": solver active-set, checked by telewalk " +
                         telewalk::runtime::telewalkVersion()), std::string::npos) << r.out;
    // Checked on another CPU: it walks, and the run says its timing was not checked here (issue 29).
    const std::string cpu = telewalk::runtime::cpuModel();
    ASSERT_NE(text.find(cpu), std::string::npos) << "the bundle names this machine's CPU";
    r = variant("'" + cpu + "'", "'Another CPU 9000'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE((r.err + r.out).find("the deploy checks ran on \"Another CPU 9000\""), std::string::npos) << r.err << r.out;
    EXPECT_NE((r.err + r.out).find("re-run `telewalk deploy`"), std::string::npos) << r.err << r.out;
  }
  {
    SCOPED_TRACE("accepts active-set, recording the short walk on the fly, and keeps its settings");
    const fs::path out = tmp / "on_the_fly";
    const fs::path config = writeConfig("telewalk_deploy_settings.toml",
                                        std::string("[solver.active-set]\nmax_iterations = 300\n") + kShortCycleCheck);
    r = runTelewalk(deployArgs("active-set", out, config, {}) + " --json");
    EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
    EXPECT_TRUE(telewalk::testing::isJsonObject(r.out)) << r.out;
    EXPECT_NE(r.out.find("\"accepted\":true"), std::string::npos) << r.out;
    const auto cfg = telewalk::io::ConfigFile::load(out / "controller.toml");
    EXPECT_EQ(cfg.root().table("solver").table("active-set").getInt("max_iterations"), 300);
    // The recording made for the deploy is removed: the report does not send the reader to it (issue 28).
    const std::string report = telewalk::testing::readAll(out / "deploy_report.md");
    EXPECT_EQ(report.find("telewalk_deploy_qps_"), std::string::npos) << report;
    EXPECT_NE(report.find("recorded from the walk of"), std::string::npos) << report;
    fs::remove(config);
  }
  {
    SCOPED_TRACE("refuses a starved solver (1 ns time limit)");
    const fs::path out = tmp / "starved";
    const fs::path config = writeConfig("telewalk_deploy_starved.toml",
                                        std::string("[solver.active-set]\ntime_limit_s = 1e-9\n") + kShortCycleCheck);
    r = runTelewalk(deployArgs("active-set", out, config, recorded));
    EXPECT_EQ(r.exit_code, 1) << r.err << r.out;
    EXPECT_NE(r.err.find("REFUSED"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("solve check failed"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("time-limit"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out / "controller.toml"));
    fs::remove(config);
  }
  {
    SCOPED_TRACE("refuses an accuracy the solver does not reach, saying by how much");
    const fs::path out = tmp / "accuracy";
    const fs::path config = writeConfig("telewalk_deploy_accuracy.toml",
                                        std::string("[accuracy]\ndual_residual = 1e-30\n") + kShortCycleCheck);
    r = runTelewalk(deployArgs("active-set", out, config, recorded));
    EXPECT_EQ(r.exit_code, 1) << r.err << r.out;
    EXPECT_NE(r.err.find("worst dual residual"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("by a factor"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out / "controller.toml"));
    fs::remove(config);
  }
  {
    SCOPED_TRACE("refuses a 1 us period target");
    const fs::path out = tmp / "period";
    const fs::path config = writeConfig("telewalk_deploy_period.toml", "[timing]\nperiod_s = 1e-6\ncycles = 300\n");
    r = runTelewalk(deployArgs("active-set", out, config, recorded));
    EXPECT_EQ(r.exit_code, 1) << r.err << r.out;
    EXPECT_NE(r.err.find("cycle check failed: p99 cycle"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("solve check failed"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
    fs::remove(config);
  }
  {
    SCOPED_TRACE("--campaign: refuses a solver the campaign did not list at the deploy's rate, else writes its figures");
    namespace cp = telewalk::runtime::campaign;
    const fs::path campaign = tmp / "campaign";
    fs::create_directories(campaign);
    cp::CampaignTable t;
    t.timing = "measured";
    cp::RateVerdict v100, v1000;
    v100.rate_hz = 100;
    v100.timing = "measured";
    v100.candidates.push_back({"active-set", 9, 151.6, 0});
    v100.rejected.push_back({"ipopt", {"fell on step_up (1 of 2 runs)", "841 deadline misses on nominal (1 of 1 runs with misses)"}});
    v1000.rate_hz = 1000;
    v1000.timing = "measured";
    v1000.rejected.push_back({"active-set", {"3 deadline misses on nominal (1 of 1 runs with misses)"}});
    t.verdict = {v100, v1000};
    cp::writeFileAtomically(campaign / "verdict.json", cp::verdictJson(t, "campaign.toml"));
    const std::string with_campaign = " --campaign " + campaign.string();
    // Refused before any check (exit 2, nothing written): ipopt fell at 100 Hz.
    r = runTelewalk(deployArgs("ipopt", tmp / "c_ipopt", TELEWALK_SOURCE_DIR "/config/deploy.toml", recorded) + with_campaign);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("not a deploy candidate of the campaign"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("fell on step_up (1 of 2 runs)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("candidates there: active-set"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(tmp / "c_ipopt"));
    // active-set at 1 kHz (the deploy config's period): it missed deadlines there.
    const fs::path khz = writeConfig("telewalk_deploy_1khz.toml", "[timing]\nperiod_s = 0.001\ncycles = 300\n");
    r = runTelewalk(deployArgs("active-set", tmp / "c_1khz", khz, recorded) + with_campaign);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("at 1000 Hz: 3 deadline misses on nominal"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("candidates there: none"), std::string::npos) << r.err;
    // A rate the campaign did not run, and a folder without a verdict.
    const fs::path odd = writeConfig("telewalk_deploy_250hz.toml", "[timing]\nperiod_s = 0.004\ncycles = 300\n");
    r = runTelewalk(deployArgs("active-set", tmp / "c_250", odd, recorded) + with_campaign);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("did not run the deploy's rate, 250 Hz"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("it ran 100 Hz, 1000 Hz"), std::string::npos) << r.err;
    r = runTelewalk(deployArgs("active-set", tmp / "c_none", TELEWALK_SOURCE_DIR "/config/deploy.toml", recorded) +
                    " --campaign " + tmp.string());
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("no campaign verdict here"), std::string::npos) << r.err;
    // A candidate: the checks run, and the campaign's figures are in the bundle, which still loads.
    const fs::path out = tmp / "c_ok";
    r = runTelewalk(deployArgs("active-set", out, TELEWALK_SOURCE_DIR "/config/deploy.toml", recorded) + with_campaign);
    EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
    ASSERT_TRUE(fs::exists(out / "controller.toml"));
    const auto cfg = telewalk::io::ConfigFile::load(out / "controller.toml");
    const auto info = telewalk::runtime::readDeployInfo(cfg.root());
    ASSERT_TRUE(info && info->campaign);
    EXPECT_EQ(info->campaign->dir, fs::absolute(campaign).lexically_normal().string());
    EXPECT_DOUBLE_EQ(info->campaign->rate_hz, 100);
    EXPECT_EQ(info->campaign->scenarios_survived, 9);
    EXPECT_DOUBLE_EQ(info->campaign->cycle_p99_us, 151.6);
    EXPECT_EQ(info->campaign->deadline_misses, 0);
    EXPECT_EQ(info->campaign->timing, "measured");
    fs::remove(khz);
    fs::remove(odd);
  }
  {
    SCOPED_TRACE("bad input: unknown solver, unknown key");
    r = runTelewalk(deployArgs("no-such-solver", tmp / "bad", TELEWALK_SOURCE_DIR "/config/deploy.toml", recorded));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("no-such-solver"), std::string::npos) << r.err;
    const fs::path config = writeConfig("telewalk_deploy_badkey.toml", "[timing]\nperiod = 0.01\n");
    r = runTelewalk(deployArgs("active-set", tmp / "bad", config, recorded));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("period"), std::string::npos) << r.err;
    fs::remove(config);
  }
  fs::remove_all(tmp);
}

}  // namespace
