// The AHRS increment noise estimated from the stream (EkfConfig::attitude_increment_window): an
// AHRS with white noise is weighed by it, one as good as configured keeps the configured floor.
#include <cmath>
#include <random>

#include "mapfix/fuse/ekf.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix_test.hpp"

namespace {

using mapfix::Status;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// 60 frames at 30 Hz of a camera turning at 10 deg/s about a tilted axis, the AHRS reading its
// attitude with `noise_deg` of white noise per axis; returns the increment std the filter used last.
double incrementStdAfterRun(double noise_deg, double window) {
  mapfix::EkfConfig c;
  c.attitude_increment_std_rad = 0.15 * kDeg;
  c.attitude_increment_window = window;
  mapfix::PoseEkf filter;
  REQUIRE(filter.configure(c) == Status::kOk);
  const mapfix::Pose start(mapfix::expSO3(Eigen::Vector3d(0.3, -0.2, 1.0)), Eigen::Vector3d(0, 0, 10));
  REQUIRE(filter.init(0, start, 1e-4 * mapfix::Matrix6d::Identity()) == Status::kOk);
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0.0, noise_deg * kDeg);
  const Eigen::Vector3d rate = Eigen::Vector3d(0.3, 0.2, 1.0).normalized() * 10.0 * kDeg;
  for (int k = 1; k <= 60; ++k) {
    const double t = k / 30.0;
    const Eigen::Matrix3d truth = start.rotation.transpose() * mapfix::expSO3(rate * t);
    const Eigen::Matrix3d ahrs = mapfix::expSO3(Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng))) * truth;
    REQUIRE(filter.predictWithAttitude(k * 33333, ahrs) == Status::kOk);
  }
  return filter.attitudeIncrementStdRad();
}

}  // namespace

TEST_CASE("AHRS increment noise: estimated from the stream, the configured std as its floor") {
  const double white_1deg = incrementStdAfterRun(1.0, 30.0);
  const double jitter = incrementStdAfterRun(0.1, 30.0);
  const double fixed = incrementStdAfterRun(1.0, 0.0);
  MESSAGE("increment std: 1 deg white ", white_1deg / kDeg, " deg, 0.1 deg ", jitter / kDeg, " deg, fixed ",
          fixed / kDeg, " deg");
  // Two samples' noise: sqrt(2) degrees, within the spread of a 30-sample average.
  CHECK(white_1deg > 0.75 * std::sqrt(2.0) * kDeg);
  CHECK(white_1deg < 1.3 * std::sqrt(2.0) * kDeg);
  // 0.1 degree of jitter gives 0.14 degree increments: about the floor, which it barely moves.
  CHECK(jitter >= 0.15 * kDeg);
  CHECK(jitter < 1.1 * 0.15 * kDeg);
  CHECK(fixed == doctest::Approx(0.15 * kDeg));
}
