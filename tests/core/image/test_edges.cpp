// Canny stage on small hand-made images: the fused blur+Sobel against a naive reference, NMS and
// hysteresis on steps, flat and degenerate frames, odd strides, sub-pixel offsets.
#include <cstdlib>
#include <vector>

#include "image_test_support.hpp"
#include "mapfix/image/edge_detector.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;
using mapfix::test::GreyImage;

namespace {

struct Detector {
  std::vector<std::uint8_t> memory;
  Arena arena;
  EdgeDetector detector;
  Status init_status;
  Detector(int w, int h, const CannyConfig& c = CannyConfig())
      : memory(EdgeDetector::requiredBytes(w, h)), arena(memory.data(), memory.size()),
        init_status(detector.init(c, w, h, arena)) {}
};

int edgePixels(const EdgeDetector& d) {
  int n = 0;
  for (int y = 0; y < d.height(); ++y)
    for (int x = 0; x < d.width(); ++x) n += (d.edgeMap().at(x, y) & edge_code::kMask) == edge_code::kEdge;
  return n;
}

// Reference: binomial blur of the replicated-border image kept exact (no rounding), then a 3x3
// Sobel; L1 magnitude in the detector's Q4 Sobel units.
int referenceMagnitude(const GreyImage& img, int radius, int x, int y) {
  static const int kBlur[3][5] = {{1, 0, 0, 0, 0}, {1, 2, 1, 0, 0}, {1, 4, 6, 4, 1}};
  const int taps = 2 * radius + 1, norm = radius == 0 ? 1 : (radius == 1 ? 16 : 256);
  auto clampi = [](int v, int n) { return v < 0 ? 0 : (v >= n ? n - 1 : v); };
  auto blurred = [&](int bx, int by) {  // x norm
    long s = 0;
    for (int j = 0; j < taps; ++j)
      for (int i = 0; i < taps; ++i)
        s += long(kBlur[radius][i]) * kBlur[radius][j] *
             const_cast<GreyImage&>(img).at(clampi(bx + i - radius, img.width), clampi(by + j - radius, img.height));
    return s;
  };
  long gx = 0, gy = 0;
  static const int kSmooth[3] = {1, 2, 1};
  for (int k = -1; k <= 1; ++k) {
    gx += kSmooth[k + 1] * (blurred(x + 1, y + k) - blurred(x - 1, y + k));
    gy += kSmooth[k + 1] * (blurred(x + k, y + 1) - blurred(x + k, y - 1));
  }
  // Q4: 16 / norm, with the detector's floor for radius 2 (raw >> 4 per component).
  auto q4 = [&](long g) { return radius == 2 ? int(g >> 4) : int(g * 16 / norm); };
  return std::abs(q4(gx)) + std::abs(q4(gy));
}

}  // namespace

TEST_CASE("fused blur + Sobel equals blur then Sobel, every radius, at every pixel") {
  GreyImage img(23, 17, 0);
  mapfix::test::Lcg rng(7);
  for (auto& p : img.pixels) p = std::uint8_t(rng.next() & 0xff);
  for (int radius = 0; radius <= 2; ++radius) {
    CannyConfig c;
    c.blur_radius = radius;
    Detector d(img.width, img.height, c);
    REQUIRE(d.init_status == Status::kOk);
    REQUIRE(d.detector.detect(img.view()) == Status::kOk);
    int mismatches = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) mismatches += d.detector.magnitude().at(x, y) != referenceMagnitude(img, radius, x, y);
    CHECK(mismatches == 0);
  }
}

