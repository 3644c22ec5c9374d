// libFuzzer target for the PGM/PPM codec (core/include/mapfix/imageio/pnm.hpp): any bytes must
// parse or fail with a reason, decode only within the buffers, and re-encode to the same samples.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "mapfix/imageio/pnm.hpp"

namespace {
// Keep each input cheap: the header may claim up to 2^28 samples, the fuzzer need not allocate them.
constexpr std::size_t kMaxFuzzSamples = std::size_t(1) << 20;

template <typename T>
void roundTrip(mapfix::Span<const std::uint8_t> file, const mapfix::PnmInfo& info) {
  std::vector<T> samples(info.sampleCount());
  const char* reason = nullptr;
  if (!mapfix::ok(mapfix::decodePnm(file, info, mapfix::Span<T>(samples), &reason))) {
    if (reason == nullptr) std::abort();
    return;
  }
  std::vector<std::uint8_t> encoded(mapfix::pnmEncodedSizeBound(info));
  std::size_t written = 0;
  if (!mapfix::ok(mapfix::encodePnm(info, mapfix::Span<const T>(samples), mapfix::Span<std::uint8_t>(encoded),
                                    &written))) {
    std::abort();  // decoded samples are always encodable
  }
  mapfix::PnmInfo again;
  std::vector<T> back(info.sampleCount());
  mapfix::Span<const std::uint8_t> enc(encoded.data(), written);
  if (!mapfix::ok(mapfix::parsePnmHeader(enc, &again, &reason)) ||
      !mapfix::ok(mapfix::decodePnm(enc, again, mapfix::Span<T>(back), &reason)) || back != samples) {
    std::abort();
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const mapfix::Span<const std::uint8_t> file(data, size);
  mapfix::PnmInfo info;
  const char* reason = nullptr;
  if (!mapfix::ok(mapfix::parsePnmHeader(file, &info, &reason))) {
    if (reason == nullptr) std::abort();  // every failure names its reason
    return 0;
  }
  if (info.sampleCount() > kMaxFuzzSamples) return 0;
  if (info.bytes_per_sample == 1) {
    roundTrip<std::uint8_t>(file, info);
  } else {
    roundTrip<std::uint16_t>(file, info);
  }
  return 0;
}
