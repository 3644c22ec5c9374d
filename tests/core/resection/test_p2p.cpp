// Point-to-point resection: exact recovery, the seed's eq. 6.1 / 6.2 (typos fixed) against the CV
// form used here, covariance consistency, robust weights, degenerate inputs, no allocations.
#define EIGEN_RUNTIME_NO_MALLOC
#include "alloc_counter.hpp"
#include "mapfix_test.hpp"
#include "scene.hpp"

using mapfix::Status;

namespace {

mapfix::P2pResection makeSolver(std::size_t capacity = 64, mapfix::ResectionOptions o = {}) {
  mapfix::P2pResection s;
  REQUIRE(s.init(capacity, o) == Status::kOk);
  return s;
}

// The seed's eq. 6.1 with the denominators fixed (r13, r23, r33): photogrammetric image
// coordinates (y up, camera z toward the photographer) of a model point. r is the seed's matrix,
// whose COLUMNS are the image axes in model coordinates, and x0, y0 the principal point.
Eigen::Vector2d seedEq61(const Eigen::Matrix3d& r, const Eigen::Vector3d& centre, double f, double x0, double y0,
                         const Eigen::Vector3d& p, bool typo) {
  const Eigen::Vector3d d = p - centre;
  const double num_x = r(0, 0) * d.x() + r(1, 0) * d.y() + r(2, 0) * d.z();
  const double num_y = r(0, 1) * d.x() + r(1, 1) * d.y() + r(2, 1) * d.z();
  const double den = typo ? r(0, 2) * d.x() + r(0, 1) * d.y() + r(0, 2) * d.z()
                          : r(0, 2) * d.x() + r(1, 2) * d.y() + r(2, 2) * d.z();
  return {x0 - f * num_x / den, y0 - f * num_y / den};
}

}  // namespace

TEST_CASE("eq. 6.1 with r13, r23, r33 is the CV projection; the printed r13, r12, r13 is not") {
  std::mt19937 rng(21);
  const mapfix::Camera cam(rtest::intrinsics(false));
  // CV camera (x right, y down, z forward) to photogrammetric (x right, y up, z backward): S.
  const Eigen::Matrix3d s = Eigen::Vector3d(1, -1, -1).asDiagonal();
  int typo_off = 0;
  for (int i = 0; i < 100; ++i) {
    const mapfix::Pose pose = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
    const Eigen::Matrix3d r_seed = pose.rotation.transpose() * s;  // model_R_photo
    const Eigen::Vector3d p = rtest::Block::corners()[static_cast<std::size_t>(i % 8)];
    const Eigen::Vector2d uv = rtest::project(cam, pose, p);
    // Image coordinates in pixels about the principal point, y up: x = u - cx, y = cy - v.
    const Eigen::Vector2d xy = seedEq61(r_seed, pose.originOfInverse(), 700.0, 0.0, 0.0, p, false);
    CHECK(xy.x() == doctest::Approx(uv.x() - 320.0).epsilon(1e-12));
    CHECK(xy.y() == doctest::Approx(240.0 - uv.y()).epsilon(1e-12));
    const Eigen::Vector2d typo = seedEq61(r_seed, pose.originOfInverse(), 700.0, 0.0, 0.0, p, true);
    if ((typo - xy).norm() > 1.0) ++typo_off;
  }
  CHECK(typo_off > 90);
}