// The gradient pass gives flat 32-pixel chunks zeros without the kernel arithmetic and leaves their
// gx / gy unwritten: a single bright dot at every column around the chunk boundaries (32, 64) must
// still give the reference magnitude everywhere, and detectors that ran on noise or on the previous
// dot before must give the same edge codes and magnitudes as a fresh one (chunks that turn flat are
// cleared, chunks that stay flat keep their zeros, stale gradients never reach NMS).
TEST_CASE("flat-chunk skipping: dots across chunk boundaries match the reference, no stale gradients") {
  GreyImage noise(80, 12, 0);
  mapfix::test::Lcg rng(11);
  for (auto& p : noise.pixels) p = std::uint8_t(rng.next() & 0xff);
  for (int radius = 0; radius <= 2; ++radius) {
    CannyConfig c;
    c.blur_radius = radius;
    c.low_threshold = 2;
    c.high_threshold = 4;
    int mismatches = 0, code_mismatches = 0, edge_pixels = 0;
    Detector sequential(80, 12, c);  // sees every dot in turn
    for (int dot_x = 24; dot_x < 72; ++dot_x) {
      if (dot_x == 42) dot_x = 56;  // only the columns near the boundaries
      GreyImage img(80, 12, 90);
      img.at(dot_x, 5) = 250;
      Detector fresh(img.width, img.height, c), reused(img.width, img.height, c);
      REQUIRE(reused.detector.detect(noise.view()) == Status::kOk);
      REQUIRE(fresh.detector.detect(img.view()) == Status::kOk);
      REQUIRE(reused.detector.detect(img.view()) == Status::kOk);
      REQUIRE(sequential.detector.detect(img.view()) == Status::kOk);
      edge_pixels += edgePixels(fresh.detector);
      for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
          mismatches += fresh.detector.magnitude().at(x, y) != referenceMagnitude(img, radius, x, y);
          const std::uint8_t code = fresh.detector.edgeMap().at(x, y);
          code_mismatches += code != reused.detector.edgeMap().at(x, y);
          code_mismatches += code != sequential.detector.edgeMap().at(x, y);
          mismatches += fresh.detector.magnitude().at(x, y) != sequential.detector.magnitude().at(x, y);
        }
    }
    CHECK(mismatches == 0);
    CHECK(code_mismatches == 0);
    CHECK(edge_pixels > 0);
  }
}

// The tracer skips chunks that liveChunks() says hold only zero codes: that must hold for every chunk,
// in a detector fed frame after frame (noise, then dots, then noise again), and the flags must not be
// all set (they would save nothing).
TEST_CASE("liveChunks: every non-zero code lies in a live chunk, frame after frame") {
  GreyImage noise(100, 14, 0);  // 3 full chunks and a 4-pixel tail
  mapfix::test::Lcg rng(5);
  for (auto& p : noise.pixels) p = std::uint8_t(rng.next() & 0xff);
  Detector d(noise.width, noise.height);
  int stale = 0, live = 0, dead = 0;
  for (int frame = 0; frame < 6; ++frame) {
    GreyImage img(noise.width, noise.height, 90);
    img.at(30 + 7 * frame, 3 + frame) = 250;
    REQUIRE(d.detector.detect(frame == 3 ? noise.view() : img.view()) == Status::kOk);
    for (int y = 0; y < img.height; ++y) {
      const std::uint8_t* flags = d.detector.liveChunks(y);
      for (int c = 0; c < img.width / EdgeDetector::kCodeChunk; ++c) {
        (flags[c] != 0 ? live : dead) += 1;
        for (int x = c * EdgeDetector::kCodeChunk; x < (c + 1) * EdgeDetector::kCodeChunk; ++x)
          stale += flags[c] == 0 && d.detector.edgeMap().at(x, y) != 0;
      }
    }
  }
  CHECK(stale == 0);
  CHECK(live > 0);
  CHECK(dead > 0);
}

TEST_CASE("a vertical step edge gives one straight column of edge pixels with a half-pixel offset") {
  GreyImage img(32, 24, 40);
  for (int y = 0; y < 24; ++y)
    for (int x = 16; x < 32; ++x) img.at(x, y) = 200;  // the step lies between columns 15 and 16
  Detector d(32, 24);
  REQUIRE(d.detector.detect(img.view()) == Status::kOk);
  int in_column = 0, elsewhere = 0;
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 32; ++x) {
      const bool e = (d.detector.edgeMap().at(x, y) & edge_code::kMask) == edge_code::kEdge;
      (x == 15 ? in_column : elsewhere) += e;
    }
  CHECK(in_column == 24);
  CHECK(elsewhere == 0);
  CHECK(d.detector.edgeCount() == 24);
  CHECK(edgeSector(d.detector.edgeMap().at(15, 10)) == EdgeSector::kHorizontal);
  CHECK(subpixelOffsetQ8(d.detector.magnitude(), 15, 10, EdgeSector::kHorizontal) == 128);  // x = 15.5
}

