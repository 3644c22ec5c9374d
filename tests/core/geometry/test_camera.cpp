#include "geometry_test_util.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {
// Strong barrel distortion of a wide lens (about 60 px at the corners of a 640x480 image).
Intrinsics strongIntrinsics() {
  Intrinsics k;
  k.fx = 520.0;
  k.fy = 515.0;
  k.cx = 318.4;
  k.cy = 243.7;
  k.distortion = {-0.32, 0.12, -0.02, 1.2e-3, -8e-4};
  k.width = 640;
  k.height = 480;
  return k;
}

// Worst pixel error of distort(undistort(d)) over a pixel grid covering the whole image, borders included.
double worstUndistortErrorPx(const Camera& camera, int step, int* failures) {
  const Intrinsics& k = camera.intrinsics();
  double worst = 0;
  *failures = 0;
  for (int v = 0; v <= k.height; v += step) {
    for (int u = 0; u <= k.width; u += step) {
      const Eigen::Vector2d uv(std::min(u, k.width - 1), std::min(v, k.height - 1));
      const Eigen::Vector2d d((uv.x() - k.cx) / k.fx, (uv.y() - k.cy) / k.fy);
      Eigen::Vector2d n;
      if (!camera.undistort(d, &n)) ++*failures;
      worst = std::max(worst, (camera.normalizedToPixel(n) - uv).norm());
    }
  }
  return worst;
}
}  // namespace

TEST_CASE("undistort inverts distort to 1e-3 px over the whole image for strong distortion") {
  const Camera camera(strongIntrinsics());
  REQUIRE(camera.intrinsics().isValid());
  // Sanity: the distortion is strong, the corners move by tens of pixels.
  Eigen::Vector2d n;
  REQUIRE(camera.undistort({-318.4 / 520.0, -243.7 / 515.0}, &n));
  CHECK((Eigen::Vector2d(n.x() * 520.0, n.y() * 515.0) - Eigen::Vector2d(-318.4, -243.7)).norm() > 40.0);
  int failures = 0;
  const double worst = worstUndistortErrorPx(camera, 2, &failures);
  CHECK(failures == 0);
  CHECK(worst < 1e-3);
  // Mild distortion (a typical calibrated webcam) converges far tighter.
  Intrinsics mild = strongIntrinsics();
  mild.distortion = {0.08, -0.15, 0.0, 2e-4, 1e-4};
  CHECK(worstUndistortErrorPx(Camera(mild), 4, &failures) < 1e-6);
  CHECK(failures == 0);
}

TEST_CASE("undistort reports failure instead of returning garbage silently") {
  Intrinsics k = strongIntrinsics();
  k.distortion = {-1.5, 0, 0, 0, 0};  // r(1 + k1 r^2) peaks at r = 0.47: no preimage beyond 0.31
  const Camera camera(k);
  Eigen::Vector2d n;
  CHECK_FALSE(camera.undistort({0.6, 0.0}, &n));
  CHECK(camera.undistort({0.1, 0.05}, &n));
}

TEST_CASE("project and unproject round-trip; pixel centres at integer coordinates") {
  const Camera camera(strongIntrinsics());
  mapfix::test::Rng rng(41);
  double worst_px = 0, worst_ray = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d uv(rng.uniform(0, 639), rng.uniform(0, 479));
    const Eigen::Vector3d ray = camera.unproject(uv);
    CHECK(ray.z() == 1.0);
    const double depth = rng.uniform(0.2, 40.0);
    Eigen::Vector2d back;
    REQUIRE(camera.project(depth * ray, &back));
    worst_px = std::max(worst_px, (back - uv).norm());
    // Inside the field of view (corners at about 0.75 undistorted), as tracked model points are.
    const double z = rng.uniform(1, 10);
    const Eigen::Vector3d p(z * rng.uniform(-0.7, 0.7), z * rng.uniform(-0.5, 0.5), z);
    Eigen::Vector2d proj;
    REQUIRE(camera.project(p, &proj));
    worst_ray = std::max(worst_ray, (camera.unproject(proj) - p / p.z()).norm());
  }
  CHECK(worst_px < 1e-3);
  CHECK(worst_ray < 1e-8);
  // The principal point is where the optical axis lands, exactly.
  Eigen::Vector2d c;
  REQUIRE(camera.project({0, 0, 3}, &c));
  CHECK(c.x() == 318.4);
  CHECK(c.y() == 243.7);
  // Behind the camera or on its plane: not projected.
  CHECK_FALSE(camera.project({0.1, 0.1, -1}, &c));
  CHECK_FALSE(camera.project({0.1, 0.1, 0}, &c));
}

TEST_CASE("points past the distortion's fold are not projected back into the image") {
  const Camera camera(strongIntrinsics());
  // 1 - 0.96 r^2 + 0.6 r^4 - 0.14 r^6 first reaches 0 near r = 1.5 (found by the same polynomial).
  const double max_r = std::sqrt(camera.maxRadiusSquared());
  CHECK(max_r > 1.2);
  CHECK(max_r < 2.0);
  Eigen::Vector2d uv;
  CHECK(camera.project({0.99 * max_r, 0, 1}, &uv));
  CHECK_FALSE(camera.project({1.01 * max_r, 0, 1}, &uv));
  // Without the guard a point at twice that radius would land inside the image.
  const Eigen::Vector2d folded = camera.normalizedToPixel({2.0 * max_r, 0});
  CHECK(folded.x() < 640.0);
  Intrinsics pincushion = strongIntrinsics();
  pincushion.distortion = {0.2, 0.05, 0, 0, 0};
  CHECK(Camera(pincushion).maxRadiusSquared() > 1e299);
}

TEST_CASE("distortion convention: x right / y down normalized coordinates, OpenCV's p1, p2 placement") {
  Intrinsics k = strongIntrinsics();
  k.distortion = {0, 0, 0, 1e-2, 0};  // p1 only: dx = 2 p1 x y, dy = p1 (r^2 + 2 y^2)
  const Eigen::Vector2d d = Camera(k).distort({0.2, 0.1});
  CHECK(d.x() == doctest::Approx(0.2 + 2 * 1e-2 * 0.2 * 0.1));
  CHECK(d.y() == doctest::Approx(0.1 + 1e-2 * (0.05 + 2 * 0.01)));
  k.distortion = {0.1, 0, 0, 0, 0};
  const Eigen::Vector2d r = Camera(k).distort({0.3, -0.4});
  CHECK(r.x() == doctest::Approx(0.3 * (1 + 0.1 * 0.25)));
  CHECK(r.y() == doctest::Approx(-0.4 * (1 + 0.1 * 0.25)));
}

TEST_CASE("intrinsics validity") {
  Intrinsics k = strongIntrinsics();
  CHECK(k.isValid());
  k.fx = 0;
  CHECK_FALSE(k.isValid());
  k = strongIntrinsics();
  k.distortion.k2 = std::nan("");
  CHECK_FALSE(k.isValid());
  k = strongIntrinsics();
  k.height = 0;
  CHECK_FALSE(k.isValid());
}
