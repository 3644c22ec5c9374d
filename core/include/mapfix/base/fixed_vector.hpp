#pragma once
// Fixed-capacity vectors in the style of ETL: FixedVector<T, N> owns inline storage; IVector<T>
// is its capacity-free base, so functions write into "some vector" without a template on N.
// A push past capacity is refused (returns false / kCapacityExceeded); nothing is written past
// the storage. T must be trivially destructible: elements are overwritten, never destroyed.
#include <cstddef>
#include <type_traits>

#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"

namespace mapfix {

template <typename T>
class IVector {
  static_assert(std::is_trivially_destructible<T>::value, "IVector holds trivially destructible types");

 public:
  IVector(const IVector&) = delete;
  IVector& operator=(const IVector&) = delete;

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == capacity_; }
  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  T* begin() { return data_; }
  T* end() { return data_ + size_; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }
  T& back() { return data_[size_ - 1]; }
  const T& back() const { return data_[size_ - 1]; }
  Span<T> span() { return Span<T>(data_, size_); }
  Span<const T> span() const { return Span<const T>(data_, size_); }

  void clear() { size_ = 0; }
  [[nodiscard]] bool push_back(const T& v) {
    if (size_ == capacity_) return false;
    data_[size_++] = v;
    return true;
  }
  // Status form, for call sites that propagate errors.
  Status append(const T& v) { return push_back(v) ? Status::kOk : Status::kCapacityExceeded; }
  void pop_back() {
    if (size_ > 0) --size_;
  }
  [[nodiscard]] bool resize(std::size_t n) {
    if (n > capacity_) return false;
    for (std::size_t i = size_; i < n; ++i) data_[i] = T{};
    size_ = n;
    return true;
  }
  void eraseUnordered(std::size_t i) {  // O(1): moves the last element into slot i
    if (i < size_) data_[i] = data_[--size_];
  }

 protected:
  IVector(T* data, std::size_t capacity) : data_(data), capacity_(capacity) {}
  ~IVector() = default;
  void rebind(T* data, std::size_t capacity) {
    data_ = data;
    capacity_ = capacity;
    size_ = 0;
  }

 private:
  T* data_;
  std::size_t size_ = 0;
  std::size_t capacity_;
};

template <typename T, std::size_t N>
class FixedVector : public IVector<T> {
 public:
  FixedVector() : IVector<T>(storage_, N) {}
  FixedVector(const FixedVector& o) : IVector<T>(storage_, N) { copyFrom(o); }
  FixedVector& operator=(const FixedVector& o) {
    if (this != &o) copyFrom(o);
    return *this;
  }

 private:
  void copyFrom(const FixedVector& o) {
    this->clear();
    for (const T& v : o) (void)this->push_back(v);
  }
  T storage_[N];
};

// A vector over storage the caller (usually an Arena) provides, sized once at init.
template <typename T>
class ExternalVector : public IVector<T> {
 public:
  ExternalVector() : IVector<T>(nullptr, 0) {}
  explicit ExternalVector(Span<T> storage) : IVector<T>(storage.data(), storage.size()) {}
  // Point at new storage (init time only); the vector becomes empty.
  void bind(Span<T> storage) { this->rebind(storage.data(), storage.size()); }
};

}  // namespace mapfix
