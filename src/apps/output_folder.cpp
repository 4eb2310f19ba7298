#include "apps/output_folder.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <vector>

namespace telewalk::apps {

std::string checkOutputFolder(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (dir.empty()) return "the output folder is an empty path";
  fs::path existing = fs::absolute(dir, ec).lexically_normal();
  while (!fs::exists(existing, ec) && existing.has_parent_path() && existing.parent_path() != existing)
    existing = existing.parent_path();
  if (!fs::is_directory(existing, ec))
    return fmt::format("{}: cannot be a folder: {} exists and is not a folder", dir.string(), existing.string());
  if (::access(existing.c_str(), W_OK | X_OK) != 0)
    return fmt::format("{}: cannot write there: {} is not writable (permissions?)", dir.string(), existing.string());
  // A folder that exists is tried for real (read-only mounts, quotas): a probe file, removed at once.
  if (existing == fs::absolute(dir, ec).lexically_normal()) {
    const fs::path probe = existing / fmt::format(".telewalk_probe_{}", ::getpid());
    std::FILE* f = std::fopen(probe.c_str(), "w");
    bool ok = f != nullptr && std::fputs("probe\n", f) >= 0;
    if (f != nullptr) ok = std::fclose(f) == 0 && ok;
    if (!ok) {
      fs::remove(probe, ec);
      return fmt::format("{}: cannot write a file in this folder", dir.string());
    }
    fs::remove(probe, ec);
  }
  return {};
}

std::string checkFreshOutputFolder(const std::filesystem::path& dir, bool force) {
  namespace fs = std::filesystem;
  if (std::string why = checkOutputFolder(dir); !why.empty()) return why;
  std::error_code ec;
  if (force || !fs::is_directory(dir, ec)) return {};
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.push_back(e.path().filename().string());
  if (names.empty()) return {};
  std::sort(names.begin(), names.end());
  return fmt::format("{}: not empty ({}{}); give --force to write into it (files of the same names are replaced, the "
                     "others stay), or choose an empty or new folder",
                     dir.string(), names.front(),
                     names.size() > 1 ? fmt::format(" and {} more", names.size() - 1) : std::string());
}

std::string checkOutputFile(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.empty()) return "the output file is an empty path";
  const fs::file_status st = fs::status(path, ec);
  if (fs::exists(st)) {
    if (fs::is_directory(st)) return fmt::format("{}: is a folder, expected a file", path.string());
    if (!fs::is_regular_file(st)) return fmt::format("{}: not a regular file (a device or a pipe?)", path.string());
    if (::access(path.c_str(), W_OK) != 0) return fmt::format("{}: cannot write it (permissions?)", path.string());
  }
  const fs::path parent = fs::absolute(path, ec).lexically_normal().parent_path();
  // The writers open the file itself and create no folder for it.
  if (!fs::exists(parent, ec)) return fmt::format("{}: cannot be written: the folder {} does not exist", path.string(), parent.string());
  if (const std::string why = checkOutputFolder(parent); !why.empty())
    return fmt::format("{}: cannot be written: {}", path.string(), why);
  return {};
}

std::string checkRunOutputs(const std::filesystem::path& log, const std::filesystem::path& record_qp,
                            const std::filesystem::path& timing_profile, bool force) {
  if (!log.empty())
    if (const std::string why = checkOutputFile(log); !why.empty()) return "--log: " + why;
  if (!record_qp.empty())
    if (const std::string why = checkFreshOutputFolder(record_qp, force); !why.empty()) return "--record-qp: " + why;
  if (!timing_profile.empty())
    if (const std::string why = checkOutputFile(timing_profile); !why.empty()) return "--write-timing-profile: " + why;
  return {};
}

}  // namespace telewalk::apps
