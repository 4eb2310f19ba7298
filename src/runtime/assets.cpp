#include "runtime/assets.hpp"

#include <unistd.h>

#include <array>
#include <system_error>

namespace telewalk::runtime {

std::optional<std::filesystem::path> findSourceTreeFile(const std::filesystem::path& relative) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::array<char, 4096> buf{};
  const ssize_t len = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (len > 0) {
    const fs::path exe(std::string(buf.data(), static_cast<std::size_t>(len)));
    for (fs::path dir = exe.parent_path(); !dir.empty() && dir != dir.root_path(); dir = dir.parent_path()) {
      if (fs::exists(dir / relative, ec)) return dir / relative;
      if (fs::exists(dir / "share/telewalk" / relative, ec)) return dir / "share/telewalk" / relative;
    }
  }
#ifdef TELEWALK_APPS_SOURCE_DIR
  if (fs::exists(fs::path(TELEWALK_APPS_SOURCE_DIR) / relative, ec)) return fs::path(TELEWALK_APPS_SOURCE_DIR) / relative;
#endif
  return std::nullopt;
}

std::filesystem::path resolveInputPath(const std::filesystem::path& path) {
  std::error_code ec;
  if (path.is_absolute() || std::filesystem::exists(path, ec)) return path;
  if (auto p = findSourceTreeFile(path)) return *p;
  return path;
}

}  // namespace telewalk::runtime
