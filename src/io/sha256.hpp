#pragma once
// SHA-256 (FIPS 180-4) of files and byte strings: the identity of a robot description in a log, and of
// the files a deploy bundle carries. Written out here (about 80 lines) so that no library joins the
// installed package's dependencies for it.
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace telewalk::io {

/// Incremental SHA-256: update() any number of times, then hexDigest() (once).
class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t n);
  void update(std::string_view bytes) { update(bytes.data(), bytes.size()); }
  /// The 64 lowercase hex digits of the digest. Finishes the hash: call once.
  std::string hexDigest();

 private:
  void compressBlock(const std::uint8_t* block);
  std::array<std::uint32_t, 8> h_;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t length_bytes_ = 0;
};

std::string sha256Hex(std::string_view bytes);
/// The digest of a file's bytes; throws std::runtime_error naming the file when it cannot be read.
std::string sha256HexOfFile(const std::filesystem::path& path);

}  // namespace telewalk::io
