#include <cmath>

#include "alloc_counter.hpp"
#include "mapfix/sim/post_effects.hpp"
#include "mapfix/sim/rasterizer.hpp"
#include "mapfix_test.hpp"
#include "sim_test_scene.hpp"

using mapfix::test::flatLight;
using mapfix::test::RasterHarness;
using mapfix::test::smallCamera;
using mapfix::test::TinyScene;

namespace mapfix {
namespace {

RasterConfig configFor(const Intrinsics& k, int supersample = 1) {
  RasterConfig c;
  c.intrinsics = k;
  c.supersample = supersample;
  return c;
}

int countNot(const std::vector<std::uint8_t>& px, std::uint8_t value) {
  int n = 0;
  for (std::uint8_t p : px) n += p != value;
  return n;
}

// A quad at depth z spanning pixel columns [u0, u1] and rows [v0, v1] (fractional pixel units).
void addScreenQuad(TinyScene& s, const Intrinsics& k, double u0, double u1, double v0, double v1, double z,
                   std::uint16_t m) {
  auto at = [&](double u, double v) { return Eigen::Vector3d((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z); };
  s.addQuad(at(u0, v0), at(u1, v0), at(u1, v1), at(u0, v1), m);
}

TEST_CASE("a quad covers exactly the pixels whose centres it contains, each once") {
  const Intrinsics k = smallCamera(32, 24, 100);
  RasterHarness h;
  REQUIRE(h.init(configFor(k)) == Status::kOk);
  TinyScene s;
  addScreenQuad(s, k, 10.35, 20.35, 9.5, 15.65, 2.0, s.addMaterial(200));
  REQUIRE(h.raster.render(s.mesh(), s.view(), Pose(), flatLight(0), h.image(configFor(k))) == Status::kOk);
  int inside_ok = 0, outside_ok = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const bool inside = u >= 11 && u <= 20 && v >= 10 && v <= 15;
      const std::uint8_t p = h.pixels[std::size_t(v * k.width + u)];
      inside_ok += inside && p == 200;
      outside_ok += !inside && p == 0;
    }
  }
  CHECK(inside_ok == 60);
  CHECK(outside_ok == 32 * 24 - 60);
  CHECK(h.raster.stats().fragments == 60);  // the shared diagonal is not drawn twice
}

TEST_CASE("edges through sample centres: adjacent triangles neither overlap nor leave gaps") {
  const Intrinsics k = smallCamera(32, 24, 100);
  RasterHarness h;
  REQUIRE(h.init(configFor(k)) == Status::kOk);
  TinyScene s;
  const std::uint16_t m = s.addMaterial(90);
  // A 3x3 grid of quads whose corners sit exactly on pixel centres.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) addScreenQuad(s, k, 4 + 6 * i, 10 + 6 * i, 3 + 5 * j, 8 + 5 * j, 2.0, m);
  REQUIRE(h.raster.render(s.mesh(), s.view(), Pose(), flatLight(0), h.image(configFor(k))) == Status::kOk);
  const int drawn = countNot(h.pixels, 0);
  CHECK(h.raster.stats().fragments == std::uint64_t(drawn));
  // The union spans columns 4..22 and rows 3..18: half-open per edge, so 18 x 15 samples.
  CHECK(drawn == 18 * 15);
}

TEST_CASE("the depth buffer keeps the nearer face in either drawing order") {
  const Intrinsics k = smallCamera(32, 24, 100);
  for (int order = 0; order < 2; ++order) {
    RasterHarness h;
    REQUIRE(h.init(configFor(k)) == Status::kOk);
    TinyScene s;
    const std::uint16_t near_m = s.addMaterial(100), far_m = s.addMaterial(250);
    if (order == 0) addScreenQuad(s, k, 2, 30, 2, 22, 3.0, far_m);
    addScreenQuad(s, k, 8, 24, 6, 18, 2.0, near_m);
    if (order == 1) addScreenQuad(s, k, 2, 30, 2, 22, 3.0, far_m);
    REQUIRE(h.raster.render(s.mesh(), s.view(), Pose(), flatLight(0), h.image(configFor(k))) == Status::kOk);
    CHECK(h.pixels[12 * 32 + 16] == 100);
    CHECK(h.pixels[4 * 32 + 4] == 250);
    CHECK(h.raster.inverseDepth().at(16, 12) == doctest::Approx(0.5));
  }
}

TEST_CASE("nothing behind the camera is drawn") {
  const Intrinsics k = smallCamera(40, 30, 20);
  RasterHarness h;
  REQUIRE(h.init(configFor(k)) == Status::kOk);
  SUBCASE("a triangle wholly behind the camera") {
    TinyScene s;
    s.addTriangle({-1, -1, -2}, {1, -1, -2}, {0, 1, -2}, s.addMaterial(200));
    REQUIRE(h.raster.render(s.mesh(), s.view(), Pose(), flatLight(0), h.image(configFor(k))) == Status::kOk);
    CHECK(countNot(h.pixels, 0) == 0);
    CHECK(h.raster.stats().triangles_drawn == 0);
  }
  SUBCASE("a floor reaching behind the camera stays below the horizon") {
    TinyScene s;
    // Floor 1 m below the camera (y down), from 10 m behind to 10 m ahead.
    s.addQuad({-10, 1, -10}, {10, 1, -10}, {10, 1, 10}, {-10, 1, 10}, s.addMaterial(200));
    REQUIRE(h.raster.render(s.mesh(), s.view(), Pose(), flatLight(0), h.image(configFor(k))) == Status::kOk);
    int above = 0, below = 0;
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < k.width; ++u) (v <= 15 ? above : below) += h.pixels[std::size_t(v * 40 + u)] != 0;
    CHECK(above == 0);  // the horizon is row 15; the far edge (z = 10) projects to row 17
    CHECK(below > 40 * 10);
  }
}

