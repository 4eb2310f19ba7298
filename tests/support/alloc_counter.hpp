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

// At the start of a test that counts allocations. In the normal build the counter must be on (else
// every count reads 0 and the test would pass on any code). Under the sanitizers it is off by design:
// the test still runs its code paths under ASan and UBSan, its other checks hold, and its counts read
// 0; the test's XML output says so (property allocation_counting).
#ifdef TELEWALK_ALLOC_COUNTER_DISABLED
#define TELEWALK_REQUIRE_ALLOCATION_COUNTING() \
  ::testing::Test::RecordProperty("allocation_counting", "off in this build (sanitizers): counts not checked")
#else
#define TELEWALK_REQUIRE_ALLOCATION_COUNTING() ASSERT_TRUE(::telewalk::testing::AllocationCounter::enabled())
#endif
