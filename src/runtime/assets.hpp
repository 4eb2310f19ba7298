#pragma once
// Where the files that `telewalk plot` and `telewalk view` use at run time live (the plotting script,
// the web page, node_modules, the robot model): found relative to the executable first
// (build/bin/telewalk -> the source tree two levels up), then the source tree baked in at build time.
#include <filesystem>
#include <optional>
#include <string>

namespace telewalk::runtime {

/// The source tree that holds `relative` (e.g. "src/apps/plot/plot_log.py"), or nullopt. Searched
/// upwards from the executable (and under share/telewalk/ there, for an installed tree), then in the
/// source tree baked in at build time.
std::optional<std::filesystem::path> findSourceTreeFile(const std::filesystem::path& relative);

/// `path` as given if it exists (relative to the working directory), else relative to the source tree.
std::filesystem::path resolveInputPath(const std::filesystem::path& path);

}  // namespace telewalk::runtime
