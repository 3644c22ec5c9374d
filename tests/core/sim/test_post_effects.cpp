#include <cmath>
#include <vector>

#include "alloc_counter.hpp"
#include "mapfix/sim/post_effects.hpp"
#include "mapfix/sim/random.hpp"
#include "mapfix/sim/texture.hpp"
#include "mapfix_test.hpp"
#include "sim_test_scene.hpp"

namespace mapfix {
namespace {

TEST_CASE("SimRandom: fixed sequence, unit normal moments") {
  SimRandom a(42), b(42), c(43);
  const std::uint64_t first = a.nextU64();
  CHECK(first == b.nextU64());
  CHECK(first != c.nextU64());
  SimRandom g(7);
  const int n = 200000;
  double sum = 0, sum2 = 0, sum4 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = g.gaussian();
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  CHECK(std::abs(mean) < 0.01);
  CHECK(std::abs(var - 1.0) < 0.01);
  CHECK(std::abs(sum4 / n - 2.9) < 0.1);  // Irwin-Hall(12) kurtosis is 2.9 (a normal's is 3)
  double u_sum = 0;
  for (int i = 0; i < n; ++i) u_sum += g.uniform01();
  CHECK(std::abs(u_sum / n - 0.5) < 0.005);
}

TEST_CASE("noise has the requested sigma and is reproducible from its seed") {
  std::vector<std::uint8_t> a(200 * 100, 128), b(a);
  REQUIRE(addGaussianNoise(ImageU8(a.data(), 200, 100), 5.0, 11) == Status::kOk);
  REQUIRE(addGaussianNoise(ImageU8(b.data(), 200, 100), 5.0, 11) == Status::kOk);
  CHECK(a == b);
  double sum = 0, sum2 = 0;
  for (std::uint8_t p : a) {
    sum += p - 128.0;
    sum2 += (p - 128.0) * (p - 128.0);
  }
  const double n = double(a.size());
  CHECK(std::abs(sum / n) < 0.1);
  // Rounding to integers adds 1/12 to the variance.
  CHECK(std::sqrt(sum2 / n - 1.0 / 12.0) == doctest::Approx(5.0).epsilon(0.03));
  CHECK(addGaussianNoise(ImageU8(a.data(), 200, 100), -1.0, 1) == Status::kInvalidArgument);
}

TEST_CASE("exposure scales and saturates") {
  std::vector<std::uint8_t> px = {0, 10, 100, 200};
  REQUIRE(applyExposure(ImageU8(px.data(), 4, 1), 1.5) == Status::kOk);
  CHECK(px == std::vector<std::uint8_t>{0, 15, 150, 255});
  CHECK(applyExposure(ImageU8(px.data(), 4, 1), 0.0) == Status::kInvalidArgument);
}

TEST_CASE("blur keeps flat images flat and spreads a step by about sigma") {
  const int w = 64, h = 8;
  std::vector<std::uint8_t> flat(w * h, 77);
  REQUIRE(applyBlur(ImageU8(flat.data(), w, h), 2.0) == Status::kOk);
  CHECK(flat == std::vector<std::uint8_t>(w * h, 77));
  std::vector<std::uint8_t> step(w * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) step[std::size_t(y * w + x)] = x < 32 ? 0 : 200;
  REQUIRE(applyBlur(ImageU8(step.data(), w, h), 2.0) == Status::kOk);  // 8 passes, sigma exactly 2
  // The step is at x = 31.5: columns 30 and 34 are 0.75 and 1.25 sigma from it, where a Gaussian
  // blur gives Phi(-0.75) = 0.227 and Phi(1.25) = 0.894 of the step.
  const std::uint8_t* row = step.data() + 4 * w;
  CHECK(std::abs(row[30] - 0.227 * 200) < 3);
  CHECK(std::abs(row[34] - 0.894 * 200) < 3);
  CHECK(row[20] == 0);
  CHECK(applyBlur(ImageU8(step.data(), w, h), 9.0) == Status::kInvalidArgument);
}

TEST_CASE("textures stay inside their contrast and differ between kinds") {
  Material m;
  m.contrast = 50;
  int distinct = 0;
  for (TextureKind kind : {TextureKind::kNoise, TextureKind::kStripes, TextureKind::kTiles}) {
    m.texture = kind;
    std::int32_t lo = 1000, hi = -1000;
    for (std::int64_t a = -2000; a < 2000; a += 37) {
      for (std::int64_t b = -2000; b < 2000; b += 41) {
        const std::int32_t t = textureOffset(m, a, b);
        lo = t < lo ? t : lo;
        hi = t > hi ? t : hi;
      }
    }
    CHECK(lo >= -50);
    CHECK(hi <= 50);
    distinct += hi - lo > 20;
  }
  CHECK(distinct == 3);
  m.texture = TextureKind::kNone;
  CHECK(textureOffset(m, 123, 456) == 0);
}

}  // namespace
}  // namespace mapfix