TEST_CASE("triangles outside the frustum are clipped away before projection") {
  const Intrinsics k = smallCamera(40, 30, 20);
  RasterHarness h;
  REQUIRE(h.init(configFor(k)) == Status::kOk);
  TinyScene s;
  s.addTriangle({1000, 0, 1}, {1001, 0, 1}, {1000, 1, 1}, s.addMaterial(200));  // far to the right
  s.addTriangle({-1e6, -1e6, 5}, {1e6, -1e6, 5}, {0, -1e5, 5}, s.addMaterial(200));  // huge, above
  REQUIRE(h.raster.render(s.mesh(), s.view(), Pose(), flatLight(0), h.image(configFor(k))) == Status::kOk);
  CHECK(h.raster.stats().triangles_drawn == 0);
  CHECK(countNot(h.pixels, 0) == 0);
}

TEST_CASE("a huge triangle crossing the view is drawn where it is, with no overflow") {
  const Intrinsics k = smallCamera(40, 30, 20);
  RasterHarness h;
  REQUIRE(h.init(configFor(k)) == Status::kOk);
  TinyScene s;
  s.addTriangle({-1e6, -1e6, 5}, {1e6, -1e6, 5}, {0, 1e6, 5}, s.addMaterial(200));
  REQUIRE(h.raster.render(s.mesh(), s.view(), Pose(), flatLight(0), h.image(configFor(k))) == Status::kOk);
  CHECK(countNot(h.pixels, 200) == 0);
}

TEST_CASE("supersampling anti-aliases an edge through pixel centres") {
  const Intrinsics k = smallCamera(32, 24, 100);
  RasterHarness h;
  REQUIRE(h.init(configFor(k, 2)) == Status::kOk);
  TinyScene s;
  addScreenQuad(s, k, 10.0, 20.7, 5.7, 15.7, 2.0, s.addMaterial(200));  // left edge at column 10's centre
  REQUIRE(h.raster.render(s.mesh(), s.view(), Pose(), flatLight(0), h.image(configFor(k, 2))) == Status::kOk);
  CHECK(h.pixels[10 * 32 + 9] == 0);
  CHECK(h.pixels[10 * 32 + 10] == 100);  // half of the 2x2 samples
  CHECK(h.pixels[10 * 32 + 11] == 200);
}

TEST_CASE("with lens distortion a small square lands where Camera::project puts its centre") {
  Intrinsics k = smallCamera(80, 60, 60);
  k.distortion.k1 = -0.25;
  k.distortion.k2 = 0.05;
  k.distortion.p1 = 0.002;
  const Camera camera(k);
  RasterHarness h;
  REQUIRE(h.init(configFor(k, 2)) == Status::kOk);
  CHECK(h.raster.canvasWidth() > 160);  // barrel distortion widens the undistorted canvas
  TinyScene s;
  const Eigen::Vector3d c(0.45, -0.3, 1.0);
  const double r = 0.02;
  s.addQuad(c + Eigen::Vector3d(-r, -r, 0), c + Eigen::Vector3d(r, -r, 0), c + Eigen::Vector3d(r, r, 0),
            c + Eigen::Vector3d(-r, r, 0), s.addMaterial(255));
  REQUIRE(h.raster.render(s.mesh(), s.view(), Pose(), flatLight(0), h.image(configFor(k, 2))) == Status::kOk);
  double su = 0, sv = 0, sw = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const double w = h.pixels[std::size_t(v * k.width + u)];
      su += w * u;
      sv += w * v;
      sw += w;
    }
  }
  Eigen::Vector2d expected;
  REQUIRE(camera.project(c, &expected));
  REQUIRE(sw > 0);
  CHECK(std::abs(su / sw - expected.x()) < 0.25);
  CHECK(std::abs(sv / sw - expected.y()) < 0.25);
}

TEST_CASE("bad arguments are refused and leave the image untouched") {
  const Intrinsics k = smallCamera(32, 24, 100);
  RasterHarness h;
  RasterConfig bad = configFor(k, 5);
  CHECK(h.raster.init(bad, h.arena) == Status::kInvalidArgument);
  REQUIRE(h.init(configFor(k)) == Status::kOk);
  TinyScene s;
  addScreenQuad(s, k, 2, 30, 2, 22, 3.0, s.addMaterial(100));
  s.triangle_material[1] = 7;  // no such material
  h.pixels.assign(h.pixels.size(), 42);
  CHECK(h.raster.render(s.mesh(), s.view(), Pose(), flatLight(0), h.image(configFor(k))) ==
        Status::kInvalidArgument);
  CHECK(countNot(h.pixels, 42) == 0);
  Arena tiny;
  Rasterizer r;
  CHECK(r.init(configFor(k), tiny) == Status::kCapacityExceeded);
}

}  // namespace
}  // namespace mapfix
