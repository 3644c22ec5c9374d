#pragma once
// Capture-to-send latency: a fixed histogram (10 us bins up to 1 s), so recording allocates
// nothing and p50 / p99 / max come out exact to a bin.
#include <algorithm>
#include <array>
#include <cstdint>

namespace mapfix::node {

class LatencyHistogram {
 public:
  static constexpr int kBins = 100000;
  static constexpr double kBinUs = 10.0;
  void add(std::int64_t ns) {
    const std::int64_t b = ns / 10000;
    ++bins_[std::size_t(b < 0 ? 0 : b >= kBins ? kBins - 1 : b)];
    ++count_;
    if (ns > max_ns_) max_ns_ = ns;
  }
  std::uint64_t count() const { return count_; }
  double maxMs() const { return double(max_ns_) / 1e6; }
  // Upper edge of the bin holding quantile q, in ms; 0 when empty.
  double quantileMs(double q) const {
    if (count_ == 0) return 0;
    const auto want = std::uint64_t(q * double(count_ - 1)) + 1;
    std::uint64_t seen = 0;
    for (int i = 0; i < kBins; ++i) {
      seen += bins_[std::size_t(i)];
      if (seen >= want) return std::min(double(i + 1) * kBinUs / 1000.0, maxMs());
    }
    return maxMs();
  }

 private:
  std::array<std::uint32_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};

}  // namespace mapfix::node
