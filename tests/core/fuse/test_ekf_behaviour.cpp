// Deterministic behaviour: covariance growth while predicting (against the closed form), the lost
// criterion, the attitude-aided prediction, input validation, and zero heap allocations.
#include <cmath>

#include "alloc_counter.hpp"
#include "fuse_test_util.hpp"
#include "mapfix/fuse/aid_sources.hpp"
#include "mapfix/fuse/ekf.hpp"
#include "mapfix_test.hpp"

namespace {

using mapfix::Status;

constexpr double kSigmaP = 0.01;  // initial camera-centre std (m), isotropic
constexpr double kSigmaV = 0.2;   // initial velocity std (m/s)
constexpr double kAccel = 1.5;    // acceleration noise density

mapfix::Matrix6d isotropicPoseCov(double rot_std, double pos_std) {
  mapfix::Matrix6d c = mapfix::Matrix6d::Zero();
  c.topLeftCorner<3, 3>() = rot_std * rot_std * Eigen::Matrix3d::Identity();
  c.bottomRightCorner<3, 3>() = pos_std * pos_std * Eigen::Matrix3d::Identity();
  return c;
}

// Camera at the model origin, so the pose covariance's translation part is the centre's.
void startAtOrigin(mapfix::PoseEkf& filter, const mapfix::EkfConfig& c) {
  REQUIRE(filter.configure(c) == Status::kOk);
  const mapfix::Pose camera_T_model(mapfix::expSO3(Eigen::Vector3d(0.3, -0.2, 1.0)), Eigen::Vector3d::Zero());
  REQUIRE(filter.init(1000, camera_T_model, isotropicPoseCov(0.002, kSigmaP)) == Status::kOk);
}

mapfix::EkfConfig growthConfig() {
  mapfix::EkfConfig c;
  c.accel_noise_mps2 = kAccel;
  c.init_velocity_std_mps = kSigmaV;
  c.lost_position_std_m = 0.5;
  c.lost_attitude_std_rad = 10.0;  // only the position bound in these tests
  return c;
}

// Variance of one position axis after t seconds of constant-velocity prediction.
double positionVariance(double t) {
  return kSigmaP * kSigmaP + kSigmaV * kSigmaV * t * t + kAccel * kAccel * t * t * t / 3.0;
}

}  // namespace

TEST_CASE("prediction-only covariance grows as the constant-velocity closed form") {
  mapfix::PoseEkf filter;
  startAtOrigin(filter, growthConfig());
  double previous = filter.positionStdM();
  for (int k = 1; k <= 30; ++k) {
    REQUIRE(filter.predict(1000 + k * 33333) == Status::kOk);
    const double t = k * 0.033333;
    CHECK(filter.positionStdM() > previous);
    CHECK(filter.positionStdM() == doctest::Approx(std::sqrt(positionVariance(t))).epsilon(1e-9));
    previous = filter.positionStdM();
  }
  const double att_before = filter.attitudeStdRad();
  REQUIRE(filter.predict(2000000) == Status::kOk);
  CHECK(filter.attitudeStdRad() > att_before);
}

TEST_CASE("lost exactly when the position std passes its bound") {
  mapfix::PoseEkf filter;
  startAtOrigin(filter, growthConfig());
  // Solve positionVariance(t) = 0.5^2 by bisection for the expected crossing time.
  double lo = 0, hi = 10;
  for (int i = 0; i < 60; ++i) (positionVariance(0.5 * (lo + hi)) < 0.25 ? lo : hi) = 0.5 * (lo + hi);
  const std::int64_t cross_us = 1000 + static_cast<std::int64_t>(lo * 1e6);
  REQUIRE(filter.predict(cross_us - 2000) == Status::kOk);
  CHECK_FALSE(filter.isLost());
  REQUIRE(filter.predict(cross_us + 2000) == Status::kOk);
  CHECK(filter.isLost());
  // A pose update brings it back.
  REQUIRE(filter.updatePose(filter.cameraTModel(), isotropicPoseCov(0.002, 0.01)) == Status::kOk);
  CHECK(filter.poseAid().fused);
  CHECK_FALSE(filter.isLost());
}