// subpixelOffsetQ8 divides in double; its truncation must equal the integer division it replaced for
// every magnitude triple a real frame can give (0..32640 in Q4): the extremes, then 400k random
// triples (kept small for the qemu and sanitizer runs; 2 million also passed).
TEST_CASE("sub-pixel offset: the double division truncates exactly as integer division") {
  auto integerOffset = [](int a, int m, int b) {
    const int curvature = a - 2 * m + b;
    if (curvature >= 0) return 0;
    const int off = 128 * (a - b) / curvature;
    return off < -128 ? -128 : (off > 128 ? 128 : off);
  };
  std::int16_t mag[3];
  const ImageView<const std::int16_t> view(mag, 3, 1);
  auto doubleOffset = [&](int a, int m, int b) {
    mag[0] = std::int16_t(a);
    mag[1] = std::int16_t(m);
    mag[2] = std::int16_t(b);
    return subpixelOffsetQ8(view, 1, 0, EdgeSector::kHorizontal);
  };
  const int extremes[] = {0, 1, 2, 127, 128, 129, 255, 256, 16319, 16320, 16321, 32639, 32640};
  int mismatches = 0;
  for (int a : extremes)
    for (int m : extremes)
      for (int b : extremes) mismatches += integerOffset(a, m, b) != doubleOffset(a, m, b);
  std::uint32_t state = 12345u;
  auto next = [&state]() { return int((state = state * 1664525u + 1013904223u) >> 8) % 32641; };
  int inside = 0;  // triples whose offset is strictly inside (-128, 128): the division decides them
  for (int i = 0; i < 400000; ++i) {
    const int m = next(), a = next() % (m + 1), b = next() % (m + 1);  // m is the maximum
    const int expected = integerOffset(a, m, b);
    inside += expected > -128 && expected < 128;
    mismatches += expected != doubleOffset(a, m, b);
  }
  CHECK(mismatches == 0);
  CHECK(inside > 200000);
}

TEST_CASE("hysteresis keeps weak pixels connected to strong ones and drops isolated weak ones") {
  GreyImage img(40, 20, 100);
  for (int y = 0; y < 20; ++y)
    for (int x = 20; x < 40; ++x) img.at(x, y) = y < 10 ? 160 : 118;  // strong top half, weak bottom
  for (int y = 5; y < 15; ++y) img.at(5, y) = 118;                     // an isolated weak line
  CannyConfig c;
  c.blur_radius = 0;
  c.low_threshold = 40;
  c.high_threshold = 120;
  Detector d(40, 20, c);
  REQUIRE(d.detector.detect(img.view()) == Status::kOk);
  int right = 0, left = 0;
  for (int y = 0; y < 20; ++y) {
    const bool near_junction = y >= 8 && y < 12;  // the horizontal step between the halves bends NMS there
    right += !near_junction && (d.detector.edgeMap().at(19, y) & edge_code::kMask) == edge_code::kEdge;
    for (int x = 2; x < 10; ++x) left += (d.detector.edgeMap().at(x, y) & edge_code::kMask) == edge_code::kEdge;
  }
  CHECK(right == 16);  // the weak half grew from the strong half
  CHECK(left == 0);
}

