// Point-to-line resection with the Schur-complement elimination of the line parameters.
#define EIGEN_RUNTIME_NO_MALLOC
#include "alloc_counter.hpp"
#include "mapfix_test.hpp"
#include "scene.hpp"

using mapfix::Status;

namespace {

struct P2lFixture {
  alignas(16) unsigned char memory[16384];
  mapfix::Arena arena{memory, sizeof(memory)};
  mapfix::P2lResection solver;
  explicit P2lFixture(mapfix::ResectionOptions o = {}, std::size_t max_points = 64) {
    REQUIRE(solver.init(arena, max_points, 16, o) == Status::kOk);
  }
};

}  // namespace

TEST_CASE("P2L recovers the pose and the model points from exact data to 1e-9") {
  std::mt19937 rng(31);
  P2lFixture fx;
  for (bool distorted : {false, true}) {
    const mapfix::Camera cam(rtest::intrinsics(distorted));
    for (int trial = 0; trial < 50; ++trial) {
      const mapfix::Pose truth = rtest::randomLinePose(rng, rtest::Block::centre(), 25.0, rtest::Block::kZ);
      // The seed's minimum-plus: 4 lines (2 horizontal, 2 vertical), 2 points each, on part of each edge.
      const rtest::LineScene s = rtest::lineScene(cam, truth, 4, 2, rng, 0.0, 0.15, 0.8);
      mapfix::LinePointEstimate est[8];
      const mapfix::ResectionResult r =
          fx.solver.solve(cam, s.lines, s.points, rtest::perturb(truth, rng, 0.3, 0.03), est);
      INFO("iterations " << r.summary.iterations << ", final cost " << r.summary.final_cost);
      REQUIRE(r.summary.status == Status::kOk);
      CHECK(mapfix::positionError(r.camera_T_model, truth) < 1e-9);
      CHECK(mapfix::rotationErrorRad(r.camera_T_model, truth) < 1e-9);
      for (std::size_t i = 0; i < s.points.size(); ++i) CHECK((est[i].p_model - s.truth[i]).norm() < 1e-8);
      CHECK(r.summary.redundancy == 16 - 6 - 8);
    }
  }
}

TEST_CASE("P2L covariance is consistent: NEES over 1000 noisy trials within chi-square bounds") {
  std::mt19937 rng(32);
  mapfix::ResectionOptions o;
  o.a_priori_variance = true;
  P2lFixture fx(o);
  const mapfix::Camera cam(rtest::intrinsics(true));
  constexpr int kTrials = 1000;
  double sum_nees = 0.0, sum_t_nees = 0.0;
  int converged = 0, t_count = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const mapfix::Pose truth = rtest::randomLinePose(rng, rtest::Block::centre(), 25.0, rtest::Block::kZ);
    const rtest::LineScene s = rtest::lineScene(cam, truth, 6, 3, rng, 0.5, 0.1, 0.9);
    mapfix::LinePointEstimate est[18];
    const mapfix::ResectionResult r = fx.solver.solve(cam, s.lines, s.points, rtest::perturb(truth, rng, 0.3, 0.03), est);
    if (!r.ok()) {
      continue;
    }
    ++converged;
    sum_nees += rtest::nees(r, truth);
    // Each estimated t against the truth's t, with its own standard deviation.
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const double t_true = s.lines[s.points[i].line].parameterOf(s.truth[i]);
      const double z = (est[i].t - t_true) / est[i].sigma_t_m;
      sum_t_nees += z * z;
      ++t_count;
    }
  }
  CHECK(converged == kTrials);
  const double lo = rtest::chiSquareQuantile(6.0 * kTrials, -3.29), hi = rtest::chiSquareQuantile(6.0 * kTrials, 3.29);
  MESSAGE("P2L mean NEES " << sum_nees / kTrials << " (bounds " << lo / kTrials << " .. " << hi / kTrials << ")");
  CHECK(sum_nees > lo);
  CHECK(sum_nees < hi);
  // The t's of one trial are correlated through the pose, so only the mean is checked (loosely).
  MESSAGE("P2L mean normalized t error squared " << sum_t_nees / t_count);
  CHECK(sum_t_nees / t_count == doctest::Approx(1.0).epsilon(0.1));
}

