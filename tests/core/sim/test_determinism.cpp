// The same scene, pose and seed must give the same bytes on every platform the core runs on: CI
// runs this file natively, under ASan and under qemu-aarch64, all against one checksum.
#include <cmath>

#include <Eigen/Geometry>

#include "alloc_counter.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix/sim/post_effects.hpp"
#include "mapfix/sim/rasterizer.hpp"
#include "mapfix_test.hpp"
#include "sim_test_scene.hpp"

using mapfix::test::RasterHarness;
using mapfix::test::TinyScene;

namespace mapfix {
namespace {

// A box on a tiled floor with a striped wall: every texture kind, oblique light, a tilted camera.
TinyScene checksumScene() {
  TinyScene s;
  const std::uint16_t floor = s.addMaterial(150, TextureKind::kTiles, 0.5);
  const std::uint16_t wall = s.addMaterial(190, TextureKind::kStripes, 0.3);
  const std::uint16_t box = s.addMaterial(120, TextureKind::kNoise, 0.2);
  s.addQuad({-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}, floor);
  s.addQuad({-5, 5, 0}, {5, 5, 0}, {5, 5, 3}, {-5, 5, 3}, wall);
  const double x0 = -0.7, x1 = 0.8, y0 = -0.5, y1 = 0.9, z1 = 1.2;
  const Eigen::Vector3d c[8] = {{x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0},
                                {x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}};
  const int faces[5][4] = {{4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  for (const auto& f : faces) s.addQuad(c[f[0]], c[f[1]], c[f[2]], c[f[3]], box);
  return s;
}

Pose checksumPose() {
  // Camera 6 m from the box, looking at it obliquely from above with some roll. Model z up.
  const Eigen::Vector3d eye(3.0, -5.0, 3.5), target(0, 0.5, 0.6);
  const Eigen::Vector3d forward = (target - eye).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix3d camera_R_model;
  camera_R_model.row(0) = right;
  camera_R_model.row(1) = down;
  camera_R_model.row(2) = forward;
  camera_R_model = expSO3(Eigen::Vector3d(0, 0, 0.15)) * camera_R_model;
  return Pose(camera_R_model, -camera_R_model * eye);
}

RasterConfig checksumConfig() {
  RasterConfig c;
  c.intrinsics = mapfix::test::smallCamera(96, 72, 80);
  c.intrinsics.distortion.k1 = -0.12;
  c.intrinsics.distortion.p2 = 0.001;
  c.supersample = 2;
  return c;
}

Status renderFrame(RasterHarness& h, const TinyScene& s, ImageU8 out) {
  Lighting light;
  light.to_light_model = Eigen::Vector3d(0.4, -0.6, 0.7);
  if (Status st = h.raster.render(s.mesh(), s.view(), checksumPose(), light, out); !ok(st)) return st;
  if (Status st = applyExposure(out, 1.1); !ok(st)) return st;
  if (Status st = applyBlur(out, 0.7); !ok(st)) return st;
  return addGaussianNoise(out, 2.0, 1234);
}

TEST_CASE("render + post effects: the same checksum on every platform, no allocation per frame") {
  const RasterConfig config = checksumConfig();
  RasterHarness h;
  REQUIRE(h.init(config) == Status::kOk);
  const TinyScene s = checksumScene();
  const ImageU8 out = h.image(config);
  std::size_t allocations = 0;
  Status st = Status::kOk;
  {
    test::AllocationScope scope;
    st = renderFrame(h, s, out);
    allocations = scope.count();
  }
  REQUIRE(st == Status::kOk);
  CHECK(allocations == 0);
  CHECK(h.raster.stats().triangles_drawn == 14);
  const std::uint64_t sum = imageChecksum(out);
  MESSAGE("checksum " << sum);
  CHECK(sum == 7464857669276480474ull);
  // A second render of the same frame is byte-identical (no state leaks between frames).
  REQUIRE(renderFrame(h, s, out) == Status::kOk);
  CHECK(imageChecksum(out) == sum);
}

}  // namespace
}  // namespace mapfix
