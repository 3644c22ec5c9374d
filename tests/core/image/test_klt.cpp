// Pyramidal Lucas-Kanade on synthetic textured images with a known sub-pixel shift.
#include <algorithm>
#include <cmath>
#include <vector>

#include "alloc_counter.hpp"
#include "image_test_support.hpp"
#include "mapfix/image/klt.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

constexpr int kW = 160, kH = 120;

// A smooth texture (sum of sinusoids of 20-50 px periods, so bilinear interpolation biases a
// track by only a few hundredths of a pixel) sampled at (x - dx, y - dy): the content moves by
// +(dx, dy).
test::GreyImage texture(double dx, double dy) {
  test::GreyImage img(kW, kH, 0);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const double u = x - dx, v = y - dy;
      const double g = 128 + 50 * std::sin(0.21 * u + 0.7) * std::cos(0.17 * v) + 40 * std::sin(0.13 * u - 0.23 * v) +
                       25 * std::cos(0.27 * v + 0.09 * u + 1.3);
      img.at(x, y) = std::uint8_t(std::lround(std::clamp(g, 0.0, 255.0)));
    }
  }
  return img;
}

struct KltFixture {
  explicit KltFixture(const KltConfig& c = KltConfig()) : config(c), memory(KltTracker::requiredBytes(c, kW, kH)) {
    Arena arena(memory.data(), memory.size());
    REQUIRE(ok(klt.init(config, kW, kH, arena)));
  }
  KltConfig config;
  std::vector<std::uint8_t> memory;
  KltTracker klt;
};

KltConfig smoothTextureConfig() {
  KltConfig c;
  c.min_eigen = 5.0;  // this texture's gradients are gentle (about 3 grey levels per pixel)
  return c;
}

}  // namespace

TEST_CASE("KLT recovers a known sub-pixel shift of a textured image") {
  KltFixture fx(smoothTextureConfig());
  const test::GreyImage a = texture(0, 0), b = texture(2.35, -1.6);
  fx.klt.setFrame(a.view());
  CHECK_FALSE(fx.klt.hasPrevious());
  fx.klt.setFrame(b.view());
  REQUIRE(fx.klt.hasPrevious());
  int tracked = 0;
  double worst = 0, sum = 0;
  std::size_t allocations = 0;
  {
    test::AllocationScope scope;
    for (int y = 30; y <= 90; y += 15) {
      for (int x = 30; x <= 130; x += 20) {
        KltTrack t;
        const Eigen::Vector2d p(x, y);
        if (!fx.klt.track(p, p, &t)) continue;  // no guess: the pyramid finds the motion
        ++tracked;
        const double e = (t.uv - p - Eigen::Vector2d(2.35, -1.6)).norm();
        worst = std::max(worst, e);
        sum += e;
      }
    }
    allocations = scope.count();
  }
  CHECK(tracked >= 20);  // of 30; the others are refused as too flat
  CHECK(sum / tracked < 0.05);
  CHECK(worst < 0.1);
  CHECK(allocations == 0);
}

TEST_CASE("KLT with a guess follows a shift larger than the pyramid reaches") {
  KltConfig c = smoothTextureConfig();
  c.levels = 1;  // no pyramid: only the guess brings the window within reach
  KltFixture fx(c);
  const test::GreyImage a = texture(0, 0), b = texture(11.4, 7.2);
  fx.klt.setFrame(a.view());
  fx.klt.setFrame(b.view());
  const Eigen::Vector2d p(70, 75);  // a well textured window
  KltTrack t;
  REQUIRE(fx.klt.track(p, p + Eigen::Vector2d(11, 7), &t));
  CHECK((t.uv - p - Eigen::Vector2d(11.4, 7.2)).norm() < 0.1);
}

TEST_CASE("KLT refuses flat windows, and points whose content changed") {
  KltFixture fx(smoothTextureConfig());
  test::GreyImage a = texture(0, 0);
  // A flat square and a square whose content is replaced in the second frame.
  for (int y = 20; y < 50; ++y) {
    for (int x = 20; x < 50; ++x) a.at(x, y) = 100;
  }
  test::GreyImage b = a;
  for (int y = 60; y < 100; ++y) {
    for (int x = 100; x < 140; ++x) b.at(x, y) = std::uint8_t(255 - a.at(x, y));
  }
  fx.klt.setFrame(a.view());
  fx.klt.setFrame(b.view());
  KltTrack t;
  CHECK_FALSE(fx.klt.track(Eigen::Vector2d(35, 35), Eigen::Vector2d(35, 35), &t));
  CHECK_FALSE(fx.klt.track(Eigen::Vector2d(120, 80), Eigen::Vector2d(120, 80), &t));
  CHECK(fx.klt.track(Eigen::Vector2d(80, 80), Eigen::Vector2d(80, 80), &t));  // unchanged texture
  CHECK(t.fb_error_px < 0.05);
}

TEST_CASE("Shi-Tomasi scores a corner above an edge and a flat patch") {
  test::GreyImage img(40, 40, 50);
  for (int y = 20; y < 40; ++y) {
    for (int x = 20; x < 40; ++x) img.at(x, y) = 200;  // a corner at (20, 20)
  }
  const float corner = shiTomasiScore(img.view(), 20, 20, 1);
  const float edge = shiTomasiScore(img.view(), 20, 30, 1);
  const float flat = shiTomasiScore(img.view(), 8, 8, 1);
  CHECK(corner > 100.0f);
  CHECK(edge < 1e-3f);
  CHECK(flat == 0.0f);
}

TEST_CASE("pyramid levels are the [1 2 1] blur of the level below at every other pixel, borders clamped") {
  std::uint32_t state = 12345u;
  for (const int w : {1, 2, 3, 5, 16, 33}) {
    for (const int h : {1, 2, 5, 20}) {
      test::GreyImage img(w, h, 0);
      for (std::uint8_t& p : img.pixels) p = std::uint8_t((state = state * 1664525u + 1013904223u) >> 24);
      std::vector<std::uint8_t> memory(ImagePyramid::requiredBytes(w, h, 3));
      Arena arena(memory.data(), memory.size());
      ImagePyramid pyramid;
      REQUIRE(ok(pyramid.init(w, h, 3, arena)));
      pyramid.build(img.view());
      int wrong = 0;
      for (int l = 1; l < 3; ++l) {
        const ConstImageU8 s = pyramid.level(l - 1), d = pyramid.level(l);
        CHECK(d.width == (s.width + 1) / 2);
        const auto at = [&](int x, int y) { return int(s.at(std::clamp(x, 0, s.width - 1), std::clamp(y, 0, s.height - 1))); };
        for (int y = 0; y < d.height; ++y) {
          for (int x = 0; x < d.width; ++x) {
            int sum = 0;
            for (int j = -1; j <= 1; ++j) {
              for (int i = -1; i <= 1; ++i) sum += (2 - std::abs(i)) * (2 - std::abs(j)) * at(2 * x + i, 2 * y + j);
            }
            wrong += d.at(x, y) == std::uint8_t((sum + 8) >> 4) ? 0 : 1;
          }
        }
      }
      CHECK(wrong == 0);
    }
  }
}