TEST_CASE("flat, noise-only and degenerate frames") {
  SUBCASE("all black and all white") {
    for (std::uint8_t v : {std::uint8_t(0), std::uint8_t(255)}) {
      GreyImage img(31, 9, v);
      Detector d(31, 9);
      REQUIRE(d.detector.detect(img.view()) == Status::kOk);
      CHECK(edgePixels(d.detector) == 0);
    }
  }
  SUBCASE("1x1") {
    GreyImage img(1, 1, 200);
    Detector d(1, 1);
    REQUIRE(d.init_status == Status::kOk);
    CHECK(d.detector.detect(img.view()) == Status::kOk);
    CHECK(edgePixels(d.detector) == 0);
  }
  SUBCASE("low-amplitude noise stays below the thresholds") {
    GreyImage img(64, 48, 128);
    mapfix::test::Lcg rng(3);
    for (auto& p : img.pixels) p = std::uint8_t(118 + rng.next() % 21);  // +-10 grey levels uniform
    Detector d(64, 48);
    REQUIRE(d.detector.detect(img.view()) == Status::kOk);
    CHECK(edgePixels(d.detector) <= 10);
  }
  SUBCASE("wrong sizes and bad configurations are refused") {
    GreyImage img(8, 8, 0);
    Detector d(9, 8);
    CHECK(d.detector.detect(img.view()) == Status::kInvalidArgument);
    CannyConfig bad;
    bad.low_threshold = 90;
    bad.high_threshold = 50;
    CHECK(Detector(8, 8, bad).init_status == Status::kInvalidArgument);
    CHECK(Detector(0, 8).init_status == Status::kInvalidArgument);
    EdgeDetector uninitialized;
    CHECK(uninitialized.detect(img.view()) == Status::kInvalidArgument);
  }
  SUBCASE("an arena too small is reported") {
    std::vector<std::uint8_t> memory(EdgeDetector::requiredBytes(64, 48) / 2);
    Arena arena(memory.data(), memory.size());
    EdgeDetector d;
    CHECK(d.init(CannyConfig(), 64, 48, arena) == Status::kCapacityExceeded);
  }
}

TEST_CASE("odd strides give the same edges as packed rows") {
  std::vector<mapfix::test::Polygon> scene = {mapfix::test::rectangle(5.5, 4.5, 30.5, 20.5, 200)};
  mapfix::test::RenderOptions packed, padded;
  padded.extra_stride = 7;
  const GreyImage a = mapfix::test::renderPolygons(37, 27, scene, packed);
  const GreyImage b = mapfix::test::renderPolygons(37, 27, scene, padded);
  Detector da(37, 27), db(37, 27);
  REQUIRE(da.detector.detect(a.view()) == Status::kOk);
  REQUIRE(db.detector.detect(b.view()) == Status::kOk);
  CHECK(edgePixels(da.detector) > 60);
  CHECK(mapfix::test::edgeChecksum(da.detector) == mapfix::test::edgeChecksum(db.detector));
}

// The per-pixel loops take their points from EdgePointReader (steps precomputed as buffer offsets): every
// edge pixel of a noisy frame, all four sectors, must give what subpixelOffsetQ8 and sectorStep give.
TEST_CASE("EdgePointReader gives subpixelOffsetQ8's point at every edge pixel") {
  GreyImage img(67, 41, 0);
  mapfix::test::Lcg rng(23);
  for (auto& p : img.pixels) p = std::uint8_t(rng.next() & 0xff);
  CannyConfig c;
  c.low_threshold = 10;
  c.high_threshold = 20;
  Detector d(img.width, img.height, c);
  REQUIRE(d.detector.detect(img.view()) == Status::kOk);
  const EdgePointReader reader(d.detector);
  int mismatches = 0, points = 0, sectors[4] = {0, 0, 0, 0};
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t code = d.detector.edgeMap().at(x, y);
      if ((code & edge_code::kMask) != edge_code::kEdge) continue;
      int dx, dy;
      sectorStep(edgeSector(code), &dx, &dy);
      const int off = subpixelOffsetQ8(d.detector.magnitude(), x, y, edgeSector(code));
      std::int64_t xq, yq;
      reader.pointQ8(x, y, &xq, &yq);
      mismatches += xq != std::int64_t(x) * 256 + off * dx || yq != std::int64_t(y) * 256 + off * dy;
      ++points;
      ++sectors[int(edgeSector(code))];
    }
  CHECK(mismatches == 0);
  CHECK(points > 200);
  for (int n : sectors) CHECK(n > 0);
}
