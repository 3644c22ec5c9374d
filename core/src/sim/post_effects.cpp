#include "mapfix/sim/post_effects.hpp"

#include <cmath>

#include "mapfix/sim/random.hpp"

namespace mapfix {
namespace {

std::uint8_t saturate(std::int64_t v) { return std::uint8_t(v < 0 ? 0 : (v > 255 ? 255 : v)); }

// One in-place [1 2 1] / 4 pass over n samples `step` apart; the end samples repeat themselves.
void binomialPass(std::uint8_t* p, int n, std::ptrdiff_t step) {
  if (n < 2) return;
  std::int32_t prev = p[0];
  for (int i = 0; i < n; ++i) {
    const std::int32_t cur = p[i * step];
    const std::int32_t next = p[(i + 1 < n ? i + 1 : i) * step];
    p[i * step] = std::uint8_t((prev + 2 * cur + next + 2) >> 2);
    prev = cur;
  }
}

}  // namespace

Status applyExposure(ImageU8 image, double gain) {
  if (!image.valid() || !(gain > 0) || !(gain < 256)) return Status::kInvalidArgument;
  const std::int64_t gain_q16 = std::int64_t(std::floor(gain * 65536.0 + 0.5));
  for (int y = 0; y < image.height; ++y) {
    std::uint8_t* row = image.row(y);
    for (int x = 0; x < image.width; ++x) row[x] = saturate((row[x] * gain_q16 + 32768) >> 16);
  }
  return Status::kOk;
}

Status applyBlur(ImageU8 image, double sigma_px) {
  if (!image.valid() || !(sigma_px >= 0) || !(sigma_px <= 8)) return Status::kInvalidArgument;
  const int passes = int(std::floor(2.0 * sigma_px * sigma_px + 0.5));
  for (int k = 0; k < passes; ++k) {
    for (int y = 0; y < image.height; ++y) binomialPass(image.row(y), image.width, 1);
    for (int x = 0; x < image.width; ++x) binomialPass(image.data + x, image.height, image.stride);
  }
  return Status::kOk;
}

Status addGaussianNoise(ImageU8 image, double sigma, std::uint64_t seed) {
  if (!image.valid() || !(sigma >= 0) || !(sigma <= 64)) return Status::kInvalidArgument;
  SimRandom random(seed);
  // Noise in grey levels = gaussianSum12 / 65536 * sigma; sigma in 8.8 fixed point.
  const std::int64_t sigma_q8 = std::int64_t(std::floor(sigma * 256.0 + 0.5));
  for (int y = 0; y < image.height; ++y) {
    std::uint8_t* row = image.row(y);
    for (int x = 0; x < image.width; ++x) {
      const std::int64_t n_q24 = std::int64_t(random.gaussianSum12()) * sigma_q8;
      const std::int64_t rounded = (n_q24 + (std::int64_t(1) << 23)) >> 24;  // floor(n + 0.5)
      row[x] = saturate(row[x] + rounded);
    }
  }
  return Status::kOk;
}

std::uint64_t imageChecksum(ConstImageU8 image) {
  std::uint64_t h = 1469598103934665603ull;
  for (int y = 0; y < image.height; ++y) {
    const std::uint8_t* row = image.row(y);
    for (int x = 0; x < image.width; ++x) {
      h ^= row[x];
      h *= 1099511628211ull;
    }
  }
  return h;
}

}  // namespace mapfix
