// The Scalar P2P (p2p_float.hpp) in float and double: exact recovery (1e-4 in float, 1e-9 in
// double), its Jacobians against finite differences, agreement with the double reference
// P2pResection on noisy data, a georeferenced model, consistency of its covariance, refusals,
// and no allocations.
#define EIGEN_RUNTIME_NO_MALLOC
#include <vector>

#include "alloc_counter.hpp"
#include "mapfix/resection/p2p_float.hpp"
#include "mapfix_test.hpp"
#include "scene.hpp"

using mapfix::Status;

namespace {

template <typename Scalar>
struct Solver {
  std::vector<unsigned char> memory =
      std::vector<unsigned char>(mapfix::ScalarP2pResection<Scalar>::arenaBytes(64));
  mapfix::Arena arena{memory.data(), memory.size()};
  mapfix::ScalarP2pResection<Scalar> p2p;
  explicit Solver(const mapfix::ResectionOptions& o = {}) { REQUIRE(p2p.init(arena, 64, o) == Status::kOk); }
};

// tolerance without distortion; with it, the solve undistorts the pixels first (Camera::undistort,
// to ~1e-10 px here), which bounds the double instantiation's recovery at a few 1e-9.
template <typename Scalar>
void exactRecovery(double tolerance, double distorted_tolerance) {
  std::mt19937 rng(31);
  Solver<Scalar> s;
  for (bool distorted : {false, true}) {
    const mapfix::Camera cam(rtest::intrinsics(distorted));
    for (int trial = 0; trial < 50; ++trial) {
      const mapfix::Pose truth = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
      const auto obs = rtest::points(cam, truth, 20, rng, 0.0);
      const mapfix::ResectionResult r = s.p2p.solve(cam, obs, rtest::perturb(truth, rng, 1.0, 0.1));
      REQUIRE(r.summary.status == Status::kOk);
      CHECK(mapfix::positionError(r.camera_T_model, truth) < (distorted ? distorted_tolerance : tolerance));
      CHECK(mapfix::rotationErrorRad(r.camera_T_model, truth) <
            (distorted ? distorted_tolerance : tolerance));
      CHECK(r.summary.iterations < 15);
    }
  }
}

}  // namespace

TEST_CASE("float P2P recovers the pose from exact data to 1e-4 (double instantiation: 1e-9)") {
  exactRecovery<float>(1e-4, 1e-4);
  exactRecovery<double>(1e-9, 1e-8);
}

TEST_CASE("float P2P: the pinhole residual's Jacobian equals finite differences") {
  std::mt19937 rng(32);
  std::uniform_real_distribution<double> u(0.0, 8.0);
  using V3 = Eigen::Vector3f;
  using V2 = Eigen::Vector2f;
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const mapfix::Pose pose = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
    const V3 p = Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<float>();
    const V2 obs(300, 200);
    const Eigen::Matrix3f r = pose.rotation.cast<float>();
    const V3 t = pose.translation.cast<float>();
    V2 res = V2::Zero();
    Eigen::Matrix<float, 2, 6> j = Eigen::Matrix<float, 2, 6>::Zero();
    REQUIRE(mapfix::pinholeResidual<float>(700, 700, 320, 240, r, t, p, obs, 1e-6f, &res, &j));
    // Central differences in double of the same function: float differences would drown in
    // rounding at any step small enough for the curvature.
    Eigen::Matrix<double, 2, 6> num;
    for (int i = 0; i < 6; ++i) {
      mapfix::Vector6d d = mapfix::Vector6d::Zero();
      d[i] = 1e-6;
      Eigen::Vector2d plus = Eigen::Vector2d::Zero(), minus = Eigen::Vector2d::Zero();  // armhf g++ warns otherwise
      const mapfix::Pose a = mapfix::retract(pose, d), b = mapfix::retract(pose, -d);
      REQUIRE(mapfix::pinholeResidual<double>(700, 700, 320, 240, a.rotation, a.translation, p.cast<double>(),
                                              obs.cast<double>(), 1e-6, &plus, nullptr));
      REQUIRE(mapfix::pinholeResidual<double>(700, 700, 320, 240, b.rotation, b.translation, p.cast<double>(),
                                              obs.cast<double>(), 1e-6, &minus, nullptr));
      num.col(i) = (plus - minus) / 2e-6;
    }
    // float keeps ~7 digits of the analytic Jacobian.
    CHECK((j.cast<double>() - num).norm() <= 1e-5 * (1.0 + num.norm()));
    ++checked;
  }
  CHECK(checked == 200);
}

TEST_CASE("float P2P agrees with the double reference on noisy data, to far below the noise") {
  std::mt19937 rng(33);
  Solver<float> s;
  mapfix::P2pResection reference;
  REQUIRE(reference.init(64) == Status::kOk);
  const mapfix::Camera cam(rtest::intrinsics(true));
  for (int trial = 0; trial < 100; ++trial) {
    const mapfix::Pose truth = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
    const auto obs = rtest::points(cam, truth, 20, rng, 0.5);
    const mapfix::Pose init = rtest::perturb(truth, rng, 0.5, 0.05);
    const mapfix::ResectionResult f = s.p2p.solve(cam, obs, init);
    const mapfix::ResectionResult d = reference.solve(cam, obs, init);
    REQUIRE(f.ok());
    REQUIRE(d.ok());
    // The noise moves the pose by centimetres; float and the first-order lens whitening by
    // well under a millimetre. The covariances agree too.
    CHECK(mapfix::positionError(f.camera_T_model, d.camera_T_model) < 5e-4);
    CHECK(mapfix::rotationErrorRad(f.camera_T_model, d.camera_T_model) < 2e-5);
    CHECK(f.std_dev.position_3d_m == doctest::Approx(d.std_dev.position_3d_m).epsilon(0.02));
  }
}

