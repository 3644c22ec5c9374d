// GPS fixes: the level-frame fix in model axes, the correlation time (fixes within it weigh as
// one), and the gate that tests each fix against its own noise however often fixes come.
#include <cmath>

#include "mapfix/fuse/ekf.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix_test.hpp"

namespace {

using mapfix::Status;

constexpr std::int64_t kFrameUs = 33333;

void start(mapfix::PoseEkf* filter, const mapfix::EkfConfig& c) {
  REQUIRE(filter->configure(c) == Status::kOk);
  const mapfix::Pose camera_T_model(mapfix::expSO3(Eigen::Vector3d(0.3, -0.2, 1.0)),
                                    Eigen::Vector3d(1, 2, 30));
  mapfix::Matrix6d cov = mapfix::Matrix6d::Zero();
  cov.diagonal() << 1e-4, 1e-4, 1e-4, 4.0, 4.0, 4.0;  // 2 m: a poor start the fixes improve
  REQUIRE(filter->init(0, camera_T_model, cov) == Status::kOk);
}

mapfix::GpsFix fixAt(const Eigen::Vector3d& p_model, double sigma_m) {
  mapfix::GpsFix f;
  f.p_model = p_model;
  f.covariance = sigma_m * sigma_m * Eigen::Matrix3d::Identity();
  return f;
}

double positionInformation(const mapfix::PoseEkf& filter) {
  return 1.0 / filter.covariance().block<3, 3>(mapfix::ekf::kPos, mapfix::ekf::kPos).trace();
}

}  // namespace

TEST_CASE("a level-frame GPS fix lands in model axes with its horizontal and vertical sigmas") {
  const Eigen::Matrix3d level_R_model = mapfix::levelRModel(mapfix::UpAxis::kPosY);  // Castle-simu's up
  const mapfix::GpsFix f = mapfix::gpsFixFromLevel(Eigen::Vector3d(3, 4, -5), 1.5, 2.5, level_R_model);
  CHECK((level_R_model * f.p_model - Eigen::Vector3d(3, 4, -5)).norm() < 1e-12);
  // Down is -y in this model: the vertical variance sits on the model's y axis.
  CHECK(f.p_model.y() == doctest::Approx(5.0));
  CHECK(f.covariance(1, 1) == doctest::Approx(6.25));
  CHECK(f.covariance(0, 0) == doctest::Approx(2.25));
  CHECK(f.covariance(2, 2) == doctest::Approx(2.25));
}

TEST_CASE("GPS correlation time: a second of fixes at 30 Hz weighs as about one, not thirty") {
  mapfix::EkfConfig white, correlated;
  white.accel_noise_mps2 = correlated.accel_noise_mps2 = 0.0;  // only the fixes change the position
  correlated.gps_correlation_s = 1.0;
  double gain[2] = {0, 0};
  const mapfix::EkfConfig* configs[2] = {&white, &correlated};
  for (int i = 0; i < 2; ++i) {
    mapfix::PoseEkf filter;
    start(&filter, *configs[i]);
    const double info0 = positionInformation(filter);
    const Eigen::Vector3d centre = filter.state().p_model;
    for (int k = 1; k <= 30; ++k) {
      REQUIRE(filter.predict(k * kFrameUs) == Status::kOk);
      REQUIRE(filter.updateGps(fixAt(filter.state().p_model, 1.5)) == Status::kOk);
      REQUIRE(filter.gpsAid().fused);
    }
    CHECK((filter.state().p_model - centre).norm() < 0.5);
    gain[i] = positionInformation(filter) - info0;
  }
  MESSAGE("position information gain white ", gain[0], " correlated ", gain[1]);
  CHECK(gain[1] > 0.0);
  // From the start on each fix weighs 1/30: one fix's worth of 30.
  CHECK(gain[1] < 0.06 * gain[0]);
}

TEST_CASE("a far-off GPS fix is refused by its own noise, not by the correlation-widened one") {
  mapfix::EkfConfig c;
  c.gps_correlation_s = 2.0;  // the tracker's default: update noise 60 times the fix's variance
  mapfix::PoseEkf filter;
  start(&filter, c);
  for (int k = 1; k <= 10; ++k) {
    REQUIRE(filter.predict(k * kFrameUs) == Status::kOk);
    REQUIRE(filter.updateGps(fixAt(filter.state().p_model, 1.5)) == Status::kOk);
  }
  const Eigen::Vector3d before = filter.state().p_model;
  REQUIRE(filter.predict(11 * kFrameUs) == Status::kOk);
  const Eigen::Vector3d predicted = filter.state().p_model;
  // 15 m off with sigma 1.5 m: 1.5 sqrt(60) = 11.6 m would take it as a 1.3 sigma fix.
  REQUIRE(filter.updateGps(fixAt(predicted + Eigen::Vector3d(15, 0, 0), 1.5)) == Status::kOk);
  CHECK(filter.gpsAid().rejected);
  CHECK_FALSE(filter.gpsAid().fused);
  CHECK(filter.gpsAid().test_ratio > 1.0);
  CHECK((filter.state().p_model - predicted).norm() < 1e-12);
  CHECK((predicted - before).norm() < 0.5);
  // A fix within its sigma is taken again.
  REQUIRE(filter.predict(12 * kFrameUs) == Status::kOk);
  REQUIRE(filter.updateGps(fixAt(filter.state().p_model + Eigen::Vector3d(1, 0, 0), 1.5)) == Status::kOk);
  CHECK(filter.gpsAid().fused);
}