TEST_CASE("attitude-aided prediction follows the AHRS increment whatever its yaw offset") {
  mapfix::PoseEkf filter;
  mapfix::EkfConfig c = growthConfig();
  c.level_R_model = mapfix::expSO3(Eigen::Vector3d(0.1, 0.7, -0.4));
  startAtOrigin(filter, c);
  const Eigen::Matrix3d model_R_camera0 = filter.state().model_R_camera;
  const Eigen::Matrix3d offset = mapfix::yawRotation(0.9);  // AHRS heading off by 0.9 rad
  const Eigen::Matrix3d turn = mapfix::expSO3(Eigen::Vector3d(0.05, 0.2, -0.1));
  const Eigen::Matrix3d ahrs0 = offset * c.level_R_model * model_R_camera0;
  REQUIRE(filter.predictWithAttitude(11000, ahrs0) == Status::kOk);
  const double att_std0 = filter.attitudeStdRad();
  REQUIRE(filter.predictWithAttitude(111000, ahrs0 * turn) == Status::kOk);
  CHECK(mapfix::rotationErrorRad(mapfix::Pose((model_R_camera0 * turn).transpose(), Eigen::Vector3d::Zero()),
                                 filter.cameraTModel()) < 1e-12);
  CHECK((filter.state().w_camera - mapfix::logSO3(turn) / 0.1).norm() < 1e-9);
  CHECK(filter.attitudeStdRad() > att_std0);
  CHECK(filter.attitudeStdRad() < att_std0 + 2 * c.attitude_increment_std_rad);
}

TEST_CASE("AHRS updates estimate the yaw offset and correct tilt") {
  mapfix::PoseEkf filter;
  mapfix::EkfConfig c = growthConfig();
  startAtOrigin(filter, c);
  const Eigen::Matrix3d truth = filter.state().model_R_camera;
  const Eigen::Matrix3d ahrs = mapfix::yawRotation(-0.6) * c.level_R_model * truth;
  REQUIRE(filter.updateAttitude(ahrs) == Status::kOk);
  CHECK(filter.attitudeAid().fused);
  CHECK(filter.state().ahrs_yaw_offset_rad == doctest::Approx(-0.6).epsilon(1e-9));
  // The offset's std is the AHRS yaw noise combined with the filter's own yaw uncertainty.
  const double var_o = filter.covariance()(mapfix::ekf::kYawOffset, mapfix::ekf::kYawOffset);
  CHECK(std::sqrt(var_o) > c.ahrs_yaw_std_rad);
  CHECK(std::sqrt(var_o) < c.ahrs_yaw_std_rad + 0.003);
  // A 30-degree tilt disagreement is an outlier for a 1-degree AHRS.
  const Eigen::Matrix3d tilted = mapfix::expSO3(Eigen::Vector3d(0.52, 0, 0)) * ahrs;
  REQUIRE(filter.updateAttitude(tilted) == Status::kOk);
  CHECK(filter.attitudeAid().rejected);
}

TEST_CASE("invalid input is reported, never fused") {
  mapfix::PoseEkf filter;
  mapfix::EkfConfig bad;
  bad.gate_probability = 1.0;
  CHECK(filter.configure(bad) == Status::kInvalidArgument);
  CHECK(filter.predict(0) == Status::kInvalidArgument);  // not configured / initialized
  startAtOrigin(filter, growthConfig());
  CHECK(filter.predict(0) == Status::kInvalidArgument);  // time going backwards
  mapfix::Pose nan_pose;
  nan_pose.translation.x() = std::nan("");
  CHECK(filter.updatePose(nan_pose, isotropicPoseCov(0.01, 0.01)) == Status::kInvalidArgument);
  CHECK(filter.updatePose(filter.cameraTModel(), -isotropicPoseCov(0.01, 0.01)) == Status::kInvalidArgument);
  CHECK(filter.updateGps(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()) == Status::kInvalidArgument);
  CHECK_FALSE(filter.insideGate(nan_pose, isotropicPoseCov(0.01, 0.01)));
}

