// Statistical tests: NEES over many simulated runs whose truth follows the filter's own process
// model, and gate acceptance rates. Seeds are fixed, so each outcome is deterministic.
#include <cmath>

#include "fuse_test_util.hpp"
#include "mapfix/fuse/aid_sources.hpp"
#include "mapfix/fuse/chi_square.hpp"
#include "mapfix/fuse/ekf.hpp"
#include "mapfix_test.hpp"

namespace {

using mapfix::EkfState;
namespace ekf = mapfix::ekf;

constexpr double kDt = 0.05;
constexpr std::int64_t kDtUs = 50000;

mapfix::EkfConfig simConfig() {
  mapfix::EkfConfig c;
  c.accel_noise_mps2 = 0.5;
  c.angular_accel_noise_radps2 = 0.2;
  c.init_velocity_std_mps = 0.3;
  c.init_rate_std_radps = 0.1;
  c.ahrs_tilt_std_rad = 0.01;
  c.ahrs_yaw_std_rad = 0.02;
  c.yaw_offset_drift_radps = 1e-3;
  c.level_R_model << 0, 0, 1, 1, 0, 0, 0, 1, 0;  // some fixed level frame (a proper rotation)
  c.gate_probability = 0.9999;                   // consistency runs must not gate inliers away
  return c;
}

// Truth propagation with the filter's discrete process model and noise (pair noise per axis).
void propagateTruth(EkfState& x, const mapfix::EkfConfig& c, mapfix::test::Gaussian& g) {
  Eigen::Matrix2d pair;
  pair << kDt * kDt * kDt / 3, kDt * kDt / 2, kDt * kDt / 2, kDt;
  Eigen::Vector3d n_att, n_rate;
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Vector2d n = g.sample<2>(c.accel_noise_mps2 * c.accel_noise_mps2 * pair);
    const Eigen::Vector2d m = g.sample<2>(c.angular_accel_noise_radps2 * c.angular_accel_noise_radps2 * pair);
    x.p_model(axis) += x.v_model(axis) * kDt + n(0);
    x.v_model(axis) += n(1);
    n_att(axis) = m(0);
    n_rate(axis) = m(1);
  }
  x.model_R_camera = x.model_R_camera * mapfix::expSO3(x.w_camera * kDt) * mapfix::expSO3(n_att);
  x.w_camera += n_rate;
  x.ahrs_yaw_offset_rad += c.yaw_offset_drift_radps * std::sqrt(kDt) * g();
}

struct Run {
  mapfix::PoseEkf filter;
  EkfState truth;
};

void startRun(Run& run, const mapfix::EkfConfig& c, const mapfix::Matrix6d& pose_cov,
              mapfix::test::Gaussian& g) {
  REQUIRE(run.filter.configure(c) == mapfix::Status::kOk);
  const EkfState nominal = g.state();
  REQUIRE(run.filter.init(0, nominal.cameraTModel(), pose_cov) == mapfix::Status::kOk);
  // Truth drawn from the filter's prior (the yaw offset has none: the first AHRS sample sets it).
  mapfix::EkfVector dx = g.sample<ekf::kDim>(run.filter.covariance());
  dx(ekf::kYawOffset) = 0.0;
  run.truth = mapfix::boxPlus(run.filter.state(), dx);
  run.truth.ahrs_yaw_offset_rad = 0.4;
}

double nees(const Run& run, int dims) {
  const mapfix::EkfVector e = mapfix::test::stateError(run.truth, run.filter.state());
  const Eigen::MatrixXd p = run.filter.covariance().topLeftCorner(dims, dims);
  const Eigen::VectorXd ed = e.head(dims);
  return ed.dot(p.ldlt().solve(ed));
}

