#include "runtime/deploy_bundle.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "io/config.hpp"

namespace telewalk::runtime {

namespace fs = std::filesystem;

std::string telewalkVersion() { return TELEWALK_VERSION; }

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos && colon + 1 < line.size()) {
        const auto start = line.find_first_not_of(' ', colon + 1);
        if (start != std::string::npos) return line.substr(start);
      }
    }
  }
  return "unknown";
}

namespace {
std::string majorMinor(const std::string& v) {
  const auto a = v.find('.');
  if (a == std::string::npos) return v;
  const auto b = v.find('.', a + 1);
  return v.substr(0, b);
}
}  // namespace

std::optional<DeployInfo> readDeployInfo(const io::ConfigTable& root, std::vector<std::string>* warnings) {
  const auto t = root.optionalTable("deploy");
  if (!t) return std::nullopt;
  t->rejectUnknownKeys({"format", "telewalk_version", "solver", "solver_library", "cpu", "written_utc", "period_s", "checks",
                        "campaign_dir", "campaign_rate_hz", "campaign_timing", "campaign_scenarios_survived",
                        "campaign_cycle_p99_us", "campaign_deadline_misses"});
  DeployInfo d;
  d.format = static_cast<int>(t->getInt("format", 0, {1, 1000}));
  if (d.format != kBundleFormat)
    t->fail("format", fmt::format("deploy bundle format {}; this telewalk ({}) reads format {} (re-run `telewalk deploy`)",
                                  d.format, telewalkVersion(), kBundleFormat));
  d.telewalk_version = t->getString("telewalk_version");
  if (majorMinor(d.telewalk_version) != majorMinor(telewalkVersion()))
    t->fail("telewalk_version", fmt::format("the bundle was written by telewalk {}; this is telewalk {}, which accepts "
                                            "bundles of {}.x only (re-run `telewalk deploy` with this version)",
                                            d.telewalk_version, telewalkVersion(), majorMinor(telewalkVersion())));
  d.solver = t->getString("solver");
  d.solver_library = t->getString("solver_library", "");
  d.cpu = t->getString("cpu", "");
  d.written_utc = t->getString("written_utc", "");
  d.period_s = t->getDouble("period_s", 0.0, io::Range{1e-4, 0.1});
  d.checks = t->getStringArray("checks");
  if (const auto solver_t = root.optionalTable("solver")) {
    const std::string name = solver_t->getString("name", "");
    if (name != d.solver)
      solver_t->fail("name", fmt::format("'{}' differs from [deploy] solver = '{}', the solver the checks ran: a bundle "
                                         "walks only as checked (re-run `telewalk deploy --solver {}`)",
                                         name, d.solver, name));
  }  // Each check the deploy makes, run on the bundle's solver: "solve check (NAME): ...".
  for (const std::string kind : {"solve check", "cycle check"}) {
    const auto it = std::find_if(d.checks.begin(), d.checks.end(),
                                 [&](const std::string& c) { return c.rfind(kind + " (", 0) == 0; });
    if (it == d.checks.end())
      t->fail("checks", fmt::format("no {} in the bundle ({} listed): a bundle walks only as checked (re-run "
                                    "`telewalk deploy`)", kind, d.checks.size()));
    const std::size_t open = kind.size() + 2, close = it->find(')', open);
    const std::string ran = close == std::string::npos ? std::string() : it->substr(open, close - open);
    if (ran != d.solver)
      t->fail("checks", fmt::format("the {} ran solver '{}', not [deploy] solver = '{}': that solver was never "
                                    "checked (re-run `telewalk deploy --solver {}`)", kind, ran, d.solver, d.solver));
  }

  // The campaign's figures come as a set: all of them (deploy --campaign) or none.
  if (t->has("campaign_dir")) {
    DeployInfo::Campaign c;
    c.dir = t->getString("campaign_dir");
    c.rate_hz = t->getDouble("campaign_rate_hz", 0.0, io::Range{10, 10000});
    c.timing = t->getChoice("campaign_timing", {"ideal", "measured", "profile"});
    c.scenarios_survived = static_cast<int>(t->getInt("campaign_scenarios_survived", 0, io::Range{0, 1e6}));
    c.cycle_p99_us = t->getDouble("campaign_cycle_p99_us", 0.0, io::Range::nonNegative());
    c.deadline_misses = static_cast<long>(t->getInt("campaign_deadline_misses", 0, io::Range{0, 9e15}));
    d.campaign = c;
  } else {
    for (const char* k : {"campaign_rate_hz", "campaign_timing", "campaign_scenarios_survived", "campaign_cycle_p99_us",
                          "campaign_deadline_misses"})
      if (t->has(k)) t->fail(k, "a campaign figure without campaign_dir (re-run `telewalk deploy --campaign DIR`)");
  }
  if (warnings && !d.cpu.empty() && d.cpu != cpuModel())
    warnings->push_back(fmt::format("the deploy checks ran on \"{}\"; this machine is \"{}\": re-run `telewalk deploy` "
                                    "here before trusting the timing", d.cpu, cpuModel()));
  return d;
}

