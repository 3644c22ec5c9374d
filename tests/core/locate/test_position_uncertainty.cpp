// The position-uncertainty test of a resected pose (position_uncertainty.hpp, LocalizerConfig::
// max_position_std_m): its prediction against the scatter of P2P poses on a map off by decimetres,
// and the block's case: a street frame whose corners fit to a pixel but do not fix the position.
#include <cmath>
#include <limits>
#include <random>
#include <string>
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
  // Frames left without a pose (sweep_unfixed_frames_unposed) give no information: the std is the
  // one of the other frames' points alone, larger; every frame posed is the same as no mask.
  const Span<const Pose> frame_poses(s.truth.data(), s.truth.size());
  const Span<const SweepControlPoint> all(points.data(), points.size());
  std::vector<std::uint8_t> posed(s.truth.size(), 1);
  CHECK(sweepPositionStd(s.camera, pose, level_R_model, frame_poses, all, 1.0, 0.2,
                         Span<const std::uint8_t>(posed.data(), posed.size())) == sweep);
  posed[1] = 0;
  std::vector<SweepControlPoint> without_1;
  for (const SweepControlPoint& p : points)
    if (p.frame != 1) without_1.push_back(p);
  REQUIRE(without_1.size() < points.size());
  const double masked = sweepPositionStd(s.camera, pose, level_R_model, frame_poses, all, 1.0, 0.2,
                                         Span<const std::uint8_t>(posed.data(), posed.size()));
  CHECK(masked == sweepPositionStd(s.camera, pose, level_R_model, frame_poses,
                                   Span<const SweepControlPoint>(without_1.data(), without_1.size()), 1.0,
                                   0.2));
  CHECK(masked > sweep);
  // A point of a frame the sweep has no pose for: refused, not read out of bounds.
  points.back().frame = std::uint32_t(s.truth.size());
  CHECK(std::isinf(sweepPositionStd(s.camera, pose, level_R_model,
                                    Span<const Pose>(s.truth.data(), s.truth.size()),
                                    Span<const SweepControlPoint>(points.data(), points.size()), 1.0, 0.2)));
}

namespace {

// The map as surveyed (io::perturbMesh's model): the block moved rigidly by sigma per axis and turned
// about its centroid by sigma / (2 r) per axis, then each point off by sigma / 4 of its own.
std::vector<Eigen::Vector3d> surveyed(const std::vector<Eigen::Vector3d>& truth, double sigma,
                                      std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : truth) centroid += p;
  centroid /= double(truth.size());
  double sum_sq = 0.0;
  for (const Eigen::Vector3d& p : truth) sum_sq += (p - centroid).squaredNorm();
  const double turn = sigma / (2.0 * std::sqrt(sum_sq / double(truth.size())));
  const Eigen::Vector3d offset = sigma * Eigen::Vector3d(n(*rng), n(*rng), n(*rng));
  const Eigen::Vector3d phi = turn * Eigen::Vector3d(n(*rng), n(*rng), n(*rng));
  const Eigen::Matrix3d r = Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix();
  std::vector<Eigen::Vector3d> map;
  for (const Eigen::Vector3d& p : truth)
    map.push_back(centroid + r * (p - centroid) + offset + 0.25 * sigma * Eigen::Vector3d(n(*rng), n(*rng), n(*rng)));
  return map;
}

struct Scatter {
  double position_m = 0.0, rotation_rad = 0.0;  // RMS over the trials (3D)
  double reported_position_m = 0.0, reported_rotation_rad = 0.0;  // RMS of sqrt(trace) of the blocks
  double old_position_m = 0.0;  // the resection's own covariance
};

// P2P of one frame on `trials` surveyed maps (camera at the origin looking along +z, 0.5 px noise).
Scatter p2pScatter(const Camera& camera, const std::vector<Eigen::Vector3d>& truth, double sigma, int trials) {
  P2pResection p2p;
  REQUIRE(ok(p2p.init(2 * truth.size())));
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 0.5);
  Scatter s;
  for (int t = 0; t < trials; ++t) {
    std::vector<PointObservation> obs = observe(camera, truth, surveyed(truth, sigma, &rng));
    for (PointObservation& o : obs) o.uv_px += Eigen::Vector2d(n(rng), n(rng));
    const Span<const PointObservation> points(obs.data(), obs.size());
    const ResectionResult r = p2p.solve(camera, points, Pose());
    REQUIRE(r.ok());
    Matrix6d reported = r.covariance;
    test::AllocationScope scope;
    addMapCovariance(Span<const Pose>(&r.camera_T_model, 1), controlPointSpread(points), sigma,
                     Span<Matrix6d>(&reported, 1));
    CHECK(scope.count() == 0);
    const Eigen::Vector3d rotation = Eigen::AngleAxisd(r.camera_T_model.rotation).angle() *
                                     Eigen::AngleAxisd(r.camera_T_model.rotation).axis();
    s.position_m += centreOffset(r.camera_T_model) * centreOffset(r.camera_T_model);
    s.rotation_rad += rotation.squaredNorm();
    s.reported_position_m += reported.topLeftCorner<3, 3>().trace();
    s.reported_rotation_rad += reported.bottomRightCorner<3, 3>().trace();
    s.old_position_m += r.covariance.topLeftCorner<3, 3>().trace();
  }
  for (double* x : {&s.position_m, &s.rotation_rad, &s.reported_position_m, &s.reported_rotation_rad, &s.old_position_m})
    *x = std::sqrt(*x / trials);
  return s;
}

