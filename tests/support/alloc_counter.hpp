#pragma once
// Counts heap allocations made on the calling thread while a scope is alive: every global
// operator new (replaced in alloc_counter.cpp) and every malloc/calloc/realloc/aligned_alloc/
// posix_memalign call from statically linked code (the test executables link with
// -Wl,--wrap=malloc,...). This is how "zero allocations per frame" is proved:
//
//   mapfix::test::AllocationScope scope;
//   tracker.processFrame(...);
//   CHECK(scope.count() == 0);
#include <cstddef>

namespace mapfix::test {

class AllocationScope {
 public:
  AllocationScope();
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;
  // Allocations on this thread since the scope opened.
  std::size_t count() const;
  std::size_t bytes() const;

 private:
  std::size_t start_count_;
  std::size_t start_bytes_;
};

// Running totals for this thread since it started.
std::size_t threadAllocationCount();
std::size_t threadAllocationBytes();

}  // namespace mapfix::test
