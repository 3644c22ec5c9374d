#include <cstdlib>
#include <memory>
#include <vector>

#include "alloc_counter.hpp"
#include "mapfix_test.hpp"

// Counts are read into locals before any CHECK: doctest's own bookkeeping may allocate.
TEST_CASE("the allocation counter sees new, malloc and container growth") {
  std::size_t after_new = 0, after_malloc = 0, after_vector = 0, bytes = 0;
  {
    mapfix::test::AllocationScope scope;
    auto p = std::make_unique<int>(3);
    after_new = scope.count();
    void* volatile m = std::malloc(64);  // volatile: the compiler may not elide the pair
    after_malloc = scope.count();
    std::free(m);
    std::vector<int> v;
    v.reserve(100);
    after_vector = scope.count();
    bytes = scope.bytes();
  }
  CHECK(after_new == 1);
  CHECK(after_malloc == 2);
  CHECK(after_vector == 3);
  CHECK(bytes >= sizeof(int) + 64 + 100 * sizeof(int));
}

TEST_CASE("the allocation counter reads zero for code that does not allocate") {
  int on_stack[16] = {};
  std::size_t count = 0;
  {
    mapfix::test::AllocationScope scope;
    for (int i = 0; i < 16; ++i) on_stack[i] = i * i;
    count = scope.count();
  }
  CHECK(on_stack[15] == 225);
  CHECK(count == 0);
}
