// The joint point-to-line + point-to-point resection: P2L's line points and known model points
// (the tracker's texture points) in one robust solve.
#define EIGEN_RUNTIME_NO_MALLOC
#include "alloc_counter.hpp"
#include "mapfix_test.hpp"
#include "scene.hpp"

using mapfix::Status;

namespace {

struct JointFixture {
  alignas(16) unsigned char memory[16384];
  mapfix::Arena arena{memory, sizeof(memory)};
  mapfix::P2lResection solver;
  explicit JointFixture(mapfix::ResectionOptions o = {}) { REQUIRE(solver.init(arena, 64, 16, o) == Status::kOk); }
};

}  // namespace

TEST_CASE("joint P2L + P2P recovers the pose from exact lines and points") {
  std::mt19937 rng(41);
  JointFixture fx;
  const mapfix::Camera cam(rtest::intrinsics(true));
  for (int trial = 0; trial < 30; ++trial) {
    const mapfix::Pose truth = rtest::randomLinePose(rng, rtest::Block::centre(), 25.0, rtest::Block::kZ);
    // Three lines alone leave P2L exactly determined at best; the points make it redundant.
    const rtest::LineScene s = rtest::lineScene(cam, truth, 3, 2, rng, 0.0, 0.15, 0.8);
    const std::vector<mapfix::PointObservation> pts = rtest::points(cam, truth, 12, rng, 0.0);
    const mapfix::ResectionResult r = fx.solver.solve(cam, s.lines, s.points, rtest::perturb(truth, rng, 0.3, 0.03),
                                                      {}, mapfix::Span<const mapfix::PointObservation>(pts.data(), pts.size()));
    REQUIRE(r.summary.status == Status::kOk);
    CHECK(mapfix::positionError(r.camera_T_model, truth) < 1e-8);
    CHECK(mapfix::rotationErrorRad(r.camera_T_model, truth) < 1e-9);
    CHECK(r.summary.redundancy == 2 * 6 + 2 * 12 - 6 - 6);
  }
}

TEST_CASE("joint covariance is tighter than either part, and consistent over noisy trials") {
  std::mt19937 rng(42);
  mapfix::ResectionOptions o;
  o.a_priori_variance = true;
  JointFixture fx(o);
  mapfix::P2pResection p2p;
  REQUIRE(p2p.init(64, o) == Status::kOk);
  const mapfix::Camera cam(rtest::intrinsics());
  constexpr int kTrials = 300;
  double sum_nees = 0.0;
  int tighter = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const mapfix::Pose truth = rtest::randomLinePose(rng, rtest::Block::centre(), 25.0, rtest::Block::kZ);
    const rtest::LineScene s = rtest::lineScene(cam, truth, 6, 3, rng, 0.5, 0.1, 0.9);
    const std::vector<mapfix::PointObservation> pts = rtest::points(cam, truth, 10, rng, 0.5);
    const mapfix::Span<const mapfix::PointObservation> span(pts.data(), pts.size());
    const mapfix::Pose start = rtest::perturb(truth, rng, 0.3, 0.03);
    const mapfix::ResectionResult joint = fx.solver.solve(cam, s.lines, s.points, start, {}, span);
    const mapfix::ResectionResult lines = fx.solver.solve(cam, s.lines, s.points, start);
    const mapfix::ResectionResult points = p2p.solve(cam, span, start);
    REQUIRE(joint.ok());
    REQUIRE(lines.ok());
    REQUIRE(points.ok());
    sum_nees += rtest::nees(joint, truth);
    const double tr = joint.covariance.trace();
    tighter += tr < lines.covariance.trace() && tr < points.covariance.trace() ? 1 : 0;
  }
  CHECK(tighter == kTrials);
  const double lo = rtest::chiSquareQuantile(6.0 * kTrials, -3.29), hi = rtest::chiSquareQuantile(6.0 * kTrials, 3.29);
  MESSAGE("joint mean NEES " << sum_nees / kTrials);
  CHECK(sum_nees > lo);
  CHECK(sum_nees < hi);
}

TEST_CASE("joint solve with Tukey weights ignores gross point outliers, and allocates nothing") {
  std::mt19937 rng(43);
  mapfix::ResectionOptions o;
  o.loss = mapfix::RobustLoss::kTukey;
  o.robust_threshold = 4.685;
  JointFixture fx(o);
  const mapfix::Camera cam(rtest::intrinsics());
  const mapfix::Pose truth = rtest::randomLinePose(rng, rtest::Block::centre(), 25.0, rtest::Block::kZ);
  const rtest::LineScene s = rtest::lineScene(cam, truth, 4, 2, rng, 0.3, 0.1, 0.9);
  std::vector<mapfix::PointObservation> pts = rtest::points(cam, truth, 20, rng, 0.3);
  for (int i = 0; i < 4; ++i) pts[std::size_t(3 * i + 1)].uv_px += Eigen::Vector2d(25.0, -18.0);  // lost KLT points
  const mapfix::Span<const mapfix::PointObservation> span(pts.data(), pts.size());
  mapfix::ResectionResult r;
  std::size_t allocations = 0;
  {
    mapfix::test::AllocationScope scope;
    r = fx.solver.solve(cam, s.lines, s.points, rtest::perturb(truth, rng, 0.1, 0.01), {}, span);
    allocations = scope.count();
  }
  REQUIRE(r.ok());
  CHECK(allocations == 0);
  CHECK(mapfix::positionError(r.camera_T_model, truth) < 0.05);  // 25 m away, 0.3 px noise
  CHECK(mapfix::rotationErrorRad(r.camera_T_model, truth) < 2e-3);
}
