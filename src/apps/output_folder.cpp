#include "apps/output_folder.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>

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

}  // namespace telewalk::apps