TEST_CASE("float P2P keeps its precision on a georeferenced model (UTM-sized coordinates)") {
  std::mt19937 rng(34);
  Solver<float> s;
  const mapfix::Camera cam(rtest::intrinsics(false));
  const Eigen::Vector3d offset(512345.0, 5412345.0, 300.0);  // metres, as a UTM model has them
  for (int trial = 0; trial < 20; ++trial) {
    const mapfix::Pose local = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
    auto obs = rtest::points(cam, local, 20, rng, 0.0);
    for (mapfix::PointObservation& ob : obs) ob.p_model += offset;
    // camera_T_geo = camera_T_local * translate(-offset).
    const mapfix::Pose truth(local.rotation, local.translation - local.rotation * offset);
    const mapfix::ResectionResult r = s.p2p.solve(cam, obs, rtest::perturb(truth, rng, 1.0, 0.1));
    REQUIRE(r.ok());
    CHECK(mapfix::positionError(r.camera_T_model, truth) < 1e-4);
    CHECK(mapfix::rotationErrorRad(r.camera_T_model, truth) < 1e-4);
  }
}

TEST_CASE("float P2P covariance is consistent: NEES over 1000 noisy trials within chi-square bounds") {
  std::mt19937 rng(35);
  mapfix::ResectionOptions o;
  o.a_priori_variance = true;
  Solver<float> s(o);
  const mapfix::Camera cam(rtest::intrinsics(true));
  constexpr int kTrials = 1000;
  double sum_nees = 0.0;
  int converged = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const mapfix::Pose truth = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
    const auto obs = rtest::points(cam, truth, 20, rng, 0.5);
    const mapfix::ResectionResult r = s.p2p.solve(cam, obs, rtest::perturb(truth, rng, 0.5, 0.05));
    if (!r.ok()) continue;
    ++converged;
    sum_nees += rtest::nees(r, truth);
  }
  CHECK(converged == kTrials);
  const double lo = rtest::chiSquareQuantile(6.0 * kTrials, -3.29),
               hi = rtest::chiSquareQuantile(6.0 * kTrials, 3.29);
  MESSAGE("float P2P mean NEES " << sum_nees / kTrials << " (bounds " << lo / kTrials << " .. "
                                 << hi / kTrials << ")");
  CHECK(sum_nees > lo);
  CHECK(sum_nees < hi);
}

TEST_CASE("float P2P refuses degenerate and invalid inputs, the pose stays finite") {
  std::mt19937 rng(36);
  Solver<float> s;
  const mapfix::Camera cam(rtest::intrinsics(false));
  const mapfix::Pose truth = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
  auto obs = rtest::points(cam, truth, 20, rng, 0.0);
  std::vector<mapfix::PointObservation> collinear;
  for (int i = 0; i < 6; ++i) {
    mapfix::PointObservation ob = obs[0];
    ob.p_model = Eigen::Vector3d(i, 0, 0);
    collinear.push_back(ob);
  }
  mapfix::ResectionResult r = s.p2p.solve(cam, collinear, truth);
  // Exactly collinear points pass the spread test by rounding; the rank test catches them.
  CHECK(r.summary.status == Status::kDegenerate);
  CHECK((r.summary.degeneracy == mapfix::Degeneracy::kCollinearPoints ||
         r.summary.degeneracy == mapfix::Degeneracy::kRankDeficient));
  CHECK(r.camera_T_model.isFinite());
  r = s.p2p.solve(cam, mapfix::Span<const mapfix::PointObservation>(obs.data(), 2), truth);
  CHECK(r.summary.status == Status::kDegenerate);
  std::vector<mapfix::PointObservation> too_many(65, obs[0]);
  CHECK(s.p2p.solve(cam, too_many, truth).summary.status == Status::kCapacityExceeded);
  obs[3].uv_px.x() = std::nan("");
  CHECK(s.p2p.solve(cam, obs, truth).summary.status == Status::kInvalidArgument);
  mapfix::ScalarP2pResection<float> uninitialized;
  CHECK(uninitialized.solve(cam, obs, truth).summary.status == Status::kInvalidArgument);
}

TEST_CASE("float P2P solve allocates nothing") {
  std::mt19937 rng(37);
  mapfix::ResectionOptions o;
  o.loss = mapfix::RobustLoss::kTukey;
  Solver<float> s(o);
  const mapfix::Camera cam(rtest::intrinsics(true));
  const mapfix::Pose truth = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
  const auto obs = rtest::points(cam, truth, 20, rng, 0.5);
  const mapfix::Pose init = rtest::perturb(truth, rng, 0.5, 0.05);
  std::size_t count = 0;
  bool ok = false;
  {
    Eigen::internal::set_is_malloc_allowed(false);
    mapfix::test::AllocationScope scope;
    ok = s.p2p.solve(cam, obs, init).ok();
    count = scope.count();
    Eigen::internal::set_is_malloc_allowed(true);
  }
  CHECK(ok);
  CHECK(count == 0);
}
