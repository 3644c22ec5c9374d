// Determinism and allocation tests: checksums of the pipeline's outputs on fixed inputs must be the
// same on x86-64, aarch64 and armhf (these tests run under qemu in CI), and a 640x480 real frame is
// processed without one heap allocation.
#include <cstdio>

#include "alloc_counter.hpp"
#include "image_test_support.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;
using mapfix::test::ExtractorFixture;
using mapfix::test::GreyImage;

namespace {

// A scene whose pixels are computed with exact operations only (no libm), so the input itself is
// identical on every target: polygons, then integer LCG noise of +-8 grey levels.
GreyImage fixedScene() {
  using mapfix::test::Polygon;
  std::vector<Polygon> scene = {mapfix::test::rectangle(20.5, 30.5, 140.5, 170.5, 190),
                                Polygon{{{160.3, 40.1}, {290.7, 60.4}, {270.2, 190.9}, {175.5, 150.2}}, 90},
                                mapfix::test::rectangle(60.5, 80.5, 100.5, 120.5, 40),
                                Polygon{{{200.0, 200.0}, {300.0, 205.0}, {230.0, 230.0}}, 230}};
  mapfix::test::RenderOptions o;
  o.background = 120;
  o.supersample = 3;
  o.extra_stride = 5;
  GreyImage img = mapfix::test::renderPolygons(320, 240, scene, o);
  mapfix::test::Lcg rng(42);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const int v = int(img.at(x, y)) + int(rng.next() % 17) - 8;
      img.at(x, y) = std::uint8_t(v < 0 ? 0 : (v > 255 ? 255 : v));
    }
  return img;
}

void printChecksums(const char* what, const ExtractorFixture& fx) {
  std::printf("%s: edges %016llx features %016llx (%zu segments, %zu corners, %zu features)\n", what,
              (unsigned long long)mapfix::test::edgeChecksum(fx.extractor.edges()),
              (unsigned long long)mapfix::test::featureChecksum(fx.extractor), fx.extractor.segments().size(),
              fx.extractor.corners().size(), fx.extractor.features().size());
}

}  // namespace

TEST_CASE("test vectors: the same bytes in give the same features out on every target") {
  const GreyImage img = fixedScene();
  ExtractorFixture fx(img.width, img.height);
  REQUIRE(fx.init_status == Status::kOk);
  REQUIRE(fx.extractor.extract(img.view()) == Status::kOk);
  printChecksums("fixed scene", fx);
  CHECK(fx.extractor.segments().size() >= 12);
  CHECK(mapfix::test::edgeChecksum(fx.extractor.edges()) == 0xfce15e795d8a99e8ull);
  CHECK(mapfix::test::featureChecksum(fx.extractor) == 0xdd1266cbc4f082baull);
}

TEST_CASE("real 640x480 frame: no allocation per frame, repeatable output, test vector") {
  GreyImage img;
  const std::string path = mapfix::test::vispData("mbt/cube/image0000.pgm");
  if (!mapfix::test::readPgm(path, &img)) {
    MESSAGE("skipped: " << path << " not readable (scripts/deps.sh data)");
    return;
  }
  REQUIRE(img.width == 640);
  REQUIRE(img.height == 480);
  ExtractorFixture fx(img.width, img.height);
  REQUIRE(fx.init_status == Status::kOk);
  REQUIRE(fx.extractor.extract(img.view()) == Status::kOk);  // first frame: warm everything up
  const std::uint64_t first = mapfix::test::featureChecksum(fx.extractor);
  std::size_t allocations = 0;
  Status status = Status::kOk;
  {
    mapfix::test::AllocationScope scope;
    for (int i = 0; i < 3; ++i) status = fx.extractor.extract(img.view());
    allocations = scope.count();
  }
  CHECK(status == Status::kOk);
  CHECK(allocations == 0);
  CHECK(mapfix::test::featureChecksum(fx.extractor) == first);  // no state leaks from frame to frame
  CHECK(fx.extractor.segments().size() >= 40);
  printChecksums("cube image0000", fx);
  CHECK(mapfix::test::edgeChecksum(fx.extractor.edges()) == 0xa5f6fa47b149c480ull);
  CHECK(first == 0x2914d70fe86e1a05ull);
}
