// Issue 15: `telewalk campaign` end to end with real (shortened) walks: bad input is exit 2 with the
// campaign file's line and key; a job that times out is reported as failed (exit 1, JSON failed_jobs);
// a campaign stopped with Ctrl-C (SIGINT) keeps its finished jobs and a second run continues without
// rerunning them, and its report has the table and non-empty PNG plots.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <thread>

#include "cli_support.hpp"

extern char** environ;

namespace telewalk::testing {
namespace {

namespace fs = std::filesystem;

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("telewalk_campaign_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Two scenarios of a shortened short walk (0.2 m): ~5 s of simulation each.
std::string tinyCampaign(const std::string& extra = "") {
  const std::string walk = TELEWALK_SOURCE_DIR "/config/walk_short.toml";
  const std::string shorter = "sequence = [\"walk 0.2\", \"stop\"]\nstand_s = 0.5\nsettle_s = 0.5\n";
  return "[campaign]\nsolvers = [\"active-set\"]\nseeds = [1, 2]\ntimeout_s = 300\n" + extra +
         "[scenarios.nominal]\nconfig = \"" + walk + "\"\nseeded = false\n[scenarios.nominal.plant]\nprofile = \"ideal\"\n"
         "[scenarios.nominal.scenario]\n" + shorter +
         "[scenarios.slope]\nconfig = \"" + walk + "\"\n[scenarios.slope.plant.terrain]\nslope_deg = 3.0\n"
         "[scenarios.slope.scenario]\n" + shorter;
}

int countResults(const fs::path& jobs) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(jobs, ec))
    if (e.path().extension() == ".json") ++n;
  return n;
}

TEST(CampaignCli, BadCampaignFileIsExit2WithLineAndKey) {
  const fs::path d = tempDir("bad");
  std::ofstream(d / "c.toml") << tinyCampaign() << "[scenarios.slope.plant.imu]\nrate_hz = -5.0\n";
  const CliResult r = runTelewalk("campaign --config " + (d / "c.toml").string() + " --dir " + (d / "store").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((d / "c.toml").string() + ":23"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("scenarios.slope.plant.imu.rate_hz"), std::string::npos) << r.err;
  const CliResult s = runTelewalk("campaign --config " + (d / "c.toml").string() + " --solvers active-set,osqp");
  EXPECT_EQ(s.exit_code, 2);
  std::ofstream(d / "ok.toml") << tinyCampaign();
  const CliResult rates = runTelewalk("campaign --config " + (d / "ok.toml").string() + " --rates 100,5 --dir " +
                                      (d / "store").string());
  EXPECT_EQ(rates.exit_code, 2) << rates.err;
  EXPECT_NE(rates.err.find("--rates: expected distinct rates in [10, 10000] Hz, got '5'"), std::string::npos) << rates.err;
  fs::remove_all(d);
}

// Issue 23: names that go into file names are [A-Za-z0-9_-]+ ([scenarios."../../escaped"] wrote outside
// --dir, an empty name hidden files), and nothing is listed twice (the same job twice into the same
// files); an option that names nothing is an error, not the file's list.
TEST(CampaignCli, NamesThatWouldEscapeOrRepeatAreExit2AtTheirLine) {
  const fs::path d = tempDir("names");
  const std::string walk = TELEWALK_SOURCE_DIR "/config/walk_short.toml";
  auto expectRefused = [&](const std::string& campaign, const std::string& args, const std::vector<std::string>& parts) {
    std::ofstream(d / "c.toml") << campaign;
    const CliResult r = runTelewalk("campaign --config " + (d / "c.toml").string() + " --dir " + (d / "store").string() +
                                    " " + args);
    EXPECT_EQ(r.exit_code, 2) << campaign << args << "\n" << r.err;
    for (const auto& p : parts) EXPECT_NE(r.err.find(p), std::string::npos) << p << "\n" << r.err;
  };
  const std::string base = "[campaign]\nsolvers = [\"active-set\"]\nseeds = [1]\n";
  for (const std::string name : {"\"../../escaped\"", "\"\"", "\".hidden\"", "\"a b\"", "\"x/y\""})
    expectRefused(base + "[scenarios.ok]\nconfig = \"" + walk + "\"\n[scenarios." + name + "]\nconfig = \"" + walk + "\"\n",
                  "", {(d / "c.toml").string() + ":6", "expected letters, digits, '_' and '-' only"});
  EXPECT_FALSE(fs::exists(d.parent_path() / "escaped"));
  const std::string one = "[scenarios.ok]\nconfig = \"" + walk + "\"\n";
  expectRefused("[campaign]\nsolvers = [\"active-set\", \"active-set\"]\nseeds = [1]\n" + one, "",
                {(d / "c.toml").string() + ":2", "campaign.solvers", "listed twice"});
  expectRefused("[campaign]\nsolvers = [\"active-set\"]\nseeds = [1, 1]\n" + one, "",
                {(d / "c.toml").string() + ":3", "campaign.seeds", "seed 1 listed twice"});
  expectRefused(base + one, "--seeds 1,1", {"--seeds", "distinct"});
  expectRefused(base + one, "--solvers active-set,active-set", {"--solvers", "listed twice"});
  expectRefused(base + one, "--scenarios ok,ok", {"--scenarios", "listed twice"});
  expectRefused(base + one, "--seeds ''", {"--seeds", "got none"});
  expectRefused(base + one, "--solvers ,", {"--solvers", "got none"});
  EXPECT_FALSE(fs::exists(d / "store" / "jobs")) << "a job ran";
  fs::remove_all(d);
}

TEST(CampaignCli, ATimedOutJobIsReportedAsFailed) {
  const fs::path d = tempDir("timeout");
  std::ofstream(d / "c.toml") << tinyCampaign();
  const CliResult r = runTelewalk("campaign --config " + (d / "c.toml").string() + " --scenarios nominal --timeout 1 --json --dir " +
                                  (d / "store").string());
  EXPECT_EQ(r.exit_code, 1) << r.err;  // a failed job fails the campaign, after the table
  EXPECT_TRUE(isJsonObject(r.out)) << r.out;
  EXPECT_NE(r.out.find("\"failed_jobs\":[{\"id\":\"nominal.active-set.100hz-"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("timeout after 1 s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"failed_jobs\":1"), std::string::npos) << r.out;
  fs::remove_all(d);
}

TEST(CampaignCli, InterruptedCampaignResumesWithoutRerunningAndReports) {
  const fs::path d = tempDir("resume");
  std::ofstream(d / "c.toml") << tinyCampaign();
  const fs::path store = d / "store";
  // The first run, one job at a time, stopped with SIGINT once a job has finished.
  const std::string exe = TELEWALK_BINARY_DIR "/bin/telewalk";
  std::vector<std::string> args = {exe, "campaign", "--config", (d / "c.toml").string(), "--dir", store.string(), "--jobs", "1"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, (d / "first.out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, (d / "first.err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  const auto t0 = std::chrono::steady_clock::now();
  while (countResults(store / "jobs") < 1 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_GE(countResults(store / "jobs"), 1) << readAll(d / "first.err");
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130) << readAll(d / "first.err");
  EXPECT_NE(readAll(d / "first.err").find("run the same command again to continue"), std::string::npos);
  const int kept = countResults(store / "jobs");
  ASSERT_GE(kept, 1);
  ASSERT_LT(kept, 3) << "the interrupt came too late to test resuming";
  std::map<std::string, std::string> before;
  for (const auto& e : fs::directory_iterator(store / "jobs"))
    if (e.path().extension() == ".json") before[e.path().string()] = readAll(e.path());
  // No walk of the interrupted run is left behind (the children are killed with their group).
  EXPECT_NE(std::system("pgrep -f 'telewalk_campaign_cli_resu[m]e_.*jobs/' > /dev/null"), 0);

  const fs::path report = d / "report";
  const CliResult r = runTelewalk("campaign --config " + (d / "c.toml").string() + " --dir " + store.string() +
                                  " --jobs 2 --json --report " + report.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(isJsonObject(r.out)) << r.out;
  EXPECT_NE(r.out.find("\"jobs_total\":3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"jobs_reused\":" + std::to_string(kept)), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"jobs_run\":" + std::to_string(3 - kept)), std::string::npos) << r.out;
  for (const auto& [path, text] : before) EXPECT_EQ(readAll(path), text) << "rerun: " << path;
  EXPECT_EQ(countResults(store / "jobs"), 3);
  // The verdict for deploy --campaign: one rate (the default 100 Hz), active-set's fate stated either way.
  const std::string verdict = readAll(store / "verdict.json");
  EXPECT_TRUE(isJsonObject(verdict)) << verdict;
  EXPECT_NE(verdict.find("\"verdict\":[{\"rate_hz\":100,"), std::string::npos) << verdict;
  EXPECT_NE(verdict.find("\"solver\":\"active-set\""), std::string::npos) << verdict;
  EXPECT_NE(r.out.find("\"verdict\":[{\"rate_hz\":100,"), std::string::npos) << r.out;
  // The walks succeed on both scenarios (the short walk survives a 3 deg slope: runtime_disturbance_test).
  EXPECT_NE(r.out.find("\"scenario\":\"nominal\",\"kind\":\"walk\",\"runs\":1,\"succeeded\":1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"scenario\":\"slope\",\"kind\":\"walk\",\"runs\":2,\"succeeded\":2"), std::string::npos) << r.out;
  const std::string md = readAll(report / "report.md");
  EXPECT_NE(md.find("| active-set | slope | 2/2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("CPU: "), std::string::npos);
  EXPECT_NE(md.find("active-set = telewalk active-set"), std::string::npos) << md;
  EXPECT_NE(md.find("Command: `telewalk campaign --config"), std::string::npos);
  for (const char* png : {"success.png", "qp_time.png"}) {
    ASSERT_TRUE(fs::exists(report / png)) << png << "\n" << readAll(report / "plot.log");
    EXPECT_GT(fs::file_size(report / png), 5000u) << png;
  }
  fs::remove_all(d);
}

}  // namespace
}  // namespace telewalk::testing
