// libFuzzer target: the Maros-Meszaros .mat QP reader (matio underneath). The input is written to a
// file (matio reads files); a bad file must end as std::runtime_error naming it, a good one must give
// a problem that validates or says why not.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "solvers/maros_meszaros.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("telewalk_fuzz_qp_" + std::to_string(::getpid()) + ".mat")).string();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  telewalk::qp::MatReadLimits limits;
  limits.max_dense_doubles = std::uintmax_t{1} << 20;  // 8 MiB per problem under the fuzzer's RSS limit
  try {
    const telewalk::qp::MarosMeszarosProblem mm = telewalk::qp::readMarosMeszaros(path, limits);
    (void)mm.problem.validate();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
