#pragma once
// The simulator's own seeded generator: splitmix64 seeding a xoshiro256** state. std::
// distributions are implementation-defined (libstdc++ and libc++ give different normals from the
// same engine), so every random number the simulator uses comes from here, with integer or
// add-only float math that gives the same values on x86-64, aarch64 and armhf.
#include <cstdint>

namespace mapfix {

class SimRandom {
 public:
  explicit SimRandom(std::uint64_t seed = 1) { reseed(seed); }

  void reseed(std::uint64_t seed) {
    std::uint64_t x = seed;
    for (std::uint64_t& s : s_) s = splitMix64(x);
  }

  std::uint64_t nextU64() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits (exact: a power-of-two scale).
  double uniform01() { return double(nextU64() >> 11) * (1.0 / 9007199254740992.0); }

  // Standard normal approximated by the Irwin-Hall sum of 12 uniforms (exact integer sum, then one
  // power-of-two scale): unit variance, bounded at +-6 sigma, identical bits on every platform.
  double gaussian() { return double(gaussianSum12()) * (1.0 / 65536.0); }

  // The same normal in 16.16 fixed point, for integer image code.
  std::int32_t gaussianSum12() {
    std::int64_t sum = 0;
    for (int i = 0; i < 3; ++i) {
      const std::uint64_t r = nextU64();
      sum += std::int64_t(r & 0xFFFF) + std::int64_t((r >> 16) & 0xFFFF) + std::int64_t((r >> 32) & 0xFFFF) +
             std::int64_t(r >> 48);
    }
    // Twelve 16-bit uniforms have mean 12 * 32767.5 = 393210; each unit is 1/65536 of a sigma.
    return std::int32_t(sum - 393210);
  }

  // A stateless hash of a seed and integer coordinates (procedural textures).
  static std::uint32_t hash3(std::uint32_t seed, std::int32_t a, std::int32_t b) {
    std::uint64_t x = (std::uint64_t(seed) << 32) ^ (std::uint64_t(std::uint32_t(a)) * 0x9E3779B97F4A7C15ull) ^
                      (std::uint64_t(std::uint32_t(b)) * 0xC2B2AE3D27D4EB4Full);
    return std::uint32_t(splitMix64(x) >> 32);
  }

  static std::uint64_t splitMix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace mapfix
