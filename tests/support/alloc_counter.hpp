#pragma once
// Counts heap allocations made by the current thread while an AllocationCounter is alive.
// The test executable that links telewalk_test_support replaces malloc/calloc/realloc and the
// global operator new, so both Eigen (malloc) and the standard library (new) are seen.
// Under ASan the replacement is disabled (ASan owns malloc) and enabled() returns false.
#include <cstddef>

namespace telewalk::testing {

class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  /// Allocations on this thread since construction.
  std::size_t count() const;
  /// False when the build cannot count (sanitizers); tests must then not claim a result.
  static bool enabled();

 private:
  std::size_t start_;
};

}  // namespace telewalk::testing
