#pragma once
// Counts every heap allocation of the process (operator new, Eigen's aligned allocations, OpenCV's and
// Mesa's buffers, on any thread) while a piece of code runs: with AddressSanitizer through its allocation
// hook, otherwise by interposing malloc. A test binary that links mrvs_test_alloc has the counting malloc
// for its whole process, so such tests live in binaries of their own.
#include <functional>

namespace mrvs::test {

/// The heap allocations made while `fn` runs.
long AllocationsDuring(const std::function<void()>& fn);

/// What the allocations made while `fn` ran add up to.
struct AllocationStats {
  long count = 0;
  long total_bytes = 0;
  long largest_bytes = 0;
};
AllocationStats AllocationStatsDuring(const std::function<void()>& fn);

}  // namespace mrvs::test
