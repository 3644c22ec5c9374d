#include "mapfix/sim/texture.hpp"

#include "mapfix/sim/random.hpp"

namespace mapfix {
namespace {

// Floor division by 256 and the remainder in [0, 256), also for negative coordinates.
std::int32_t cellOf(std::int64_t q8) { return std::int32_t(q8 >> 8); }  // arithmetic shift == floor
std::int32_t fracOf(std::int64_t q8) { return std::int32_t(q8 & 255); }

// Hash of a lattice corner mapped to [-256, 256].
std::int32_t corner(std::uint32_t seed, std::int32_t a, std::int32_t b) {
  return std::int32_t(SimRandom::hash3(seed, a, b) >> 23) - 256;
}

std::int32_t valueNoise(std::uint32_t seed, std::int64_t a_q8, std::int64_t b_q8) {
  const std::int32_t ca = cellOf(a_q8), cb = cellOf(b_q8);
  const std::int32_t fa = fracOf(a_q8), fb = fracOf(b_q8);
  const std::int32_t v00 = corner(seed, ca, cb), v10 = corner(seed, ca + 1, cb);
  const std::int32_t v01 = corner(seed, ca, cb + 1), v11 = corner(seed, ca + 1, cb + 1);
  const std::int32_t top = v00 * (256 - fa) + v10 * fa;  // [-65536, 65536]
  const std::int32_t bottom = v01 * (256 - fa) + v11 * fa;
  return (top * (256 - fb) + bottom * fb) >> 16;  // back to [-256, 256]
}

std::int32_t stripes(std::int64_t a_q8) { return (cellOf(a_q8) & 1) ? 256 : -256; }

std::int32_t tiles(std::uint32_t seed, std::int64_t a_q8, std::int64_t b_q8) {
  // Grout lines 1/16 of a tile wide, much darker than any tile.
  constexpr std::int32_t kGrout = 16;
  if (fracOf(a_q8) < kGrout || fracOf(b_q8) < kGrout) return -256;
  return corner(seed, cellOf(a_q8), cellOf(b_q8)) / 2 + 64;
}

}  // namespace

std::int32_t textureOffset(const Material& material, std::int64_t a_q8, std::int64_t b_q8) {
  std::int32_t unit = 0;  // in [-256, 256]
  switch (material.texture) {
    case TextureKind::kNone: return 0;
    case TextureKind::kNoise: unit = valueNoise(material.seed, a_q8, b_q8); break;
    case TextureKind::kStripes: unit = stripes(a_q8); break;
    case TextureKind::kTiles: unit = tiles(material.seed, a_q8, b_q8); break;
  }
  return (unit * std::int32_t(material.contrast)) / 256;
}

}  // namespace mapfix
