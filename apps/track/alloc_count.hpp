#pragma once
// Heap allocations counted by the program's replaced global operator new (alloc_count.cpp), so the
// summary can say how many happened while frames were tracked.
#include <cstddef>

namespace mapfix::apps {
std::size_t heapAllocations();
}  // namespace mapfix::apps