TEST_CASE("predict, updates, gate and queries allocate nothing") {
  mapfix::PoseEkf filter;
  startAtOrigin(filter, growthConfig());
  const mapfix::Matrix6d cov = isotropicPoseCov(0.002, 0.01);
  const Eigen::Matrix3d ahrs = filter.config().level_R_model * filter.state().model_R_camera;
  std::size_t count = 0;
  bool all_ok = true;
  {
    mapfix::test::AllocationScope scope;
    for (int k = 1; k <= 20; ++k) {
      all_ok &= ok(filter.predict(1000 + k * 20000));
      all_ok &= ok(filter.predictWithAttitude(1000 + k * 20000 + 10000, ahrs));
      all_ok &= filter.insideGate(filter.cameraTModel(), cov);
      all_ok &= ok(filter.updatePose(filter.cameraTModel(), cov));
      all_ok &= ok(filter.updateAttitude(ahrs));
      all_ok &= ok(filter.updateGps(filter.state().p_model, 0.25 * Eigen::Matrix3d::Identity()));
      all_ok &= filter.poseCovariance().allFinite() && !filter.isLost();
    }
    count = scope.count();
  }
  CHECK(all_ok);
  CHECK(count == 0);
}

TEST_CASE("AHRS angles through level_frame.hpp: a yaw offset is a left Rz in the level frame") {
  const mapfix::RollPitchYaw truth{0.1, -0.2, 0.7};
  const mapfix::RollPitchYaw offset{0.1, -0.2, 0.7 + 0.5};
  const Eigen::Matrix3d level_R_camera = mapfix::cameraRLevel(truth).transpose();
  const Eigen::Matrix3d level_R_camera_off = mapfix::cameraRLevel(offset).transpose();
  CHECK((level_R_camera_off - mapfix::yawRotation(0.5) * level_R_camera).cwiseAbs().maxCoeff() < 1e-12);

  // The filter started from this attitude (Castle-simu's +y up) takes the angles as they are.
  mapfix::EkfConfig c = growthConfig();
  c.level_R_model = mapfix::levelRModel(mapfix::UpAxis::kPosY);
  mapfix::PoseEkf filter;
  REQUIRE(filter.configure(c) == Status::kOk);
  const Eigen::Matrix3d camera_R_model = mapfix::cameraRModel(truth, mapfix::UpAxis::kPosY);
  REQUIRE(filter.init(0, mapfix::Pose(camera_R_model, Eigen::Vector3d(0, 0, 2)),
                      isotropicPoseCov(0.01, 0.01)) == Status::kOk);
  REQUIRE(filter.updateAttitude(offset) == Status::kOk);
  CHECK(filter.state().ahrs_yaw_offset_rad == doctest::Approx(0.5).epsilon(1e-9));
  CHECK(filter.attitudeAid().innovation.head<2>().norm() < 1e-9);
  const Eigen::Vector3d down = mapfix::gravityDirectionInCamera(camera_R_model, mapfix::UpAxis::kPosY);
  CHECK((filter.gravityDirectionCamera() - down).norm() < 1e-12);
  REQUIRE(filter.predictWithAttitude(100000, offset) == Status::kOk);
  REQUIRE(filter.predictWithAttitude(200000, mapfix::RollPitchYaw{0.1, -0.2, 0.7 + 0.5 + 0.05}) ==
          Status::kOk);
  // Turning 0.05 rad about level down: the camera yaws by the same, whatever the offset.
  const Eigen::Matrix3d expected =
      mapfix::cameraRModel(mapfix::RollPitchYaw{0.1, -0.2, 0.75}, mapfix::UpAxis::kPosY);
  CHECK(mapfix::rotationErrorRad(filter.cameraTModel(), mapfix::Pose(expected, Eigen::Vector3d::Zero())) <
        1e-9);
}