// A room's frame: twelve corners 2.5-4.5 m away, floor and ceiling, across the view.
std::vector<Eigen::Vector3d> roomCorners() {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 12; ++i)
    p.emplace_back(-2.0 + 4.0 * i / 11.0, i % 2 == 0 ? -1.2 : 1.3, 2.5 + 2.0 * ((i * 5) % 12) / 11.0);
  return p;
}

}  // namespace

// Issue 7: a resection absorbs the map's shared error and its residual-scaled covariance says
// centimetres where the pose is decimetres off. With the map's error added (mapCovariance) the
// reported position and rotation standard deviations are those of the scatter, within 25 %.
TEST_CASE("map covariance: with the map's sigma the reported P2P covariance is the scatter's, without it far less") {
  const Camera camera(test::sweepIntrinsics());
  struct Case {
    const char* name;
    std::vector<Eigen::Vector3d> corners;
    double sigma;
  };
  for (const Case& c : {Case{"street, 0.2 m map", streetCorners(), 0.2}, Case{"room, 3 cm map", roomCorners(), 0.03}}) {
    CAPTURE(std::string(c.name));
    const Scatter s = p2pScatter(camera, c.corners, c.sigma, 400);
    MESSAGE(std::string(c.name) << ": position scatter " << s.position_m << " m, reported " << s.reported_position_m
                   << " m (resection alone " << s.old_position_m << " m); rotation scatter " << s.rotation_rad
                   << " rad, reported " << s.reported_rotation_rad << " rad");
    CHECK(s.reported_position_m > 0.75 * s.position_m);
    CHECK(s.reported_position_m < 1.25 * s.position_m);
    CHECK(s.reported_rotation_rad > 0.75 * s.rotation_rad);
    CHECK(s.reported_rotation_rad < 1.25 * s.rotation_rad);
    CHECK(s.old_position_m < 0.5 * s.position_m);  // what the localizer reported before
  }
}

TEST_CASE("map covariance: zero for a map sigma of 0, the translation alone without a spread") {
  const std::vector<Eigen::Vector3d> corners = streetCorners();
  const Camera camera(test::sweepIntrinsics());
  const std::vector<PointObservation> obs = observe(camera, corners, corners);
  const ControlPointSpread spread = controlPointSpread(Span<const PointObservation>(obs.data(), obs.size()));
  CHECK(spread.radius_m > 1.0);
  CHECK(mapCovariance(Pose(), spread, 0.0) == Matrix6d::Zero());
  Matrix6d translation = Matrix6d::Zero();
  translation.topLeftCorner<3, 3>().diagonal().setConstant(0.04);
  CHECK(mapCovariance(Pose(), ControlPointSpread{}, 0.2).isApprox(translation));
  // Sigma 0 leaves a covariance bit for bit (NaN included: nothing is added, not even a zero).
  Matrix6d c = Matrix6d::Constant(std::numeric_limits<double>::quiet_NaN());
  c(0, 0) = 1.25;
  const Pose pose;
  addMapCovariance(Span<const Pose>(&pose, 1), spread, 0.0, Span<Matrix6d>(&c, 1));
  CHECK(c(0, 0) == 1.25);
  CHECK(std::isnan(c(1, 1)));
}