// Bounds of the mean of `runs` NEES values of `dims` degrees of freedom, two-sided 99.9 %.
void checkMeanNees(double sum, int runs, int dims) {
  const double lo = mapfix::chiSquareQuantile(0.0005, runs * dims) / runs;
  const double hi = mapfix::chiSquareQuantile(0.9995, runs * dims) / runs;
  const double mean = sum / runs;
  MESSAGE("mean NEES " << mean << " over " << runs << " runs, " << dims << " dof, 99.9% bounds [" << lo
                       << ", " << hi << "]");
  CAPTURE(lo);
  CAPTURE(hi);
  CHECK(mean > lo);
  CHECK(mean < hi);
}

// Runs kRuns simulations of `steps` steps; `update(run, g, pose_cov, k)` predicts to step k and
// fuses its measurements. Checks the mean NEES at step `check_step` and at the end.
template <typename Update>
void checkNees(std::uint64_t seed, int steps, int check_step, int dims, Update update) {
  constexpr int kRuns = 300;
  mapfix::test::Gaussian g(seed);
  const mapfix::EkfConfig c = simConfig();
  double sum_check = 0, sum_end = 0;
  for (int r = 0; r < kRuns; ++r) {
    Run run;
    const mapfix::Matrix6d pose_cov = g.covariance<6>(0.01);
    startRun(run, c, pose_cov, g);
    for (int k = 1; k <= steps; ++k) {
      propagateTruth(run.truth, c, g);
      update(run, g, pose_cov, k);
      if (k == check_step) sum_check += nees(run, dims);
    }
    sum_end += nees(run, dims);
  }
  checkMeanNees(sum_check, kRuns, dims);
  checkMeanNees(sum_end, kRuns, dims);
}

void predictCv(Run& run, int k) { REQUIRE(run.filter.predict(k * kDtUs) == mapfix::Status::kOk); }

void fusePose(Run& run, mapfix::test::Gaussian& g, const mapfix::Matrix6d& pose_cov) {
  const mapfix::Pose z = mapfix::test::measurePose(run.truth, g.sample<6>(pose_cov));
  REQUIRE(run.filter.updatePose(z, pose_cov) == mapfix::Status::kOk);
}

}  // namespace

TEST_CASE("NEES of pose-updated constant-velocity runs is chi-square consistent") {
  checkNees(21, 40, 20, 12, [](Run& run, mapfix::test::Gaussian& g, const mapfix::Matrix6d& cov, int k) {
    predictCv(run, k);
    fusePose(run, g, cov);
  });
}

TEST_CASE("NEES with AHRS (unknown yaw offset), GPS and a prediction-only gap") {
  const mapfix::EkfConfig c = simConfig();
  const Eigen::Matrix3d gps_cov = Eigen::Vector3d(0.3, 0.3, 0.5).cwiseAbs2().asDiagonal();
  auto update = [&](Run& run, mapfix::test::Gaussian& g, const mapfix::Matrix6d& cov, int k) {
    predictCv(run, k);
    const Eigen::Vector3d e(c.ahrs_tilt_std_rad * g(), c.ahrs_tilt_std_rad * g(), c.ahrs_yaw_std_rad * g());
    const Eigen::Matrix3d ahrs = mapfix::expSO3(e) * mapfix::yawRotation(run.truth.ahrs_yaw_offset_rad) *
                                 c.level_R_model * run.truth.model_R_camera;
    REQUIRE(run.filter.updateAttitude(ahrs) == mapfix::Status::kOk);
    if (k % 5 == 0) {
      const Eigen::Vector3d gps = run.truth.p_model + gps_cov.cwiseSqrt() * g.vector<3>();
      REQUIRE(run.filter.updateGps(gps, gps_cov) == mapfix::Status::kOk);
    }
    if (k <= 20 || k > 35) fusePose(run, g, cov);  // steps 21-35: prediction and AHRS only
  };
  checkNees(22, 60, 35, ekf::kDim, update);
}