TEST_CASE("velocity decay: a long prediction slows to a stop instead of running away") {
  mapfix::EkfConfig c = growthConfig();
  c.velocity_decay_s = 0.5;
  mapfix::PoseEkf decaying, constant;
  startAtOrigin(decaying, c);
  startAtOrigin(constant, growthConfig());
  // Both see the camera move along its x axis at 0.2 m/s: ten poses 0.1 s apart.
  const mapfix::Pose p0 = decaying.cameraTModel();
  for (int k = 1; k <= 10; ++k) {
    const mapfix::Pose moved(p0.rotation, p0.translation - p0.rotation * Eigen::Vector3d(0.02 * k, 0, 0));
    for (mapfix::PoseEkf* f : {&decaying, &constant}) {
      REQUIRE(f->predict(1000 + k * 100000) == Status::kOk);
      REQUIRE(f->updatePose(moved, isotropicPoseCov(0.002, 0.001)) == Status::kOk);
      REQUIRE(f->poseAid().fused);
    }
  }
  const double v_decaying = decaying.state().v_model.norm(), v_constant = constant.state().v_model.norm();
  CHECK(v_decaying > 0.1);
  CHECK(v_constant > 0.1);
  const Eigen::Vector3d c_decaying = decaying.state().p_model, c_constant = constant.state().p_model;
  REQUIRE(decaying.predict(1001000 + 5000000) == Status::kOk);  // 5 s = 10 time constants
  REQUIRE(constant.predict(1001000 + 5000000) == Status::kOk);
  // exp(-10) of the velocity is left, and the distance covered is tau * v (1 - exp(-10)).
  CHECK(decaying.state().v_model.norm() < 1e-4 * v_decaying + 1e-12);
  CHECK((decaying.state().p_model - c_decaying).norm() == doctest::Approx(0.5 * v_decaying).epsilon(1e-3));
  CHECK((constant.state().p_model - c_constant).norm() == doctest::Approx(5.0 * v_constant).epsilon(1e-9));
}

TEST_CASE("AHRS correlation time: samples within it weigh as one, so a biased AHRS is not averaged away") {
  mapfix::EkfConfig white = growthConfig(), correlated = growthConfig();
  correlated.ahrs_correlation_s = 5.0;
  double gain[2] = {0, 0};  // attitude information the AHRS samples added
  const mapfix::EkfConfig* configs[2] = {&white, &correlated};
  for (int i = 0; i < 2; ++i) {
    mapfix::PoseEkf filter;
    mapfix::EkfConfig c = *configs[i];
    c.angular_accel_noise_radps2 = 0.0;  // the attitude changes by the AHRS alone
    c.init_rate_std_radps = 1e-9;
    startAtOrigin(filter, c);
    const Eigen::Matrix3d ahrs = c.level_R_model * filter.state().model_R_camera;
    const double info0 = 1.0 / filter.covariance().block<3, 3>(mapfix::ekf::kAtt, mapfix::ekf::kAtt).trace();
    for (int k = 1; k <= 30; ++k) {  // one second at 30 Hz
      REQUIRE(filter.predict(1000 + k * 33333) == Status::kOk);
      REQUIRE(filter.updateAttitude(ahrs) == Status::kOk);
    }
    gain[i] = 1.0 / filter.covariance().block<3, 3>(mapfix::ekf::kAtt, mapfix::ekf::kAtt).trace() - info0;
  }
  // White: 30 samples add 30 samples' information; over a 5 s correlation time the 29 after the
  // first add 29 * (1 / 150) of it: about 1.2 samples in all.
  MESSAGE("attitude information gain white ", gain[0], " correlated ", gain[1]);
  CHECK(gain[1] > 0.0);
  CHECK(gain[0] > 10.0 * gain[1]);
}