TEST_CASE("eq. 6.2 with x' multiplying the whole k1, k2, k3 bracket is the camera's radial model") {
  // Seed form (r0 = 0) in image units (pixels about the principal point): dx = x' (k1 r^2 + k2 r^4
  // + k3 r^6); with r in pixels the coefficients are the normalized ones over f^2, f^4, f^6.
  const mapfix::Intrinsics k = rtest::intrinsics(true);
  mapfix::Intrinsics radial = k;
  radial.distortion.p1 = radial.distortion.p2 = 0.0;
  const mapfix::Camera cam(radial);
  const double f = k.fx;
  const double k1 = k.distortion.k1 / (f * f), k2 = k.distortion.k2 / std::pow(f, 4), k3 = k.distortion.k3 / std::pow(f, 6);
  for (double x : {-300.0, -50.0, 10.0, 280.0}) {
    for (double y : {-200.0, 0.0, 150.0}) {
      const double r2 = x * x + y * y;
      const double bracket = k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
      const Eigen::Vector2d seed(x + x * bracket, y + y * bracket);
      const Eigen::Vector2d ours = f * cam.distort(Eigen::Vector2d(x / f, y / f));
      CHECK((seed - ours).norm() < 1e-9);
      // The printed form multiplies only the k1 term by x'.
      const double typo = x + x * k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
      if (std::abs(x) > 100) CHECK(std::abs(typo - seed.x()) > 1e-6);
    }
  }
}

TEST_CASE("P2P recovers the pose from exact data to 1e-9, with and without distortion") {
  std::mt19937 rng(22);
  const mapfix::P2pResection solver = makeSolver();
  for (bool distorted : {false, true}) {
    const mapfix::Camera cam(rtest::intrinsics(distorted));
    for (int trial = 0; trial < 50; ++trial) {
      const mapfix::Pose truth = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
      const auto obs = rtest::points(cam, truth, 20, rng, 0.0);
      const mapfix::ResectionResult r = solver.solve(cam, obs, rtest::perturb(truth, rng, 1.0, 0.1));
      REQUIRE(r.summary.status == Status::kOk);
      CHECK(mapfix::positionError(r.camera_T_model, truth) < 1e-9);
      CHECK(mapfix::rotationErrorRad(r.camera_T_model, truth) < 1e-9);
      CHECK(r.summary.final_cost < 1e-15);
      CHECK(r.summary.iterations < 15);
    }
  }
}

TEST_CASE("P2P with interior orientation recovers f, cx, cy, k1..k3 and the pose from exact data") {
  std::mt19937 rng(23);
  const mapfix::P2pResection solver = makeSolver();
  const mapfix::Intrinsics k_true = rtest::intrinsics(true);
  const mapfix::Camera cam(k_true);
  for (int trial = 0; trial < 20; ++trial) {
    const mapfix::Pose truth = rtest::randomPose(rng, rtest::Block::centre(), 12.0);
    const auto obs = rtest::points(cam, truth, 40, rng, 0.0);
    mapfix::Intrinsics guess = k_true;
    guess.fx = guess.fy = 680.0;
    guess.cx += 6.0;
    guess.cy -= 4.0;
    guess.distortion.k1 = guess.distortion.k2 = guess.distortion.k3 = 0.0;
    mapfix::IntrinsicsEstimate est;
    const mapfix::ResectionResult r = solver.solveWithIntrinsics(guess, obs, rtest::perturb(truth, rng, 0.3, 0.03), &est);
    REQUIRE(r.summary.status == Status::kOk);
    CHECK(mapfix::positionError(r.camera_T_model, truth) < 1e-9);
    CHECK(mapfix::rotationErrorRad(r.camera_T_model, truth) < 1e-9);
    CHECK(est.intrinsics.fx == doctest::Approx(700.0).epsilon(1e-10));
    CHECK(est.intrinsics.fy == doctest::Approx(700.0).epsilon(1e-10));
    CHECK(est.intrinsics.cx == doctest::Approx(320.0).epsilon(1e-10));
    CHECK(est.intrinsics.cy == doctest::Approx(240.0).epsilon(1e-10));
    CHECK(std::abs(est.intrinsics.distortion.k1 - k_true.distortion.k1) < 1e-8);
    CHECK(std::abs(est.intrinsics.distortion.k2 - k_true.distortion.k2) < 1e-7);
    CHECK(std::abs(est.intrinsics.distortion.k3 - k_true.distortion.k3) < 1e-6);
  }
}

