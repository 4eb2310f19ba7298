#pragma once
// The deploy bundle: what `telewalk deploy` writes once a solver passed its checks on this machine, and
// what `walk`, `robot` and the runtime API read back. One file, DIR/controller.toml: the controller's
// tables (from the deploy's walk config, without [scenario]), [robot] description relative to DIR,
// [solver] name + settings, and a [deploy] table that says which telewalk wrote it, for which CPU and
// solver library, and the figures of the checks it passed:
//   [deploy]
//   format = 1                 # kBundleFormat
//   telewalk_version = "0.2.0" # readers accept the same major.minor only (0.x may break)
//   solver = "active-set"
//   solver_library = "telewalk active-set (Eigen 3.4.0)"
//   cpu = "..."                # the machine the checks ran on
//   written_utc = "2026-12-16T10:00:00Z"
//   checks = ["solve check: ...", "cycle check: ..."]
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

inline constexpr int kBundleFormat = 1;

/// This library's version, "major.minor.patch".
std::string telewalkVersion();
/// The CPU model of this machine (/proc/cpuinfo), or "unknown".
std::string cpuModel();

struct DeployInfo {
  int format = kBundleFormat;
  std::string telewalk_version, solver, solver_library, cpu, written_utc;
  std::vector<std::string> checks;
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
/// version. `warnings` receives what the reader should know (checks made on another CPU).
std::optional<DeployInfo> readDeployInfo(const io::ConfigTable& root, std::vector<std::string>* warnings = nullptr);

struct BundleContents {
  std::filesystem::path walk_config;  ///< the controller's tables come from here ([scenario] dropped)
  std::filesystem::path robot;        ///< robot description TOML, referenced relative to the bundle
  std::string solver;
  qp::SolverSettings settings;
  DeployInfo info;
};

/// Writes DIR/controller.toml; returns its path. Throws std::runtime_error when it cannot.
std::filesystem::path writeDeployBundle(const std::filesystem::path& dir, const BundleContents& c);

}  // namespace telewalk::runtime
