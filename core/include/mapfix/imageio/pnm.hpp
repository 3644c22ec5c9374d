#pragma once
// Netpbm grey and colour images (PGM P2/P5, PPM P3/P6) from and into caller buffers, no heap.
// Decoding is two-step so the caller can size its buffer: parsePnmHeader() reports width, height,
// channels and sample size; decodePnm() then fills samples row-major, channels interleaved, no
// padding. maxval <= 255 gives 8-bit samples, maxval <= 65535 16-bit ones (stored big-endian in
// the file, native uint16 in memory). Sample values are kept as stored (not rescaled to maxval).
//
// Malformed input (truncated, bad magic or maxval, sizes that overflow, samples above maxval,
// junk in numbers) yields Status::kParseError and `reason` points at a static string; no input
// can make these functions read or write out of bounds (tests/fuzz/fuzz_pnm.cpp).
#include <cstddef>
#include <cstdint>

#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"

namespace mapfix {

enum class PnmFormat : std::uint8_t { kP2 = 2, kP3 = 3, kP5 = 5, kP6 = 6 };

struct PnmInfo {
  PnmFormat format = PnmFormat::kP5;
  std::int32_t width = 0, height = 0;
  std::int32_t channels = 1;          // 1 (PGM) or 3 (PPM)
  std::int32_t bytes_per_sample = 1;  // 1 or 2
  std::uint32_t maxval = 255;
  std::size_t raster_offset = 0;  // first raster byte in the file

  bool ascii() const { return format == PnmFormat::kP2 || format == PnmFormat::kP3; }
  std::size_t sampleCount() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
           static_cast<std::size_t>(channels);
  }
};

// Largest accepted image: 2^15 pixels a side and 2^28 samples, so every size fits size_t on
// 32-bit targets and no product can overflow.
constexpr std::int32_t kPnmMaxSide = 1 << 15;
constexpr std::size_t kPnmMaxSamples = std::size_t(1) << 28;

[[nodiscard]] Status parsePnmHeader(Span<const std::uint8_t> file, PnmInfo* info, const char** reason);

// `samples` must hold info.sampleCount() values of the header's sample size.
[[nodiscard]] Status decodePnm(Span<const std::uint8_t> file, const PnmInfo& info, Span<std::uint8_t> samples,
                               const char** reason);
[[nodiscard]] Status decodePnm(Span<const std::uint8_t> file, const PnmInfo& info,
                               Span<std::uint16_t> samples, const char** reason);

// Bytes encodePnm() may need for an image described by `info` (header + raster; ASCII counts
// 6 bytes per sample).
std::size_t pnmEncodedSizeBound(const PnmInfo& info);

// Writes a header (format, width, height, channels and maxval from `info`; maxval decides the
// sample size) and the samples; kCapacityExceeded if `out` is too small, kInvalidArgument if
// `info` is inconsistent or a sample exceeds maxval. `written` receives the byte count.
[[nodiscard]] Status encodePnm(const PnmInfo& info, Span<const std::uint8_t> samples, Span<std::uint8_t> out,
                               std::size_t* written);
[[nodiscard]] Status encodePnm(const PnmInfo& info, Span<const std::uint16_t> samples, Span<std::uint8_t> out,
                               std::size_t* written);

}  // namespace mapfix
