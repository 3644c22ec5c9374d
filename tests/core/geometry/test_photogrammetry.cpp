#include "geometry_test_util.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/photogrammetry.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;
using mapfix::test::maxAbsDiff;

namespace {
// A 6 mm lens on a 640x480 sensor with 6 um pixels (f = 1000 px), sensor units millimetres, with
// distortion strong enough that every term matters (up to tens of pixels at the corners).
InteriorOrientation testInterior() {
  InteriorOrientation io;
  io.f = 6.0;
  io.sx = 0.006;
  io.sy = 0.0061;
  io.ox_px = 322.5;
  io.oy_px = 237.25;
  io.k1 = -4e-3;
  io.k2 = 6e-5;
  io.k3 = -2e-7;
  io.p1 = 3e-5;
  io.p2 = -2e-5;
  return io;
}

ExteriorOrientation randomExterior(mapfix::test::Rng& rng) {
  ExteriorOrientation eo;
  eo.centre_model = Eigen::Vector3d(rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-80, -20));
  eo.angles = {rng.uniform(-3, 3), rng.uniform(-1.5, 1.5), rng.uniform(-3, 3)};
  return eo;
}
}  // namespace

TEST_CASE("photoRCamera flips y and z and is its own inverse") {
  const Eigen::Matrix3d f = photoRCamera();
  CHECK(maxAbsDiff(f * f, Eigen::Matrix3d::Identity()) == 0.0);
  CHECK((f * Eigen::Vector3d(1, 2, 3) - Eigen::Vector3d(1, -2, -3)).norm() == 0.0);
}

TEST_CASE("exterior orientation <-> camera_T_model round-trips both ways") {
  mapfix::test::Rng rng(31);
  double worst_pose = 0, worst_eo = 0;
  for (int i = 0; i < 1000; ++i) {
    const ExteriorOrientation eo = randomExterior(rng);
    const Pose camera_T_model = cameraTModelFromExterior(eo);
    const ExteriorOrientation back = exteriorFromCameraTModel(camera_T_model);
    worst_eo = std::max(worst_eo, (back.centre_model - eo.centre_model).norm());
    worst_eo = std::max(
        worst_eo, maxAbsDiff(rotationFromOmegaPhiKappa(back.angles), rotationFromOmegaPhiKappa(eo.angles)));
    const Pose again = cameraTModelFromExterior(back);
    worst_pose = std::max(worst_pose, maxAbsDiff(again.rotation, camera_T_model.rotation));
    worst_pose = std::max(worst_pose, (again.translation - camera_T_model.translation).norm());
  }
  CHECK(worst_eo < 1e-12);
  CHECK(worst_pose < 1e-12);
}

TEST_CASE("eq. 2.10: pixel <-> sensor, y measured upward from the principal point") {
  const InteriorOrientation io = testInterior();
  const Eigen::Vector2d s = sensorFromPixel(io, {io.ox_px + 10, io.oy_px + 20});
  CHECK(s.x() == doctest::Approx(10 * io.sx));
  CHECK(s.y() == doctest::Approx(-20 * io.sy));  // lower rows are negative y
  const Eigen::Vector2d p(17.25, 401.5);
  CHECK((pixelFromSensor(io, sensorFromPixel(io, p)) - p).norm() < 1e-12);
}

TEST_CASE("collinearity (eq. 2.15, 2.18, 2.19) and the computer-vision camera give the same pixel") {
  mapfix::test::Rng rng(32);
  const InteriorOrientation io = testInterior();
  const Camera camera(intrinsicsFromInterior(io, 640, 480));
  double worst_px = 0;
  int compared = 0;
  for (int i = 0; i < 2000; ++i) {
    const ExteriorOrientation eo = randomExterior(rng);
    const Pose camera_T_model = cameraTModelFromExterior(eo);
    // A point 10-60 m in front of the camera, within a wide cone around the optical axis.
    const Eigen::Vector3d p_camera(rng.uniform(-0.4, 0.4), rng.uniform(-0.3, 0.3), 1.0);
    const Eigen::Vector3d p_model = camera_T_model.inverse().apply(rng.uniform(10, 60) * p_camera);
    Eigen::Vector2d xy, uv;
    REQUIRE(collinearityProject(eo, io, p_model, &xy));
    REQUIRE(camera.project(camera_T_model.apply(p_model), &uv));
    worst_px = std::max(worst_px, (pixelFromSensor(io, xy) - uv).norm());
    ++compared;
  }
  CHECK(compared == 2000);
  CHECK(worst_px < 1e-9);
  // And a point behind the photogrammetric camera (+z, toward the photographer) is rejected.
  ExteriorOrientation eo;
  Eigen::Vector2d xy;
  CHECK_FALSE(collinearityProject(eo, io, {0, 0, 5}, &xy));
  CHECK(collinearityProject(eo, io, {0, 0, -5}, &xy));
}

TEST_CASE("seed eq. 2.19 tangential terms: p1 along x in the seed is OpenCV's p2 (and y is up)") {
  InteriorOrientation io = testInterior();
  io.k1 = io.k2 = io.k3 = 0;
  io.p1 = 1e-3;
  io.p2 = 0;
  const Intrinsics k = intrinsicsFromInterior(io, 640, 480);
  CHECK(k.distortion.p1 == 0.0);
  CHECK(k.distortion.p2 == doctest::Approx(io.p1 * io.f));
  io.p1 = 0;
  io.p2 = 1e-3;
  CHECK(intrinsicsFromInterior(io, 640, 480).distortion.p1 == doctest::Approx(-io.p2 * io.f));
}

// ENGINEERING.md section 6, eq. 6.2: as printed, "x' * k1 * (r'^2 - r0^2) + k2 * (...) + k3 * (...)"
// multiplies only the k1 term by x'. Radial distortion must vanish on the axis through the
// principal point perpendicular to the displacement; the printed form does not, the corrected
// form does and reduces to eq. 2.19's radial part when r0 = 0.
TEST_CASE("seed eq. 6.2 typo: x' multiplies the whole k1..k3 bracket") {
  const double k1 = -4e-3, k2 = 6e-5, k3 = -2e-7;
  const Eigen::Vector2d on_y_axis(0.0, 1.5);
  const double r2 = on_y_axis.squaredNorm();
  const double printed_dx = on_y_axis.x() * k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
  CHECK(std::abs(printed_dx) > 1e-5);  // the literal reading moves a point sideways
  CHECK(radialDistortionZeroRadius(on_y_axis, k1, k2, k3, 0.0).x() == 0.0);
  InteriorOrientation io;
  io.k1 = k1;
  io.k2 = k2;
  io.k3 = k3;
  for (const Eigen::Vector2d& xy :
       {Eigen::Vector2d(1.2, -0.7), Eigen::Vector2d(-1.9, 1.4), Eigen::Vector2d(0.3, 0.1)}) {
    CHECK((radialDistortionZeroRadius(xy, k1, k2, k3, 0.0) - seedDistortion(io, xy)).norm() < 1e-15);
    // r0 is the zero-distortion radius: points at r = r0 are not displaced.
    const double r0 = xy.norm();
    CHECK(radialDistortionZeroRadius(xy, k1, k2, k3, r0).norm() < 1e-15);
  }
}
