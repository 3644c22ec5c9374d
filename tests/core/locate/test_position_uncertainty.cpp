// The position-uncertainty test of a resected pose (position_uncertainty.hpp, LocalizerConfig::
// max_position_std_m): its prediction against the scatter of P2P poses on a map off by decimetres,
// and the block's case: a street frame whose corners fit to a pixel but do not fix the position.
#include <cmath>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "mapfix/locate/position_uncertainty.hpp"
#include "mapfix/resection/p2p.hpp"
#include "mapfix_test.hpp"
#include "sweep_scene.hpp"

using namespace mapfix;

namespace {

// A frame looking along +z at a facade row 20-35 m away: eight corners within +-8 m across and
// -6..+3 m in height (a sweep frame's corners on the block's street), camera at the origin.
std::vector<Eigen::Vector3d> streetCorners() {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 8; ++i) {
    const double x = -8.0 + 16.0 * i / 7.0, z = 20.0 + 15.0 * ((i * 3) % 8) / 7.0;
    p.emplace_back(x, i % 2 == 0 ? -6.0 : 3.0, z);
  }
  return p;
}

std::vector<PointObservation> observe(const Camera& camera, const std::vector<Eigen::Vector3d>& truth,
                                      const std::vector<Eigen::Vector3d>& map) {
  std::vector<PointObservation> obs;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    Eigen::Vector2d uv;
    REQUIRE(camera.project(truth[i], &uv));
    obs.push_back(PointObservation{map[i], uv, 1.0});
  }
  return obs;
}

double centreOffset(const Pose& p) { return (p.rotation.transpose() * p.translation).norm(); }

}  // namespace

TEST_CASE("position std: predicts the scatter of P2P positions when the map is off by decimetres") {
  const Camera camera(test::sweepIntrinsics());
  const std::vector<Eigen::Vector3d> truth = streetCorners();
  const double map_sigma_m = 0.2;
  P2pResection p2p;
  REQUIRE(ok(p2p.init(16)));
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  double sum_sq = 0.0;
  const int trials = 400;
  for (int t = 0; t < trials; ++t) {
    std::vector<Eigen::Vector3d> map = truth;
    for (Eigen::Vector3d& p : map) p += map_sigma_m * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const std::vector<PointObservation> obs = observe(camera, truth, map);
    const ResectionResult r = p2p.solve(camera, Span<const PointObservation>(obs.data(), obs.size()), Pose());
    REQUIRE(r.ok());
    sum_sq += centreOffset(r.camera_T_model) * centreOffset(r.camera_T_model);
  }
  const double scatter = std::sqrt(sum_sq / trials);
  const std::vector<PointObservation> exact = observe(camera, truth, truth);
  const Span<const PointObservation> points(exact.data(), exact.size());
  test::AllocationScope scope;
  const double predicted = framePositionStd(camera, Pose(), points, 1e-3, map_sigma_m);
  CHECK(scope.count() == 0);
  MESSAGE("P2P position scatter " << scatter << " m, predicted " << predicted << " m");
  CHECK(predicted > 0.7 * scatter);
  CHECK(predicted < 1.4 * scatter);
}

// The block (docs/LOCALIZATION.md section 7, session 8): such a frame's resection fits its corners to
// a pixel, and its own covariance (1 px) puts the position within 0.5 m (one standard deviation);
// with the map's 0.2 m it cannot: the pose the resection returns may be metres off, and the test
// refuses it.
TEST_CASE("position std: a street frame's corners fix the position for pixel noise, not for a 0.2 m map") {
  const Camera camera(test::sweepIntrinsics());
  const std::vector<Eigen::Vector3d> truth = streetCorners();
  const std::vector<PointObservation> exact = observe(camera, truth, truth);
  const Span<const PointObservation> points(exact.data(), exact.size());
  const double pixel_only = framePositionStd(camera, Pose(), points, 1.0, 0.0);
  const double with_map = framePositionStd(camera, Pose(), points, 1.0, 0.2);
  MESSAGE("position std: 1 px " << pixel_only << " m, 1 px and a 0.2 m map " << with_map << " m");
  CHECK(pixel_only < 0.5);
  CHECK(with_map > 0.5);
  // Behind the camera, or too few points to fix six parameters: not fixed at all.
  std::vector<PointObservation> behind = exact;
  behind[0].p_model.z() = -5.0;
  CHECK(std::isinf(framePositionStd(camera, Pose(),
                                    Span<const PointObservation>(behind.data(), behind.size()), 1.0, 0.2)));
  CHECK(std::isinf(framePositionStd(camera, Pose(), points.subspan(0, 2), 1.0, 0.0)));
}

// All frames of a sweep see the corners around the spot: the level position is fixed far better
// than by the reference frame alone.
TEST_CASE("position std: a sweep's corners all around fix the position better than one frame's") {
  const test::SweepScene s = test::makeSweepScene(3);
  const Eigen::Matrix3d level_R_model = levelRModel(UpAxis::kPosZ);
  std::vector<SweepControlPoint> points;
  std::vector<PointObservation> frame0;
  for (const test::SweepCorner& c : s.corners) {
    const Eigen::Vector3d& p = c.top ? s.edges[c.edge].top : s.edges[c.edge].bottom;
    points.push_back(SweepControlPoint{p, c.uv_px, c.frame});
    if (c.frame == 0) frame0.push_back(PointObservation{p, c.uv_px, 1.0});
  }
  REQUIRE(frame0.size() >= 4);
  const LevelPose pose = levelPoseFrom(s.truth[0], level_R_model, s.frames[0].camera_R_level);
  const double sweep =
      sweepPositionStd(s.camera, pose, level_R_model, Span<const Pose>(s.truth.data(), s.truth.size()),
                       Span<const SweepControlPoint>(points.data(), points.size()), 1.0, 0.2);
  const double one = framePositionStd(s.camera, s.truth[0],
                                      Span<const PointObservation>(frame0.data(), frame0.size()), 1.0, 0.2);
  MESSAGE("position std with a 0.2 m map: all frames " << sweep << " m, frame 0 alone " << one << " m");
  CHECK(std::isfinite(sweep));
  CHECK(sweep < 0.5 * one);
  // A point of a frame the sweep has no pose for: refused, not read out of bounds.
  points.back().frame = std::uint32_t(s.truth.size());
  CHECK(std::isinf(sweepPositionStd(s.camera, pose, level_R_model,
                                    Span<const Pose>(s.truth.data(), s.truth.size()),
                                    Span<const SweepControlPoint>(points.data(), points.size()), 1.0, 0.2)));
}
