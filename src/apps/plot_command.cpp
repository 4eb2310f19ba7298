// telewalk plot LOG.mat --out DIR [--robot ROBOT.toml]: PNG figures from a `telewalk walk --log` file,
// drawn by src/apps/plot/plot_log.py with Debian's /usr/bin/python3 and matplotlib (Agg backend).
// This command checks the inputs, writes the joint limits of the robot for the script and runs it.
#include <fcntl.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "apps/cli_errors.hpp"
#include "apps/commands.hpp"
#include "apps/output_folder.hpp"
#include "apps/view_log.hpp"
#include "runtime/assets.hpp"
#include "io/config.hpp"
#include "io/json_writer.hpp"
#include "model/robot_description.hpp"
#include "runtime/deploy_bundle.hpp"

extern char** environ;

namespace telewalk::apps {

using namespace runtime;  // the runner and its summaries

namespace {

namespace fs = std::filesystem;

constexpr const char* kPython = "/usr/bin/python3";

/// Empty if `path` starts like a MATLAB v5 .mat file, else what is wrong with it.
std::string checkMatFile(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return fmt::format("{}: no such file", path.string());
  if (!fs::is_regular_file(path, ec)) return fmt::format("{}: not a regular file", path.string());
  std::ifstream in(path, std::ios::binary);
  char header[128] = {};
  in.read(header, sizeof header);
  if (in.gcount() < 128 || std::strncmp(header, "MATLAB 5.0 MAT-file", 19) != 0) {
    return fmt::format("{}: not a MATLAB v5 .mat file (expected the log of `telewalk walk --log`)", path.string());
  }
  return {};
}

/// Runs argv[0] with argv, stderr inherited, stdout inherited or discarded; returns its exit code (-1 if
/// it did not run).
int runProcess(const std::vector<std::string>& args, bool quiet_stdout = false) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (quiet_stdout) posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct PlotOptions {
  std::string log, out, robot;  // robot: empty = the one the log names
  bool json = false, force = false;
};

int runPlot(const PlotOptions& o) {
  if (const std::string err = checkMatFile(o.log); !err.empty()) {
    reportError("plot", err);
    return 2;
  }
  if (const std::string err = checkFreshOutputFolder(o.out, o.force); !err.empty()) {  // before the robot and the script
    reportError("plot", fmt::format("--out: {}", err));
    return 2;
  }
  const auto script = findSourceTreeFile("src/apps/plot/plot_log.py");
  if (!script) {
    reportError("plot", "cannot find src/apps/plot/plot_log.py next to the executable or in the source tree");
    return 1;
  }
  if (access(kPython, X_OK) != 0) {
    reportError("plot", fmt::format("{} not found (./setup.sh installs python3-matplotlib)", kPython));
    return 1;
  }
  std::optional<LogRobot> log_robot;
  try {
    log_robot.emplace(loadLogRobot(o.log, readLogMetadata(o.log), o.robot.empty() ? "" : resolveInputPath(o.robot).string()));
  } catch (const BadLog& e) {
    reportError("plot", e);
    return 2;
  }
  for (const std::string& w : log_robot->warnings) fmt::print(stderr, "telewalk plot: warning: {}\n", w);
  const model::RobotDescription& robot = log_robot->description;
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) {
    reportError("plot", fmt::format("cannot create {}: {}", o.out, ec.message()));
    return 1;
  }
  // The joint limits, in the order of the log's joint columns, for the script.
  io::JsonWriter w;
  w.beginObject();
  w.key("joints");
  w.beginArray();
  for (int j = 0; j < robot.model.nJoints(); ++j) {
    const auto& jt = robot.model.joint(j);
    w.beginObject();
    w.field("name", jt.name);
    w.field("lower", jt.lower);
    w.field("upper", jt.upper);
    w.endObject();
  }
  w.endArray();
  // The sole rectangles of the robot description, for the support polygon.
  w.key("soles");
  w.beginObject();
  for (int f = 0; f < 2; ++f) {
    const model::SoleRectangle& r = robot.contact.sole[f];
    w.key(f == 0 ? "left" : "right");
    w.beginArray();
    for (double v : {r.x_min, r.x_max, r.y_min, r.y_max}) w.value(v);
    w.endArray();
  }
  w.endObject();
  w.endObject();
  const fs::path limits = fs::temp_directory_path() / fmt::format("telewalk_plot_limits_{}.json", getpid());
  {
    std::ofstream out(limits);
    out << w.str();
    out.close();
    if (out.fail()) {
      reportError("plot", fmt::format("cannot write {} (the joint limits for the script)", limits.string()));
      return 1;
    }
  }
  const auto started = fs::file_time_type::clock::now();
  const int rc = runProcess({kPython, script->string(), o.log, o.out, "--limits", limits.string()}, o.json);
  fs::remove(limits, ec);
  if (rc == 2) return 2;  // the script found the log unreadable or incomplete (it printed why)
  if (rc != 0) {
    reportError("plot", fmt::format("{} failed (exit {})", script->string(), rc));
    return 1;
  }
  if (o.json) {  // the figures this run wrote
    std::vector<std::string> pngs;
    for (const auto& e : fs::directory_iterator(o.out, ec))
      if (e.path().extension() == ".png" && e.last_write_time(ec) >= started - std::chrono::seconds(1))
        pngs.push_back(e.path().string());
    std::sort(pngs.begin(), pngs.end());
    io::JsonWriter j;
    j.beginObject();
    j.field("telewalk_version", runtime::telewalkVersion());
    j.field("log", o.log);
    j.field("out", o.out);
    j.key("figures");
    j.beginArray();
    for (const auto& p : pngs) j.value(p);
    j.endArray();
    j.endObject();
    fmt::print("{}\n", j.str());
  }
  return 0;
}

}  // namespace

void addPlotCommands(CLI::App& app, int& exit_code) {
  CLI::App* plot = app.add_subcommand("plot", "PNG figures from a `telewalk walk --log` .mat file (matplotlib)");
  static PlotOptions o;
  plot->add_option("log", o.log, "The .mat log written by `telewalk walk --log`")->required();
  plot->add_option("--out", o.out, "Folder for the PNG files (created; refused when not empty, unless --force)")->required();
  plot->add_flag("--force", o.force, "Write into an --out folder that is not empty (figures of the same names replaced)");
  plot->add_option("--robot", o.robot,
                   "Robot TOML for the joint limits and soles; default: the one the log names, checked against its hashes");
  plot->add_flag("--json", o.json, "Print the figures written as one JSON object");
  plot->callback([&exit_code] {
    try {
      exit_code = runPlot(o);
    } catch (const io::ConfigError& e) {
      reportError("plot", e);
      exit_code = 2;
    } catch (const model::ModelError& e) {
      reportError("plot", e);
      exit_code = 2;
    }
  });
}

}  // namespace telewalk::apps
