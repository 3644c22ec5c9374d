#pragma once
// Camera effects applied in place to a rendered frame: exposure gain, Gaussian blur, Gaussian
// noise. All integer arithmetic and the simulator's own generator, so the bytes are the same on
// every platform for the same seed.
#include <cstdint>

#include "mapfix/base/image_view.hpp"
#include "mapfix/base/status.hpp"

namespace mapfix {

// Multiplies every grey level by `gain` (> 0), rounding and saturating at 255.
[[nodiscard]] Status applyExposure(ImageU8 image, double gain);

// Approximate Gaussian blur of standard deviation `sigma_px` (0..8): repeated [1 2 1] / 4 binomial
// passes in x and y (n passes have variance n / 2), in place, edges clamped. Needs no buffer.
[[nodiscard]] Status applyBlur(ImageU8 image, double sigma_px);

// Adds zero-mean Gaussian noise of `sigma` grey levels (0..64), saturating, from `seed`.
[[nodiscard]] Status addGaussianNoise(ImageU8 image, double sigma, std::uint64_t seed);

// FNV-1a over the pixels (row by row, ignoring stride padding): the determinism checksum.
std::uint64_t imageChecksum(ConstImageU8 image);

}  // namespace mapfix
