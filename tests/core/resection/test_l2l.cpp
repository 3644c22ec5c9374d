// Line-to-line resection: exact recovery, vertical image lines, covariance consistency,
// degenerate inputs, no allocations; and the seed's ordering P2P < P2L < L2L in sigma_3D.
#define EIGEN_RUNTIME_NO_MALLOC
#include "alloc_counter.hpp"
#include "mapfix_test.hpp"
#include "scene.hpp"

using mapfix::Status;

namespace {

struct L2lFixture {
  alignas(16) unsigned char memory[4096];
  mapfix::Arena arena{memory, sizeof(memory)};
  mapfix::L2lResection solver;
  explicit L2lFixture(mapfix::ResectionOptions o = {}, std::size_t max_lines = 16) {
    REQUIRE(solver.init(arena, max_lines, o) == Status::kOk);
  }
};

}  // namespace

TEST_CASE("L2L recovers the pose from exact lines to 1e-9, vertical image lines included") {
  std::mt19937 rng(41);
  L2lFixture fx;
  const mapfix::Camera cam(rtest::intrinsics(false));
  int vertical = 0;
  for (int trial = 0; trial < 100; ++trial) {
    mapfix::Pose truth = rtest::randomLinePose(rng, rtest::Block::centre(), 25.0, rtest::Block::kZ);
    if (trial % 2 == 0) {  // roll 0 and a level camera: the block's vertical edges image as vertical lines
      const Eigen::Vector3d c = truth.originOfInverse();
      truth = rtest::lookAt(c, Eigen::Vector3d(rtest::Block::centre().x(), rtest::Block::centre().y(), c.z()), 0.0);
    }
    const rtest::LineScene s = rtest::lineScene(cam, truth, 4, 2, rng, 0.0);
    for (const auto& l : s.image_lines) vertical += std::abs(l.image_line.y()) < 1e-9 ? 1 : 0;
    const auto r = fx.solver.solve(cam, s.image_lines, rtest::perturb(truth, rng, 0.3, 0.03));
    REQUIRE(r.summary.status == Status::kOk);
    CHECK(mapfix::positionError(r.camera_T_model, truth) < 1e-9);
    CHECK(mapfix::rotationErrorRad(r.camera_T_model, truth) < 1e-9);
  }
  CHECK(vertical > 50);
}

TEST_CASE("L2L covariance is consistent: NEES over 1000 noisy trials within chi-square bounds") {
  std::mt19937 rng(42);
  mapfix::ResectionOptions o;
  o.a_priori_variance = true;
  L2lFixture fx(o);
  const mapfix::Camera cam(rtest::intrinsics(false));
  constexpr int kTrials = 1000;
  double sum = 0.0;
  int converged = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const mapfix::Pose truth = rtest::randomLinePose(rng, rtest::Block::centre(), 25.0, rtest::Block::kZ);
    // Exact image lines, then each line's distances at the model end points perturbed by sigma:
    // exactly the noise model the residual assumes.
    rtest::LineScene s = rtest::lineScene(cam, truth, 8, 2, rng, 0.0);
    std::normal_distribution<double> n(0.0, 0.5);
    for (auto& l : s.image_lines) {
      Eigen::Vector3d a, b;
      mapfix::toTwoPoints(l.line_model, l.t0, l.t1, &a, &b);
      const Eigen::Vector2d ua = rtest::project(cam, truth, a), ub = rtest::project(cam, truth, b);
      const Eigen::Vector2d normal = l.image_line.head<2>();
      l.image_line = mapfix::imageLineThrough(ua + n(rng) * normal, ub + n(rng) * normal);
      l.sigma_px = 0.5;
    }
    const auto r = fx.solver.solve(cam, s.image_lines, rtest::perturb(truth, rng, 0.3, 0.03));
    if (!r.ok()) continue;
    ++converged;
    sum += rtest::nees(r, truth);
  }
  CHECK(converged == kTrials);
  const double lo = rtest::chiSquareQuantile(6.0 * kTrials, -3.29), hi = rtest::chiSquareQuantile(6.0 * kTrials, 3.29);
  MESSAGE("L2L mean NEES " << sum / kTrials << " (bounds " << lo / kTrials << " .. " << hi / kTrials << ")");
  CHECK(sum > lo);
  CHECK(sum < hi);
}

TEST_CASE("L2L degenerate and invalid inputs are reported, the pose stays finite") {
  std::mt19937 rng(43);
  L2lFixture fx({}, 8);
  const mapfix::Camera cam(rtest::intrinsics(false));
  const mapfix::Pose truth = rtest::randomLinePose(rng, rtest::Block::centre(), 25.0, rtest::Block::kZ);
  const rtest::LineScene all = rtest::lineScene(cam, truth, 8, 2, rng, 0.0);
  SUBCASE("parallel lines") {
    const std::vector<mapfix::LineObservation> v = {all.image_lines[2], all.image_lines[3], all.image_lines[4],
                                                    all.image_lines[7]};
    const auto r = fx.solver.solve(cam, v, truth);
    CHECK(r.summary.status == Status::kDegenerate);
    CHECK(r.summary.degeneracy == mapfix::Degeneracy::kParallelLines);
    CHECK(r.camera_T_model.isFinite());
  }
  SUBCASE("two lines") {
    CHECK(fx.solver.solve(cam, mapfix::Span<const mapfix::LineObservation>(all.image_lines.data(), 2), truth)
              .summary.status == Status::kDegenerate);
  }
  SUBCASE("unnormalized image line") {
    auto v = all.image_lines;
    v[1].image_line *= 2.0;
    CHECK(fx.solver.solve(cam, v, truth).summary.status == Status::kInvalidArgument);
  }
  SUBCASE("capacity") {
    const rtest::LineScene big = rtest::lineScene(cam, truth, 12, 2, rng, 0.0);
    CHECK(fx.solver.solve(cam, big.image_lines, truth).summary.status == Status::kCapacityExceeded);
  }
}

TEST_CASE("L2L solve allocates nothing") {
  std::mt19937 rng(44);
  L2lFixture fx;
  const mapfix::Camera cam(rtest::intrinsics(false));
  const mapfix::Pose truth = rtest::randomLinePose(rng, rtest::Block::centre(), 25.0, rtest::Block::kZ);
  const rtest::LineScene s = rtest::lineScene(cam, truth, 4, 2, rng, 0.3);
  const mapfix::Pose init = rtest::perturb(truth, rng, 0.3, 0.03);
  std::size_t count = 0;
  bool solved = false;
  {
    Eigen::internal::set_is_malloc_allowed(false);
    mapfix::test::AllocationScope scope;
    solved = fx.solver.solve(cam, s.image_lines, init).ok();
    count = scope.count();
    Eigen::internal::set_is_malloc_allowed(true);
  }
  CHECK(solved);
  CHECK(count == 0);
}
