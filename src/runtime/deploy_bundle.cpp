#include "runtime/deploy_bundle.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <toml++/toml.h>

#include "io/config.hpp"
#include "io/sha256.hpp"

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
                        "files", "files_sha256", "campaign_dir", "campaign_rate_hz", "campaign_timing",
                        "campaign_scenarios_survived", "campaign_cycle_p99_us", "campaign_deadline_misses"});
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
  d.bundle = root.fileName();
  // The robot travels with the bundle: each file as it was deployed, or the bundle is refused.
  d.files = t->getStringArray("files");
  d.files_sha256 = t->getStringArray("files_sha256");
  if (d.files_sha256.size() != d.files.size())
    t->fail("files_sha256", fmt::format("{} digests for {} files (one SHA-256 per file of `files`)", d.files_sha256.size(),
                                        d.files.size()));
  const fs::path dir = fs::path(root.fileName()).parent_path();
  for (std::size_t k = 0; k < d.files.size(); ++k) {
    const fs::path rel = fs::path(d.files[k]).lexically_normal();
    if (rel.empty() || rel.is_absolute() || *rel.begin() == "..")
      t->fail("files", fmt::format("'{}' is not a path inside the bundle's folder", d.files[k]));
    const fs::path file = dir / rel;
    std::string now;
    try {
      now = io::sha256HexOfFile(file);
    } catch (const std::exception&) {
      t->fail("files", fmt::format("{}: missing or unreadable: the bundle carries its robot (copy the whole folder {}, "
                                   "or re-run `telewalk deploy`)", file.string(), dir.empty() ? "." : dir.string()));
    }
    if (now != d.files_sha256[k])
      t->fail("files_sha256", fmt::format("{} was edited after the deploy: SHA-256 {} now, {} when deployed; a bundle "
                                          "walks only as checked (restore the file or re-run `telewalk deploy`)",
                                          file.string(), now, d.files_sha256[k]));
  }
  if (const auto robot_t = root.optionalTable("robot")) {
    const fs::path description = robot_t->getPath("description");
    const bool carried = std::any_of(d.files.begin(), d.files.end(), [&](const std::string& f) {
      return fs::absolute(dir / fs::path(f)).lexically_normal() == fs::absolute(description).lexically_normal();
    });
    if (!carried)
      robot_t->fail("description", fmt::format("'{}' is not one of the bundle's files ([deploy] files): a bundle walks "
                                               "its own robot, as checked", description.string()));
  }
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

std::string describeBundle(const DeployInfo& info) {
  return fmt::format("{}: solver {}, checked by telewalk {} on {} at {}", info.bundle.string(), info.solver,
                     info.telewalk_version, info.cpu.empty() ? "an unnamed CPU" : info.cpu,
                     info.written_utc.empty() ? "an unrecorded time" : info.written_utc);
}

namespace {

std::string shortestFloat(double v) {
  std::string s = fmt::format("{}", v);  // the shortest text that reads back as v
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // still a TOML float ("inf"/"nan" have an 'n')
  return s;
}

}  // namespace

std::string withShortestFloats(const std::string& in) {
  std::string out;
  out.reserve(in.size());
  std::size_t i = 0;
  while (i < in.size()) {
    const char c = in[i];
    if (c == '"' || c == '\'') {  // a string, copied as it is (basic strings have escapes; """ and ''' span lines)
      const std::string fence = in.compare(i, 3, std::string(3, c)) == 0 ? std::string(3, c) : std::string(1, c);
      std::size_t j = i + fence.size();
      while (j < in.size() && in.compare(j, fence.size(), fence) != 0) j += (c == '"' && in[j] == '\\') ? 2 : 1;
      j = std::min(in.size(), j + fence.size());
      out.append(in, i, j - i);
      i = j;
      continue;
    }
    if (c == '#') {  // a comment, to the end of its line
      const std::size_t j = std::min(in.size(), in.find('\n', i));
      out.append(in, i, j - i);
      i = j;
      continue;
    }
    const bool starts_value = i == 0 || std::strchr(" \t[,={\n", in[i - 1]) != nullptr;
    const bool digit = std::isdigit(static_cast<unsigned char>(c)) != 0;
    const bool signed_digit = (c == '-' || c == '+') && i + 1 < in.size() && std::isdigit(static_cast<unsigned char>(in[i + 1]));
    if (starts_value && (digit || signed_digit)) {
      std::size_t j = i + 1;
      while (j < in.size() && (std::isalnum(static_cast<unsigned char>(in[j])) || std::strchr("._+-:", in[j]) != nullptr)) ++j;
      const std::string token = in.substr(i, j - i);
      const bool radix = token.size() > 1 && token[0] == '0' && std::strchr("xob", token[1]) != nullptr;
      const bool looks_float = token.find_first_of(".eE") != std::string::npos && token.find(':') == std::string::npos;
      char* end = nullptr;
      const double v = looks_float && !radix ? std::strtod(token.c_str(), &end) : 0.0;
      out += looks_float && !radix && end == token.c_str() + token.size() ? shortestFloat(v) : token;
      i = j;
      continue;
    }
    out += c;
    ++i;
  }
  return out;
}