TEST_CASE("P2P covariance is consistent: NEES over 1000 noisy trials within chi-square bounds") {
  std::mt19937 rng(24);
  mapfix::ResectionOptions o;
  o.a_priori_variance = true;
  const mapfix::P2pResection solver = makeSolver(64, o);
  const mapfix::Camera cam(rtest::intrinsics(true));
  constexpr int kTrials = 1000;
  double sum_nees = 0.0, sum_sigma0 = 0.0;
  int converged = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const mapfix::Pose truth = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
    const auto obs = rtest::points(cam, truth, 20, rng, 0.5);
    const mapfix::ResectionResult r = solver.solve(cam, obs, rtest::perturb(truth, rng, 0.5, 0.05));
    if (!r.ok()) continue;
    ++converged;
    sum_nees += rtest::nees(r, truth);
    sum_sigma0 += r.summary.final_cost / r.summary.redundancy;
  }
  CHECK(converged == kTrials);
  // The sum of kTrials independent chi-square(6) is chi-square(6 kTrials): two-sided 99.9 %.
  const double lo = rtest::chiSquareQuantile(6.0 * kTrials, -3.29), hi = rtest::chiSquareQuantile(6.0 * kTrials, 3.29);
  MESSAGE("P2P mean NEES " << sum_nees / kTrials << " (bounds " << lo / kTrials << " .. " << hi / kTrials << ")");
  CHECK(sum_nees > lo);
  CHECK(sum_nees < hi);
  // The a posteriori variance factor averages to 1 when the sigmas are right.
  CHECK(sum_sigma0 / kTrials == doctest::Approx(1.0).epsilon(0.03));
}

TEST_CASE("P2P with Huber or Tukey IRLS rejects gross outliers that ruin plain least squares") {
  std::mt19937 rng(25);
  const mapfix::Camera cam(rtest::intrinsics(false));
  mapfix::ResectionOptions huber, tukey;
  huber.loss = mapfix::RobustLoss::kHuber;
  tukey.loss = mapfix::RobustLoss::kTukey;
  tukey.robust_threshold = 4.685;
  const mapfix::P2pResection plain = makeSolver(), robust_h = makeSolver(64, huber), robust_t = makeSolver(64, tukey);
  double err_plain = 0, err_h = 0, err_t = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const mapfix::Pose truth = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
    auto obs = rtest::points(cam, truth, 30, rng, 0.5);
    for (int i = 0; i < 4; ++i) obs[static_cast<std::size_t>(3 + 7 * i)].uv_px += Eigen::Vector2d(40.0, -30.0);
    const mapfix::Pose init = rtest::perturb(truth, rng, 0.2, 0.02);
    const auto rp = plain.solve(cam, obs, init), rh = robust_h.solve(cam, obs, init), rt = robust_t.solve(cam, obs, init);
    REQUIRE(rp.ok());
    REQUIRE(rh.ok());
    REQUIRE(rt.ok());
    err_plain += mapfix::positionError(rp.camera_T_model, truth);
    err_h += mapfix::positionError(rh.camera_T_model, truth);
    err_t += mapfix::positionError(rt.camera_T_model, truth);
  }
  MESSAGE("mean position error: plain " << err_plain / 20 << " m, Huber " << err_h / 20 << " m, Tukey " << err_t / 20 << " m");
  CHECK(err_h < 0.5 * err_plain);
  CHECK(err_t < 0.2 * err_plain);
}

