#pragma once
// A minimal non-owning contiguous view (C++17 has no std::span). Functions take Span<const T>
// for input and IVector<T>& (fixed_vector.hpp) for output, so no API is templated on a capacity.
#include <cstddef>
#include <utility>

namespace mapfix {

template <typename T>
class Span {
 public:
  constexpr Span() = default;
  constexpr Span(T* data, std::size_t size) : data_(data), size_(size) {}
  template <std::size_t N>
  constexpr Span(T (&array)[N]) : data_(array), size_(N) {}  // NOLINT: implicit like std::span
  template <typename Container, typename = decltype(std::declval<Container&>().data())>
  constexpr Span(Container& c) : data_(c.data()), size_(c.size()) {}  // NOLINT
  template <typename Container, typename = decltype(std::declval<const Container&>().data())>
  constexpr Span(const Container& c) : data_(c.data()), size_(c.size()) {}  // NOLINT

  constexpr T* data() const { return data_; }
  constexpr std::size_t size() const { return size_; }
  constexpr bool empty() const { return size_ == 0; }
  constexpr T& operator[](std::size_t i) const { return data_[i]; }
  constexpr T* begin() const { return data_; }
  constexpr T* end() const { return data_ + size_; }
  constexpr T& front() const { return data_[0]; }
  constexpr T& back() const { return data_[size_ - 1]; }
  constexpr Span subspan(std::size_t offset, std::size_t count) const {
    if (offset > size_) offset = size_;
    if (count > size_ - offset) count = size_ - offset;
    return Span(data_ + offset, count);
  }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace mapfix
