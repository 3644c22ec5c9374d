#pragma once
// A bump arena over memory the caller sizes once (static array, or one heap block at start-up).
// Every per-frame buffer in core is carved from an arena at init(); allocate() never touches the
// heap and returns an empty span when the arena is full, so overflow is a reported error.
#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>

#include "mapfix/base/span.hpp"

namespace mapfix {

class Arena {
 public:
  Arena() = default;
  Arena(void* memory, std::size_t bytes) : base_(static_cast<unsigned char*>(memory)), capacity_(bytes) {}

  // n value-initialized Ts, aligned for T; empty span when the arena cannot hold them.
  template <typename T>
  Span<T> allocate(std::size_t n) {
    static_assert(std::is_trivially_destructible<T>::value, "arena memory is never destroyed");
    if (n > SIZE_MAX / sizeof(T)) {  // checked before multiplying, so the size cannot wrap
      failed_ = true;
      return Span<T>();
    }
    void* p = allocateBytes(n * sizeof(T), alignof(T));
    if (p == nullptr) return Span<T>();
    T* typed = static_cast<T*>(p);
    for (std::size_t i = 0; i < n; ++i) new (typed + i) T();
    return Span<T>(typed, n);
  }

  void* allocateBytes(std::size_t bytes, std::size_t alignment) {
    const std::uintptr_t start = reinterpret_cast<std::uintptr_t>(base_) + used_;
    const std::uintptr_t aligned = (start + (alignment - 1)) & ~(std::uintptr_t(alignment) - 1);
    const std::size_t padding = static_cast<std::size_t>(aligned - start);
    if (base_ == nullptr || padding > capacity_ - used_ || bytes > capacity_ - used_ - padding) {
      failed_ = true;
      return nullptr;
    }
    used_ += padding + bytes;
    if (used_ > high_water_) high_water_ = used_;
    return reinterpret_cast<void*>(aligned);
  }

  // Frame-scoped scratch: remember the mark, release back to it when the frame is done.
  std::size_t mark() const { return used_; }
  void release(std::size_t mark) {
    if (mark <= used_) used_ = mark;
  }
  void reset() { used_ = 0; }

  std::size_t used() const { return used_; }
  std::size_t capacity() const { return capacity_; }
  std::size_t highWater() const { return high_water_; }
  // True once any allocation was refused: init() code checks this once instead of every span.
  bool failed() const { return failed_; }

 private:
  unsigned char* base_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t used_ = 0;
  std::size_t high_water_ = 0;
  bool failed_ = false;
};

}  // namespace mapfix
