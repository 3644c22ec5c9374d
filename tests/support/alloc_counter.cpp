#include "alloc_counter.hpp"

#include <cstdlib>
#include <new>

namespace {
// Plain thread_local integers: no constructor, so reading them inside operator new cannot recurse.
thread_local std::size_t t_count = 0;
thread_local std::size_t t_bytes = 0;

void note(std::size_t bytes) {
  ++t_count;
  t_bytes += bytes;
}
}  // namespace

// The linker's --wrap gives the real implementations these names.
extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void* __real_aligned_alloc(std::size_t, std::size_t);
int __real_posix_memalign(void**, std::size_t, std::size_t);

void* __wrap_malloc(std::size_t n) {
  note(n);
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t n, std::size_t size) {
  note(n * size);
  return __real_calloc(n, size);
}
void* __wrap_realloc(void* p, std::size_t n) {
  note(n);
  return __real_realloc(p, n);
}
void* __wrap_aligned_alloc(std::size_t alignment, std::size_t n) {
  note(n);
  return __real_aligned_alloc(alignment, n);
}
int __wrap_posix_memalign(void** p, std::size_t alignment, std::size_t n) {
  note(n);
  return __real_posix_memalign(p, alignment, n);
}
}

namespace {
void* countedNew(std::size_t n) {
  note(n);
  if (void* p = __real_malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* countedAlignedNew(std::size_t n, std::size_t alignment) {
  note(n);
  void* p = nullptr;
  if (__real_posix_memalign(&p, alignment < sizeof(void*) ? sizeof(void*) : alignment, n == 0 ? 1 : n) == 0) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) { return countedNew(n); }
void* operator new[](std::size_t n) { return countedNew(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note(n);
  return __real_malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  note(n);
  return __real_malloc(n == 0 ? 1 : n);
}
void* operator new(std::size_t n, std::align_val_t a) { return countedAlignedNew(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return countedAlignedNew(n, static_cast<std::size_t>(a)); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace mapfix::test {

AllocationScope::AllocationScope() : start_count_(t_count), start_bytes_(t_bytes) {}
AllocationScope::~AllocationScope() = default;
std::size_t AllocationScope::count() const { return t_count - start_count_; }
std::size_t AllocationScope::bytes() const { return t_bytes - start_bytes_; }
std::size_t threadAllocationCount() { return t_count; }
std::size_t threadAllocationBytes() { return t_bytes; }

}  // namespace mapfix::test