namespace {

// The robot's files into DIR/robot/: the TOML, its URDF and the URDF's meshes, each path relative to DIR.
std::vector<std::string> copyRobot(const fs::path& dir, const fs::path& robot_toml, std::vector<std::string>* notes) {
  const fs::path robot_dir = dir / "robot";
  fs::create_directories(robot_dir);
  auto copy = [](const fs::path& from, const fs::path& to) {
    std::error_code ec;
    fs::create_directories(to.parent_path(), ec);
    fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
    if (ec) throw std::runtime_error(fmt::format("cannot copy {} to {}: {}", from.string(), to.string(), ec.message()));
  };
  toml::table robot;
  try {
    robot = toml::parse_file(robot_toml.string());
  } catch (const toml::parse_error& e) {
    throw std::runtime_error(fmt::format("{}: {}", robot_toml.string(), e.description()));
  }
  const std::string urdf_key = robot["robot"]["urdf"].value_or(std::string());
  if (urdf_key.empty()) throw std::runtime_error(fmt::format("{}: no [robot] urdf", robot_toml.string()));
  const fs::path urdf_given = fs::path(urdf_key).lexically_normal();
  const fs::path urdf_from = urdf_given.is_absolute() ? urdf_given : (robot_toml.parent_path() / urdf_given).lexically_normal();
  const fs::path toml_to = robot_dir / robot_toml.filename();
  fs::path urdf_to;
  if (!urdf_given.is_absolute() && !urdf_given.empty() && *urdf_given.begin() != "..") {
    copy(robot_toml, toml_to);  // byte for byte: its SHA-256 stays the one logs record
    urdf_to = robot_dir / urdf_given;
  } else {  // a URDF outside the TOML's folder: next to the copy, and the copy's urdf key says so
    urdf_to = robot_dir / urdf_from.filename();
    robot["robot"].as_table()->insert_or_assign("urdf", urdf_from.filename().string());
    std::ostringstream text;
    text << robot << "\n";
    std::ofstream(toml_to) << "# Copied by `telewalk deploy` from " << robot_toml.string() << " (urdf moved beside it)\n"
                           << withShortestFloats(text.str());
    if (notes) notes->push_back(fmt::format("{}: its URDF {} is outside its folder; the bundle's copy names it beside it",
                                            robot_toml.string(), urdf_from.string()));
  }
  copy(urdf_from, urdf_to);
  std::vector<std::string> files = {toml_to.lexically_relative(dir).string(), urdf_to.lexically_relative(dir).string()};
  // Meshes named by relative paths come along where the URDF's copy expects them; a package:// or
  // absolute one cannot be carried (the controller does not read meshes; a viewer may).
  std::ifstream in(urdf_from);
  std::stringstream urdf_text;
  urdf_text << in.rdbuf();
  const std::string xml = urdf_text.str();
  static const std::regex kMesh(R"RE(<mesh\b[^>]*\bfilename\s*=\s*["']([^"']+)["'])RE");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), kMesh); it != std::sregex_iterator(); ++it) {
    const std::string name = (*it)[1].str();
    const fs::path rel = fs::path(name).lexically_normal();
    const fs::path to = (urdf_to.parent_path() / rel).lexically_normal();
    const fs::path inside = to.lexically_relative(dir);
    if (name.find("://") != std::string::npos || rel.is_absolute() || inside.empty() || *inside.begin() == "..") {
      if (notes) notes->push_back(fmt::format("mesh '{}' of {} not copied into the bundle (not a path relative to the URDF "
                                              "inside it): a viewer on another machine needs it there", name,
                                              urdf_from.string()));
      continue;
    }
    if (std::find(files.begin(), files.end(), inside.string()) != files.end()) continue;
    copy((urdf_from.parent_path() / rel).lexically_normal(), to);
    files.push_back(inside.string());
  }
  return files;
}

}  // namespace

fs::path writeDeployBundle(const fs::path& dir, const BundleContents& c, std::vector<std::string>* notes) {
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
  const std::vector<std::string> files = copyRobot(dir, fs::absolute(c.robot).lexically_normal(), notes);
  toml::table robot;
  robot.insert("description", files.front());  // the robot TOML's copy, relative to the bundle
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
  toml::array file_list, digests;
  for (const std::string& f : files) {
    file_list.push_back(f);
    digests.push_back(io::sha256HexOfFile(dir / f));
  }
  deploy.insert("files", std::move(file_list));
  deploy.insert("files_sha256", std::move(digests));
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
  std::ostringstream text;
  text << tbl << "\n";
  std::ofstream o(out);
  o << "# Deploy bundle written by `telewalk deploy` (telewalk " << c.info.telewalk_version
    << ") after its checks passed on this machine.\n# Use: telewalk walk|robot --config <this folder>/controller.toml"
    << "\n# The robot's files are in robot/, checked against [deploy] files_sha256 at load: move or copy this "
       "folder whole.\n\n"
    << withShortestFloats(text.str());
  if (!o) throw std::runtime_error(fmt::format("cannot write {}", out.string()));
  return out;
}

}  // namespace telewalk::runtime