// The model's Jacobians against exact poses: the pose that sees a map shifted by d (or turned by theta
// about the centroid) exactly as this one sees the true map, differenced from it (poseDifference),
// summed over the three axes, is the covariance mapCovariance returns.
TEST_CASE("map covariance: its shift and turn are the exact poses' differences for a shifted, turned map") {
  const Pose pose(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()).toRotationMatrix(),
                  Eigen::Vector3d(0.3, -1.2, 6.0));
  const ControlPointSpread spread{Eigen::Vector3d(2.0, 1.0, -3.0), 4.0};
  const double sigma = 0.2, eps = 1e-6, turn_sigma = sigma / (2.0 * spread.radius_m);
  Matrix6d expected = Matrix6d::Zero();
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d e = eps * Eigen::Vector3d::Unit(a);
    // Shift: p' = p + d is seen as p by (R, t - R d).
    const Vector6d shift = poseDifference(Pose(pose.rotation, pose.translation - pose.rotation * e), pose);
    // Turn: p' = c + R_theta (p - c) is seen as p by (R R_theta^T, t + R (c - R_theta^T c)).
    const Eigen::Matrix3d r_theta = Eigen::AngleAxisd(eps, Eigen::Vector3d::Unit(a)).toRotationMatrix();
    const Pose turned(pose.rotation * r_theta.transpose(),
                      pose.translation + pose.rotation * (spread.centroid_model - r_theta.transpose() * spread.centroid_model));
    const Vector6d turn = poseDifference(turned, pose);
    expected += (sigma * sigma) * shift * shift.transpose() / (eps * eps) +
                (turn_sigma * turn_sigma) * turn * turn.transpose() / (eps * eps);
  }
  const Matrix6d model = mapCovariance(pose, spread, sigma);
  CHECK((model - expected).cwiseAbs().maxCoeff() < 1e-6 * model.cwiseAbs().maxCoeff());
}

namespace {

// The rotation NEES of a resected pose at the origin (the truth), against a covariance of its delta.
double rotationNees(const Pose& estimate, const Matrix6d& covariance) {
  const Eigen::AngleAxisd aa(estimate.rotation.transpose());  // R_truth = exp(dw) R_estimate
  const Eigen::Vector3d dw = aa.angle() * aa.axis();
  return dw.dot(covariance.bottomRightCorner<3, 3>().inverse() * dw);
}

}  // namespace

// Session 13 (issue 7, the located pose's covariance): a single frame's P2P rests on 4-8 corner ends,
// and its covariance is scaled by their RMS. Five points (redundancy 4) with 0.3 px noise: the fit's
// own sigma0 scatters so widely that the rotation NEES, 3 F(3, 4) rather than chi-square(3), passes
// chi-square's 95 % point in about a fifth of the frames; with the RMS held to at least the noise's
// sigma the covariance is at least the one a known 0.3 px gives, and at most 1 in 20 passes it.
TEST_CASE("resection covariance: an RMS floor at the pixel noise makes a five-point P2P's rotation honest") {
  const Camera camera(test::sweepIntrinsics());
  std::vector<Eigen::Vector3d> corners = streetCorners();
  corners.resize(5);
  const double noise_px = 0.3;
  ResectionOptions options;
  options.loss = RobustLoss::kHuber;  // as the localizer solves it
  P2pResection p2p;
  REQUIRE(ok(p2p.init(16, options)));
  std::mt19937 rng(13);
  std::normal_distribution<double> n(0.0, noise_px);
  const int trials = 400;
  int raw_over = 0, floored_over = 0;
  std::vector<PointObservation> obs = observe(camera, corners, corners);
  const std::vector<PointObservation> exact = obs;
  test::AllocationScope scope;
  for (int t = 0; t < trials; ++t) {
    for (std::size_t i = 0; i < obs.size(); ++i) obs[i].uv_px = exact[i].uv_px + Eigen::Vector2d(n(rng), n(rng));
    const ResectionResult r = p2p.solve(camera, Span<const PointObservation>(obs.data(), obs.size()), Pose());
    REQUIRE(r.ok());
    const double rms_px = std::sqrt(r.summary.sigma0_sq);
    const Matrix6d floored = resectionCovarianceWithMinRms(r.covariance, rms_px, noise_px);
    raw_over += rotationNees(r.camera_T_model, r.covariance) > 7.815 ? 1 : 0;
    floored_over += rotationNees(r.camera_T_model, floored) > 7.815 ? 1 : 0;
  }
  CHECK(scope.count() == 0);
  MESSAGE("rotation NEES over 7.8: " << raw_over << " of " << trials << " as fitted, " << floored_over
                                     << " with the RMS held to the noise");
  CHECK(raw_over > trials / 10);
  CHECK(floored_over <= trials / 20);
}

TEST_CASE("resection covariance: the RMS floor scales only a fit closer than it") {
  Matrix6d c = Matrix6d::Identity();
  c(0, 1) = c(1, 0) = 0.25;
  CHECK(resectionCovarianceWithMinRms(c, 0.05, 0.0) == c);  // off: bit for bit
  CHECK(resectionCovarianceWithMinRms(c, 0.5, 0.2) == c);   // a fit above the floor keeps its own
  CHECK(resectionCovarianceWithMinRms(c, 0.0, 0.2) == c);   // an exact fit has nothing to rescale
  const Matrix6d scaled = resectionCovarianceWithMinRms(c, 0.05, 0.2);
  CHECK((scaled - 16.0 * c).cwiseAbs().maxCoeff() < 1e-12);
}