TEST_CASE("NEES with the autopilot-attitude prediction and a pose every second frame") {
  const mapfix::EkfConfig c = simConfig();
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();  // the AHRS's slowly wandering attitude error
  auto update = [&](Run& run, mapfix::test::Gaussian& g, const mapfix::Matrix6d& cov, int k) {
    if (k == 1) drift.setZero();
    drift += c.attitude_increment_std_rad * g.vector<3>();
    const Eigen::Matrix3d ahrs =
        mapfix::yawRotation(0.3) * c.level_R_model * run.truth.model_R_camera * mapfix::expSO3(drift);
    REQUIRE(run.filter.predictWithAttitude(k * kDtUs, ahrs) == mapfix::Status::kOk);
    if (k % 2 == 0) fusePose(run, g, cov);
  };
  // Position, velocity and attitude: the rate is re-measured from each increment, not tracked.
  checkNees(25, 40, 21, 9, update);
}

TEST_CASE("pose gate accepts inliers at the configured rate and rejects outliers") {
  mapfix::test::Gaussian g(23);
  mapfix::EkfConfig c = simConfig();
  c.gate_probability = 0.99;
  mapfix::PoseEkf filter;
  REQUIRE(filter.configure(c) == mapfix::Status::kOk);
  const mapfix::Matrix6d meas_cov = g.covariance<6>(0.02);
  REQUIRE(filter.init(0, g.state().cameraTModel(), g.covariance<6>(0.03)) == mapfix::Status::kOk);
  REQUIRE(filter.predict(200000) == mapfix::Status::kOk);
  // Outliers sit 12 standard deviations of the innovation away along x: d^2 >= 144 > the gate.
  const double shift_m = 12.0 * std::sqrt((filter.poseCovariance() + meas_cov)(3, 3));
  constexpr int kTrials = 4000;
  int inliers_rejected = 0, outliers_accepted = 0;
  for (int i = 0; i < kTrials; ++i) {
    const EkfState truth = mapfix::boxPlus(filter.state(), g.sample<ekf::kDim>(filter.covariance()));
    const mapfix::Pose z = mapfix::test::measurePose(truth, g.sample<6>(meas_cov));
    if (!filter.insideGate(z, meas_cov)) ++inliers_rejected;
    const mapfix::Pose outlier(z.rotation, z.translation + Eigen::Vector3d(shift_m, 0, 0));
    if (filter.insideGate(outlier, meas_cov)) ++outliers_accepted;
  }
  // 1 % expected: 40 of 4000, binomial sd 6.3; +-4 sd.
  CHECK(inliers_rejected > 15);
  CHECK(inliers_rejected < 65);
  CHECK(outliers_accepted == 0);
}

TEST_CASE("a gate-rejected update leaves the filter untouched and reports its test ratio") {
  mapfix::test::Gaussian g(24);
  mapfix::PoseEkf filter;
  REQUIRE(filter.configure(simConfig()) == mapfix::Status::kOk);
  const mapfix::Matrix6d cov = g.covariance<6>(0.01);
  REQUIRE(filter.init(0, g.state().cameraTModel(), cov) == mapfix::Status::kOk);
  const mapfix::EkfMatrix p_before = filter.covariance();
  const mapfix::Pose before = filter.cameraTModel();
  const mapfix::Pose far(before.rotation, before.translation + Eigen::Vector3d(0, 0, 2.0));
  const double ratio = filter.poseTestRatio(far, cov);
  REQUIRE(filter.updatePose(far, cov) == mapfix::Status::kOk);
  CHECK(filter.poseAid().rejected);
  CHECK_FALSE(filter.poseAid().fused);
  CHECK(filter.poseAid().test_ratio == doctest::Approx(ratio));
  CHECK(ratio > 1.0);
  CHECK(filter.covariance() == p_before);
  CHECK(filter.cameraTModel().translation == before.translation);
  // An inlier passes with ratio < 1 and shrinks the pose covariance.
  REQUIRE(filter.updatePose(before, cov) == mapfix::Status::kOk);
  CHECK(filter.poseAid().fused);
  CHECK(filter.poseAid().test_ratio < 1.0);
  CHECK(filter.poseCovariance().trace() < cov.trace());
}