TEST_CASE("P2L degenerate and invalid inputs are reported, the pose stays finite") {
  std::mt19937 rng(33);
  P2lFixture fx({}, 12);
  const mapfix::Camera cam(rtest::intrinsics(false));
  const mapfix::Pose truth = rtest::randomLinePose(rng, rtest::Block::centre(), 25.0, rtest::Block::kZ);
  rtest::LineScene s = rtest::lineScene(cam, truth, 4, 2, rng, 0.0);
  SUBCASE("all lines parallel") {
    // Edges 2, 3, 4 and 7 of the block are its vertical corners.
    const rtest::LineScene all = rtest::lineScene(cam, truth, 8, 2, rng, 0.0);
    std::vector<mapfix::LinePointObservation> pts;
    for (const auto& p : all.points) {
      if (p.line == 2 || p.line == 3 || p.line == 4 || p.line == 7) pts.push_back(p);
    }
    const auto r = fx.solver.solve(cam, all.lines, pts, truth);
    CHECK(r.summary.status == Status::kDegenerate);
    CHECK(r.summary.degeneracy == mapfix::Degeneracy::kParallelLines);
    CHECK(r.camera_T_model.isFinite());
  }
  SUBCASE("fewer than three lines") {
    std::vector<mapfix::LinePointObservation> pts(s.points.begin(), s.points.begin() + 4);
    pts.push_back(s.points[0]);
    pts.push_back(s.points[1]);
    const auto r = fx.solver.solve(cam, s.lines, pts, truth);
    CHECK(r.summary.status == Status::kDegenerate);
    CHECK(r.summary.degeneracy == mapfix::Degeneracy::kTooFewObservations);
  }
  SUBCASE("line index out of range, NaN pixel") {
    s.points[2].line = 9;
    CHECK(fx.solver.solve(cam, s.lines, s.points, truth).summary.status == Status::kInvalidArgument);
    s.points[2].line = 1;
    s.points[3].uv_px.y() = std::nan("");
    CHECK(fx.solver.solve(cam, s.lines, s.points, truth).summary.status == Status::kInvalidArgument);
  }
  SUBCASE("capacity") {
    const rtest::LineScene big = rtest::lineScene(cam, truth, 4, 4, rng, 0.0);
    CHECK(fx.solver.solve(cam, big.lines, big.points, truth).summary.status == Status::kCapacityExceeded);
  }
  SUBCASE("arena too small") {
    unsigned char tiny[64];
    mapfix::Arena arena(tiny, sizeof(tiny));
    mapfix::P2lResection small;
    CHECK(small.init(arena, 64, 8) == Status::kCapacityExceeded);
  }
}

TEST_CASE("P2L with Tukey IRLS ignores points matched to the wrong line") {
  std::mt19937 rng(34);
  mapfix::ResectionOptions tukey;
  tukey.loss = mapfix::RobustLoss::kTukey;
  tukey.robust_threshold = 4.685;
  P2lFixture plain, robust(tukey);
  const mapfix::Camera cam(rtest::intrinsics(false));
  double err_plain = 0, err_robust = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const mapfix::Pose truth = rtest::randomLinePose(rng, rtest::Block::centre(), 25.0, rtest::Block::kZ);
    rtest::LineScene s = rtest::lineScene(cam, truth, 8, 4, rng, 0.5);
    s.points[5].uv_px += Eigen::Vector2d(25, 25);
    s.points[17].uv_px += Eigen::Vector2d(-30, 20);
    const mapfix::Pose init = rtest::perturb(truth, rng, 0.2, 0.02);
    const auto rp = plain.solver.solve(cam, s.lines, s.points, init);
    const auto rr = robust.solver.solve(cam, s.lines, s.points, init);
    REQUIRE(rp.ok());
    REQUIRE(rr.ok());
    err_plain += mapfix::positionError(rp.camera_T_model, truth);
    err_robust += mapfix::positionError(rr.camera_T_model, truth);
  }
  MESSAGE("P2L mean position error: plain " << err_plain / 20 << " m, Tukey " << err_robust / 20 << " m");
  CHECK(err_robust < 0.3 * err_plain);
}

TEST_CASE("P2L solve allocates nothing") {
  std::mt19937 rng(35);
  P2lFixture fx;
  const mapfix::Camera cam(rtest::intrinsics(true));
  const mapfix::Pose truth = rtest::randomLinePose(rng, rtest::Block::centre(), 25.0, rtest::Block::kZ);
  const rtest::LineScene s = rtest::lineScene(cam, truth, 4, 2, rng, 0.5);
  const mapfix::Pose init = rtest::perturb(truth, rng, 0.3, 0.03);
  mapfix::LinePointEstimate est[8];
  std::size_t count = 0;
  bool solved = false;
  {
    Eigen::internal::set_is_malloc_allowed(false);
    mapfix::test::AllocationScope scope;
    solved = fx.solver.solve(cam, s.lines, s.points, init, est).ok();
    count = scope.count();
    Eigen::internal::set_is_malloc_allowed(true);
  }
  CHECK(solved);
  CHECK(count == 0);
}
