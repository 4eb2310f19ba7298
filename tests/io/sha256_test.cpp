// SHA-256 against the FIPS 180-4 / NIST example vectors; messages at the padding edges hashed whole and
// in chunks that cross block boundaries give one digest.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "io/sha256.hpp"

namespace telewalk::io {
namespace {

TEST(Sha256, NistVectors) {
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256Hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, ChunkedUpdatesGiveTheSameDigest) {
  // 55, 56 and 64 bytes sit at the padding's edges; chunks of 1, 7 and 63 bytes cross block boundaries.
  for (const std::size_t n : {55u, 56u, 63u, 64u, 65u, 1000u}) {
    std::string text(n, '\0');
    for (std::size_t i = 0; i < n; ++i) text[i] = static_cast<char>('a' + (i * 7) % 26);
    const std::string whole = sha256Hex(text);
    for (const std::size_t chunk : {1u, 7u, 63u}) {
      Sha256 s;
      for (std::size_t i = 0; i < n; i += chunk) s.update(std::string_view(text).substr(i, chunk));
      EXPECT_EQ(s.hexDigest(), whole) << n << " bytes in chunks of " << chunk;
    }
  }
}

TEST(Sha256, FileDigestEqualsTheBytesDigest) {
  const auto path = std::filesystem::temp_directory_path() / "telewalk_sha256_test.bin";
  std::string bytes(70000, '\0');
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 31 + 7);
  std::ofstream(path, std::ios::binary) << bytes;
  EXPECT_EQ(sha256HexOfFile(path), sha256Hex(bytes));
  std::filesystem::remove(path);
  EXPECT_THROW(sha256HexOfFile(path), std::runtime_error);
}

}  // namespace
}  // namespace telewalk::io
