#pragma once
// The deploy bundle: what `telewalk deploy` writes once a solver passed its checks on this machine, and
// what `walk`, `robot` and the runtime API read back. DIR/controller.toml: the controller's tables (from
// the deploy's walk config, without [scenario]), [robot] description = "robot/<robot>.toml", [solver]
// name + settings, and a [deploy] table that says which telewalk wrote it, for which CPU and solver
// library, and the figures of the checks it passed. The robot travels with it: DIR/robot/ holds copies of
// the robot TOML, its URDF and the URDF's mesh files, each with its SHA-256 in [deploy], checked at
// load (an edited or missing file is refused, naming it and both digests), so DIR can be moved or
// copied to another machine whole. Floats are written as the shortest text that reads back the same.
//   [deploy]
//   format = 3                 # kBundleFormat
//   files = ["robot/robot.toml", "robot/icub.urdf"]   # relative to DIR
//   files_sha256 = ["9f2c...", "41ab..."]              # one per file
//   telewalk_version = "0.2.0" # readers accept the same major.minor only (0.x may break)
//   solver = "active-set"      # the solver the checks ran; must be [solver] name
//   solver_library = "telewalk active-set (Eigen 3.4.0)"
//   cpu = "..."                # the machine the checks ran on
//   written_utc = "2026-12-16T10:00:00Z"
//   period_s = 0.01            # the control period the cycle check ran at; must be [walking] control_period_s
//   checks = ["solve check (active-set): ...", "cycle check (active-set): ..."]  # both, naming the solver
// A bundle walks only as checked: a [solver] name, a --solver override or a control period other than
// the checked ones, a check missing or naming another solver, are refused at their key (exit 2).
//   # with `deploy --campaign DIR` only: the campaign's figures for this solver at the bundle's rate
//   campaign_dir = "/abs/campaign"
//   campaign_rate_hz = 100.0
//   campaign_timing = "measured"
//   campaign_scenarios_survived = 9
//   campaign_cycle_p99_us = 151.6
//   campaign_deadline_misses = 0
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "solvers/solver_settings.hpp"

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::runtime {

/// 3: the robot's files inside the bundle with their SHA-256 (format 2 pointed back into the checkout
/// it was written from; 1 had no checked period either): re-run `telewalk deploy`.
inline constexpr int kBundleFormat = 3;

/// This library's version, "major.minor.patch".
std::string telewalkVersion();
/// The CPU model of this machine (/proc/cpuinfo), or "unknown".
std::string cpuModel();

struct DeployInfo {
  int format = kBundleFormat;
  std::string telewalk_version, solver, solver_library, cpu, written_utc;
  double period_s = 0;  ///< the control period the cycle check ran at
  std::vector<std::string> checks;
  /// The bundle's own files (relative to its folder) and their SHA-256 at deploy time.
  std::vector<std::string> files, files_sha256;
  std::filesystem::path bundle;  ///< the controller.toml read (readDeployInfo)
  /// The campaign that listed the solver as a deploy candidate at this rate (`deploy --campaign`).
  struct Campaign {
    std::string dir, timing;
    double rate_hz = 0;
    int scenarios_survived = 0;
    double cycle_p99_us = 0;
    long deadline_misses = 0;
  };
  std::optional<Campaign> campaign;
};

/// The [deploy] table of a config, or nullopt when it has none (an ordinary config). Throws
/// io::ConfigError (file, line, key) for a bundle of another format or an incompatible telewalk
/// version, and for one that would not run as checked: [deploy] solver differing from [solver] name,
/// a solve or cycle check missing or naming another solver, a file of the bundle missing or edited
/// since the deploy (its SHA-256), a [robot] description that is not the bundle's. `warnings` receives
/// what the reader should know (checks made on another CPU).
std::optional<DeployInfo> readDeployInfo(const io::ConfigTable& root, std::vector<std::string>* warnings = nullptr);

/// The run's own choices against the bundle's checks: `solver_override` (a --solver flag; empty:
/// none) must be the checked solver, `period_s` (the run's control period) the checked period.
/// Throws io::ConfigError naming the option or [deploy] period_s.
void requireRunAsChecked(const DeployInfo& info, const io::ConfigTable& root, const std::string& solver_override,
                         double period_s);

/// One line for a run summary: the bundle, its solver, the telewalk that checked it, the CPU and when.
std::string describeBundle(const DeployInfo& info);

/// TOML text with every float rewritten as the shortest decimal that reads back as the same double
/// (toml++ writes 17 significant digits: 0.6 as 0.59999999999999998). Strings are left as they are.
std::string withShortestFloats(const std::string& toml_text);

struct BundleContents {
  std::filesystem::path walk_config;  ///< the controller's tables come from here ([scenario] dropped)
  std::filesystem::path robot;        ///< robot description TOML: copied into DIR/robot/ with its URDF and meshes
  std::string solver;
  qp::SolverSettings settings;
  DeployInfo info;
};

/// Writes DIR/controller.toml and DIR/robot/; returns the controller.toml's path. Throws std::runtime_error
/// when it cannot (a mesh outside the URDF's folder, which the bundle could not carry, included).
/// `notes` (optional) receives what the user should know: mesh files the bundle could not carry.
std::filesystem::path writeDeployBundle(const std::filesystem::path& dir, const BundleContents& c,
                                        std::vector<std::string>* notes = nullptr);

}  // namespace telewalk::runtime
