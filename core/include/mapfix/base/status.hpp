#pragma once
// Errors on the frame path: a [[nodiscard]] status code, or a value-or-status Result<T>.
// No exceptions anywhere in core (see docs/ARCHITECTURE.md, "Errors").
#include <cstdint>
#include <new>
#include <type_traits>
#include <utility>

namespace mapfix {

enum class [[nodiscard]] Status : std::uint8_t {
  kOk = 0,
  kInvalidArgument,   // bad sizes, NaN, out-of-range parameter
  kCapacityExceeded,  // a fixed-capacity buffer or arena is full; nothing was written past it
  kDegenerate,        // geometry that has no unique answer (collinear points, parallel lines)
  kNotConverged,      // an iterative method hit its iteration limit
  kDiverged,          // an iterative method's cost grew without bound or became non-finite
  kParseError,        // malformed input bytes (image or model file contents)
  kUnsupported,       // well-formed input this code does not handle
  kNotFound,
};

// Named statusString, not toString: doctest looks up toString() by ADL and would pick this up.
constexpr const char* statusString(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kInvalidArgument: return "invalid argument";
    case Status::kCapacityExceeded: return "capacity exceeded";
    case Status::kDegenerate: return "degenerate configuration";
    case Status::kNotConverged: return "not converged";
    case Status::kDiverged: return "diverged";
    case Status::kParseError: return "parse error";
    case Status::kUnsupported: return "unsupported";
    case Status::kNotFound: return "not found";
  }
  return "unknown";
}

constexpr bool ok(Status s) { return s == Status::kOk; }

// Result<T>: a T or a non-ok Status. Constructing from kOk is a programming error and is turned
// into kInvalidArgument so a Result never claims success without a value.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(const T& value) : status_(Status::kOk) { new (&value_) T(value); }  // NOLINT: implicit by design
  Result(T&& value) : status_(Status::kOk) { new (&value_) T(std::move(value)); }  // NOLINT
  Result(Status error) : status_(error == Status::kOk ? Status::kInvalidArgument : error) {}  // NOLINT
  Result(const Result& o) : status_(o.status_) {
    if (o.ok()) new (&value_) T(o.value_);
  }
  Result& operator=(const Result& o) {
    if (this != &o) {
      reset();
      status_ = o.status_;
      if (o.ok()) new (&value_) T(o.value_);
    }
    return *this;
  }
  ~Result() { reset(); }

  bool ok() const { return status_ == Status::kOk; }
  explicit operator bool() const { return ok(); }
  Status status() const { return status_; }
  const T& value() const { return value_; }
  T& value() { return value_; }
  const T& operator*() const { return value_; }
  const T* operator->() const { return &value_; }
  T valueOr(const T& fallback) const { return ok() ? value_ : fallback; }

 private:
  void reset() {
    if (ok()) value_.~T();
  }
  Status status_;
  // A union member is only constructed when status_ is kOk, and needs no casts (which 32-bit ARM
  // flags with -Wcast-align).
  union {
    T value_;
  };
};

}  // namespace mapfix
