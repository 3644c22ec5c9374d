#include <cstring>

#include "geometry_test_util.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;
using mapfix::test::kDeg;
using mapfix::test::maxAbsDiff;

namespace {
constexpr UpAxis kAllAxes[] = {UpAxis::kPosX, UpAxis::kNegX, UpAxis::kPosY,
                               UpAxis::kNegY, UpAxis::kPosZ, UpAxis::kNegZ};

Eigen::Matrix3d rows(double a, double b, double c, double d, double e, double f, double g, double h,
                     double i) {
  Eigen::Matrix3d m;
  m << a, b, c, d, e, f, g, h, i;
  return m;
}
}  // namespace

TEST_CASE("parseUpAxis accepts exactly the six signed axes and round-trips their names") {
  for (UpAxis a : kAllAxes) {
    Result<UpAxis> r = parseUpAxis(upAxisString(a));
    REQUIRE(r.ok());
    CHECK(*r == a);
  }
  const char* bad[] = {"", "x", "+", "+w", "*z", "+zz", "z+", "+X", " +z"};
  for (const char* b : bad) CHECK(parseUpAxis(b).status() == Status::kParseError);
  CHECK(parseUpAxis(nullptr).status() == Status::kParseError);
}

TEST_CASE("levelRModel is a proper rotation with down = -up for every up axis") {
  for (UpAxis a : kAllAxes) {
    const Eigen::Matrix3d r = levelRModel(a);
    CHECK(maxAbsDiff(r * r.transpose(), Eigen::Matrix3d::Identity()) < 1e-15);
    CHECK(r.determinant() == doctest::Approx(1.0));
    CHECK((r * upVector(a) - Eigen::Vector3d(0, 0, -1)).norm() < 1e-15);
  }
}

TEST_CASE("levelRModel matches hand-derived frames") {
  // NED model: the level frame is the model frame.
  CHECK(maxAbsDiff(levelRModel(UpAxis::kNegZ), Eigen::Matrix3d::Identity()) == 0.0);
  // z up: N = x, D = -z, E = D x N = -z x x = -y.
  CHECK(maxAbsDiff(levelRModel(UpAxis::kPosZ), rows(1, 0, 0, 0, -1, 0, 0, 0, -1)) == 0.0);
  // y up (Castle-simu): N = x, D = -y, E = -y x x = +z.
  CHECK(maxAbsDiff(levelRModel(UpAxis::kPosY), rows(1, 0, 0, 0, 0, 1, 0, -1, 0)) == 0.0);
  // x up: N = y (x is taken), D = -x, E = -x x y = -z.
  CHECK(maxAbsDiff(levelRModel(UpAxis::kPosX), rows(0, 1, 0, 0, 0, -1, -1, 0, 0)) == 0.0);
}

TEST_CASE("a level camera looking north: camera x = east, y = down, z = north") {
  const RollPitchYaw zero;
  CHECK(maxAbsDiff(cameraRLevel(zero), rows(0, 1, 0, 0, 0, 1, 1, 0, 0)) == 0.0);
  CHECK(maxAbsDiff(cameraRModel(zero, UpAxis::kNegZ), rows(0, 1, 0, 0, 0, 1, 1, 0, 0)) == 0.0);
  // z-up model: right = east = -y, down = -z, forward = north = +x.
  CHECK(maxAbsDiff(cameraRModel(zero, UpAxis::kPosZ), rows(0, -1, 0, 0, 0, -1, 1, 0, 0)) == 0.0);
  // y-up model: right = east = +z, down = -y, forward = +x.
  CHECK(maxAbsDiff(cameraRModel(zero, UpAxis::kPosY), rows(0, 0, 1, 0, -1, 0, 1, 0, 0)) == 0.0);
  CHECK((gravityDirectionInCamera(cameraRLevel(zero)) - Eigen::Vector3d(0, 1, 0)).norm() < 1e-15);
}

TEST_CASE("AHRS angles move the optical axis the way an autopilot reports them") {
  const Eigen::Matrix3d level_R_camera_east = cameraRLevel({0, 0, 90 * kDeg}).transpose();
  // Yaw +90 deg: the camera looks east, its right points south.
  CHECK((level_R_camera_east.col(2) - Eigen::Vector3d(0, 1, 0)).norm() < 1e-15);
  CHECK((level_R_camera_east.col(0) - Eigen::Vector3d(-1, 0, 0)).norm() < 1e-15);
  // Pitch +30 deg (nose up): forward rises, gravity gets a backward component.
  const Eigen::Matrix3d c_R_l = cameraRLevel({0, 30 * kDeg, 0});
  CHECK((c_R_l.transpose().col(2) - Eigen::Vector3d(std::cos(30 * kDeg), 0, -0.5)).norm() < 1e-15);
  CHECK((gravityDirectionInCamera(c_R_l) - Eigen::Vector3d(0, std::cos(30 * kDeg), -0.5)).norm() < 1e-15);
  // Roll +20 deg (right wing down): the camera's right axis dips below the horizon.
  const Eigen::Matrix3d l_R_c = cameraRLevel({20 * kDeg, 0, 0}).transpose();
  CHECK(l_R_c.col(0).z() == doctest::Approx(std::sin(20 * kDeg)));
  // Pitch -90 deg: a nadir camera, forward = down.
  CHECK((cameraRLevel({0, -90 * kDeg, 0}).transpose().col(2) - Eigen::Vector3d(0, 0, 1)).norm() < 1e-15);
}

TEST_CASE("AHRS angles round-trip through camera_R_model for every up axis, including nadir") {
  mapfix::test::Rng rng(7);
  double worst_matrix = 0, worst_angle = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d e = rng.eulerAngles(i);
    const RollPitchYaw a{e(0), e(1), e(2)};
    const UpAxis up = kAllAxes[i % 6];
    const Eigen::Matrix3d c_R_m = cameraRModel(a, up);
    const RollPitchYaw b = ahrsFromCameraRModel(c_R_m, up);
    worst_matrix = std::max(worst_matrix, maxAbsDiff(cameraRModel(b, up), c_R_m));
    if (i % 2 == 0) {  // away from gimbal lock the angles themselves come back
      worst_angle = std::max({worst_angle, std::abs(a.roll_rad - b.roll_rad),
                              std::abs(a.pitch_rad - b.pitch_rad), std::abs(a.yaw_rad - b.yaw_rad)});
    }
    const Eigen::Vector3d g = gravityDirectionInCamera(c_R_m, up);
    CHECK((g - gravityDirectionInCamera(cameraRLevel(a))).norm() < 1e-14);
  }
  CHECK(worst_matrix < 1e-14);
  CHECK(worst_angle < 1e-9);
}