TEST_CASE("P2P degenerate and invalid inputs are reported, the pose stays finite") {
  std::mt19937 rng(26);
  const mapfix::Camera cam(rtest::intrinsics(false));
  const mapfix::P2pResection solver = makeSolver(16);
  const mapfix::Pose truth = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
  auto obs = rtest::points(cam, truth, 12, rng, 0.0);

  SUBCASE("collinear points") {
    for (std::size_t i = 0; i < obs.size(); ++i) {
      obs[i].p_model = Eigen::Vector3d(1, 2, 3) + double(i) * Eigen::Vector3d(0.5, 0.1, 0.2);
      obs[i].uv_px = rtest::project(cam, truth, obs[i].p_model);
    }
    const auto r = solver.solve(cam, obs, truth);
    CHECK(r.summary.status == Status::kDegenerate);
    CHECK(r.summary.degeneracy == mapfix::Degeneracy::kCollinearPoints);
    CHECK(r.camera_T_model.isFinite());
  }
  SUBCASE("too few points") {
    const auto r = solver.solve(cam, mapfix::Span<const mapfix::PointObservation>(obs.data(), 2), truth);
    CHECK(r.summary.status == Status::kDegenerate);
    CHECK(r.summary.degeneracy == mapfix::Degeneracy::kTooFewObservations);
  }
  SUBCASE("more points than init() sized for") {
    auto many = rtest::points(cam, truth, 17, rng, 0.0);
    CHECK(solver.solve(cam, many, truth).summary.status == Status::kCapacityExceeded);
  }
  SUBCASE("NaN observation or sigma") {
    obs[3].uv_px.x() = std::nan("");
    CHECK(solver.solve(cam, obs, truth).summary.status == Status::kInvalidArgument);
    obs[3].uv_px.x() = 10.0;
    obs[4].sigma_px = 0.0;
    CHECK(solver.solve(cam, obs, truth).summary.status == Status::kInvalidArgument);
  }
  SUBCASE("initial pose behind the points") {
    const mapfix::Pose behind(Eigen::Matrix3d(Eigen::Vector3d(1, -1, -1).asDiagonal()) * truth.rotation,
                              Eigen::Vector3d(1, -1, -1).asDiagonal() * truth.translation);
    const auto r = solver.solve(cam, obs, behind);
    CHECK(r.summary.status == Status::kInvalidArgument);
    CHECK(r.camera_T_model.isFinite());
  }
  SUBCASE("interior orientation from coplanar points") {
    for (auto& ob : obs) {
      ob.p_model.z() = 0.0;
      ob.uv_px = rtest::project(cam, truth, ob.p_model);
    }
    mapfix::IntrinsicsEstimate est;
    const auto r = solver.solveWithIntrinsics(rtest::intrinsics(false), obs, truth, &est);
    CHECK(r.summary.status == Status::kDegenerate);
    CHECK(r.summary.degeneracy == mapfix::Degeneracy::kCoplanarPoints);
    CHECK(est.intrinsics.fx == 700.0);
  }
  SUBCASE("uninitialised solver") {
    const mapfix::P2pResection none;
    CHECK(none.solve(cam, obs, truth).summary.status == Status::kInvalidArgument);
  }
}

TEST_CASE("P2P stops at the iteration limit and says so") {
  std::mt19937 rng(27);
  mapfix::ResectionOptions o;
  o.max_iterations = 1;
  const mapfix::P2pResection solver = makeSolver(64, o);
  const mapfix::Camera cam(rtest::intrinsics(false));
  const mapfix::Pose truth = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
  const auto obs = rtest::points(cam, truth, 20, rng, 0.3);
  const auto r = solver.solve(cam, obs, rtest::perturb(truth, rng, 1.0, 0.1));
  CHECK(r.summary.status == Status::kNotConverged);
  CHECK(r.summary.iterations == 1);
  CHECK(r.summary.final_cost < r.summary.initial_cost);
}

TEST_CASE("P2P solve allocates nothing") {
  std::mt19937 rng(28);
  const mapfix::Camera cam(rtest::intrinsics(true));
  mapfix::ResectionOptions o;
  o.loss = mapfix::RobustLoss::kHuber;
  const mapfix::P2pResection solver = makeSolver(64, o);
  const mapfix::Pose truth = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
  const auto obs = rtest::points(cam, truth, 20, rng, 0.5);
  const mapfix::Pose init = rtest::perturb(truth, rng, 0.5, 0.05);
  mapfix::IntrinsicsEstimate est;
  std::size_t count = 0;
  bool ok6 = false, ok12 = false;
  {
    Eigen::internal::set_is_malloc_allowed(false);
    mapfix::test::AllocationScope scope;
    ok6 = solver.solve(cam, obs, init).ok();
    ok12 = solver.solveWithIntrinsics(cam.intrinsics(), obs, init, &est).ok();
    count = scope.count();
    Eigen::internal::set_is_malloc_allowed(true);
  }
  CHECK(ok6);
  CHECK(ok12);
  CHECK(count == 0);
}