void requireRunAsChecked(const DeployInfo& info, const io::ConfigTable& root, const std::string& solver_override,
                         double period_s) {
  if (!solver_override.empty() && solver_override != info.solver)
    throw io::ConfigError("", 0, 0, "--solver",
                          fmt::format("{}: the deploy bundle was checked with solver '{}' only; '{}' was never checked "
                                      "(re-run `telewalk deploy --solver {}`)",
                                      root.fileName(), info.solver, solver_override, solver_override));
  if (std::abs(period_s - info.period_s) > 1e-12)
    root.table("deploy").fail("period_s", fmt::format("the checks ran at a control period of {} s; this config runs at "
                                                      "walking.control_period_s = {} s, which was never checked",
                                                      info.period_s, period_s));
}

fs::path writeDeployBundle(const fs::path& dir, const BundleContents& c) {
  toml::table tbl;
  try {
    tbl = toml::parse_file(c.walk_config.string());
  } catch (const toml::parse_error& e) {
    throw std::runtime_error(fmt::format("{}: {}", c.walk_config.string(), e.description()));
  }
  tbl.erase("scenario");  // a bundle configures the controller; the scenario is the user's
  tbl.erase("deploy");
  // The bundle runs at the period the cycle check ran at (deploy.toml's [timing] period_s).
  if (!tbl["walking"].is_table()) tbl.insert_or_assign("walking", toml::table{});
  tbl["walking"].as_table()->insert_or_assign("control_period_s", c.info.period_s);
  if (auto* sim = tbl["sim"].as_table(); sim && sim->contains("period_s")) sim->insert_or_assign("period_s", c.info.period_s);
  std::error_code ec;
  fs::create_directories(dir, ec);
  const fs::path abs_dir = fs::absolute(dir).lexically_normal();
  const fs::path abs_robot = fs::absolute(c.robot).lexically_normal();
  toml::table robot;
  robot.insert("description", abs_robot.lexically_relative(abs_dir).string());
  tbl.insert_or_assign("robot", std::move(robot));
  toml::table solver;
  solver.insert("name", c.solver);
  toml::table settings;
  for (const auto& [k, v] : c.settings) {
    std::visit([&](const auto& x) { settings.insert(k, x); }, v);
  }
  solver.insert(c.solver, std::move(settings));
  tbl.insert_or_assign("solver", std::move(solver));
  toml::table deploy;
  deploy.insert("format", c.info.format);
  deploy.insert("telewalk_version", c.info.telewalk_version);
  deploy.insert("solver", c.info.solver);
  deploy.insert("solver_library", c.info.solver_library);
  deploy.insert("cpu", c.info.cpu);
  deploy.insert("written_utc", c.info.written_utc);
  deploy.insert("period_s", c.info.period_s);
  toml::array checks;
  for (const auto& s : c.info.checks) checks.push_back(s);
  deploy.insert("checks", std::move(checks));
  if (const auto& cp = c.info.campaign) {
    deploy.insert("campaign_dir", cp->dir);
    deploy.insert("campaign_rate_hz", cp->rate_hz);
    deploy.insert("campaign_timing", cp->timing);
    deploy.insert("campaign_scenarios_survived", cp->scenarios_survived);
    deploy.insert("campaign_cycle_p99_us", cp->cycle_p99_us);
    deploy.insert("campaign_deadline_misses", static_cast<std::int64_t>(cp->deadline_misses));
  }
  tbl.insert_or_assign("deploy", std::move(deploy));

  const fs::path out = dir / "controller.toml";
  std::ofstream o(out);
  o << "# Deploy bundle written by `telewalk deploy` (telewalk " << c.info.telewalk_version
    << ") after its checks passed on this machine.\n# Use: telewalk walk|robot --config " << out.string()
    << " (relative paths: this folder can be moved with its robot).\n\n"
    << tbl << "\n";
  if (!o) throw std::runtime_error(fmt::format("cannot write {}", out.string()));
  return out;
}

}  // namespace telewalk::runtime
