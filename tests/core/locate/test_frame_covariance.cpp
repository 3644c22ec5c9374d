// A one-frame-resection sweep's other frames (frame_covariance.hpp): each frame's reported
// covariance against the scatter of its pose over many sweeps with 1-deg AHRS errors, and against
// the report before it (the reference frame's covariance for every frame).
#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/LU>

#include "alloc_counter.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/locate/frame_covariance.hpp"
#include "mapfix/locate/level_pose.hpp"
#include "mapfix/resection/p2p.hpp"
#include "mapfix_test.hpp"
#include "sweep_scene.hpp"

using namespace mapfix;

namespace {

// Sums over frames of the squared errors, the reported variances and the NEES, for one report.
struct Scatter {
  double rotation_sq = 0.0, rotation_variance = 0.0, position_sq = 0.0, position_variance = 0.0;
  double rotation_nees = 0.0;
  int frames = 0;
  void add(const Vector6d& error, const Pose& estimate, const Matrix6d& covariance) {
    const Eigen::Vector3d dw = error.tail<3>();
    const Eigen::Matrix3d cov_w = covariance.bottomRightCorner<3, 3>();
    rotation_sq += dw.squaredNorm();
    rotation_variance += cov_w.trace();
    rotation_nees += dw.dot(cov_w.inverse() * dw);
    // Camera centre C = -R^T t moves by -R^T dt.
    const Eigen::Vector3d dc = -(estimate.rotation.transpose() * error.head<3>());
    position_sq += dc.squaredNorm();
    position_variance += covariance.topLeftCorner<3, 3>().trace();
    ++frames;
  }
  // RMS error over RMS reported std: 1 when the report is honest.
  double rotationRatio() const { return std::sqrt(rotation_sq / rotation_variance); }
  double positionRatio() const { return std::sqrt(position_sq / position_variance); }
  double meanRotationNees() const { return rotation_nees / frames; }
};

}  // namespace

namespace {

struct FrameScatter {
  Scatter now, before, reference;
  std::size_t allocations = 0;
};

// 150 sweeps resected from their frame with most corners, as Localizer::finishSingle does; the
// other frames from the level pose (levelPoseFrom, or levelPoseKeepingCentre).
FrameScatter scatterOverSweeps(bool keeps_centre) {
  const Camera camera(test::sweepIntrinsics());
  const Eigen::Matrix3d level_R_model = levelRModel(UpAxis::kPosZ);
  ResectionOptions options;
  P2pResection p2p;
  REQUIRE(ok(p2p.init(64, options)));
  FrameScatter out;
  Scatter &now = out.now, &before = out.before, &reference = out.reference;
  std::size_t& allocations = out.allocations;
  for (unsigned seed = 1; seed <= 150; ++seed) {
    CAPTURE(seed);
    const test::SweepScene s = test::makeSweepScene(seed);  // AHRS roll, pitch, yaw each off by 1 deg
    // The frame with most corners is resected, as Localizer::finishSingle does, from its true pose.
    std::vector<int> counts(s.frames.size(), 0);
    for (const test::SweepCorner& c : s.corners) ++counts[c.frame];
    const auto ref = std::uint32_t(std::max_element(counts.begin(), counts.end()) - counts.begin());
    std::vector<PointObservation> obs;
    for (const test::SweepCorner& c : s.corners) {
      const test::SweepEdge& e = s.edges[c.edge];
      if (c.frame == ref) obs.push_back(PointObservation{c.top ? e.top : e.bottom, c.uv_px, 0.5});
    }
    if (obs.size() < 4) continue;
    const ResectionResult r = p2p.solve(camera, Span<const PointObservation>(obs.data(), obs.size()), s.truth[ref]);
    REQUIRE(r.ok());
    const LevelPose level = keeps_centre
                                ? levelPoseKeepingCentre(r.camera_T_model, level_R_model, s.frames[ref].camera_R_level)
                                : levelPoseFrom(r.camera_T_model, level_R_model, s.frames[ref].camera_R_level);
    reference.add(poseDifference(s.truth[ref], r.camera_T_model), r.camera_T_model, r.covariance);
    SweepFrameAttitudes attitudes;
    attitudes.level_R_model = level_R_model;
    attitudes.reference_camera_R_level = s.frames[ref].camera_R_level;
    attitudes.ahrs_sigma_rad = Eigen::Vector3d::Constant(test::kSweepDeg);
    attitudes.keeps_centre = keeps_centre;
    for (std::uint32_t f = 0; f < s.frames.size(); ++f) {
      if (f == ref) continue;
      attitudes.frame_camera_R_level = s.frames[f].camera_R_level;
      const Pose estimate = level.cameraTModel(level_R_model, s.frames[f].camera_R_level);
      Matrix6d covariance;
      {
        test::AllocationScope scope;
        covariance = sweepFrameCovariance(r.camera_T_model, r.covariance, attitudes);
        allocations += scope.count();
      }
      CHECK((covariance - covariance.transpose()).norm() <= 1e-12 * covariance.norm());
      const Vector6d error = poseDifference(s.truth[f], estimate);
      now.add(error, estimate, covariance);
      before.add(error, estimate, r.covariance);
    }
  }
  return out;
}

}  // namespace

TEST_CASE("frame covariance: a one-frame sweep's other frames report their AHRS attitude") {
  const FrameScatter out = scatterOverSweeps(false);
  const Scatter &now = out.now, &before = out.before, &reference = out.reference;
  const std::size_t allocations = out.allocations;
  MESSAGE("other frames (" << now.frames << "): rotation RMS error / RMS std " << now.rotationRatio() << " (before "
                           << before.rotationRatio() << "), NEES " << now.meanRotationNees() << " (before "
                           << before.meanRotationNees() << "); position " << now.positionRatio() << " (before "
                           << before.positionRatio() << "); reference frames rotation " << reference.rotationRatio()
                           << ", NEES " << reference.meanRotationNees());
  CHECK(now.frames > 500);
  CHECK(allocations == 0);
  // Honest within a factor of 1.5 in std (the AHRS errors are Euler angles, the model a level-frame
  // rotation: first order the same); the reference frame's std alone is far too small for them.
  CHECK(now.rotationRatio() > 1.0 / 1.5);
  CHECK(now.rotationRatio() < 1.5);
  CHECK(before.rotationRatio() > 3.0);
  CHECK(now.meanRotationNees() > 3.0 / 2.0);
  CHECK(now.meanRotationNees() < 3.0 * 2.0);
  // The frames' centre is not quite the reference's: levelPoseFrom takes the level translation in
  // the reference's AHRS level frame, so that frame's tilt error turns it about the model's origin.
  // Honest within the same factor; the reference's position std alone is too small for it.
  CHECK(now.positionRatio() > 1.0 / 1.5);
  CHECK(now.positionRatio() < 1.5);
  CHECK(before.positionRatio() > 1.5);
}

// With levelPoseKeepingCentre the other frames share the reference's centre: the reference's
// position std is theirs (same scatter, honest), the rotation as above.
TEST_CASE("frame covariance: a level pose keeping the resected centre gives the frames its position") {
  const FrameScatter out = scatterOverSweeps(true);
  MESSAGE("keeping the centre: rotation " << out.now.rotationRatio() << " (before " << out.before.rotationRatio()
                                          << "), position " << out.now.positionRatio() << " (before "
                                          << out.before.positionRatio() << ")");
  CHECK(out.allocations == 0);
  CHECK(out.now.rotationRatio() > 1.0 / 1.5);
  CHECK(out.now.rotationRatio() < 1.5);
  CHECK(out.now.positionRatio() > 1.0 / 1.5);
  CHECK(out.now.positionRatio() < 1.5);
  CHECK(out.now.position_variance == doctest::Approx(out.before.position_variance).epsilon(1e-6));
  // Every sweep has 8 frames: its 7 others are off by exactly the reference's centre error.
  CHECK(out.now.position_sq == doctest::Approx(out.reference.position_sq * double(out.now.frames) /
                                               double(out.reference.frames)).epsilon(1e-6));
}

TEST_CASE("frame covariance: with no AHRS error a frame at the reference's attitude is the reference") {
  const test::SweepScene s = test::makeSweepScene(2);
  const Eigen::Matrix3d level_R_model = levelRModel(UpAxis::kPosZ);
  SweepFrameAttitudes attitudes;
  attitudes.level_R_model = level_R_model;
  attitudes.reference_camera_R_level = attitudes.frame_camera_R_level = s.frames[0].camera_R_level;
  // A pose at frame 0's exact AHRS attitude: framePose() gives it back, and an error of its position
  // alone maps 1:1.
  const Pose reference = LevelPose{0.4, Eigen::Vector3d(1.0, -2.0, 1.5)}.cameraTModel(level_R_model, s.frames[0].camera_R_level);
  Matrix6d c = Matrix6d::Zero();
  c.topLeftCorner<3, 3>() = 1e-4 * Eigen::Matrix3d::Identity();
  const Matrix6d out = sweepFrameCovariance(reference, c, attitudes);
  CHECK((out - c).norm() < 1e-8);
  // The AHRS sigmas alone: the frame's tilt and the yaw difference of two frames (2 sigma^2 about up).
  attitudes.ahrs_sigma_rad = Eigen::Vector3d(0.01, 0.01, 0.02);
  const Matrix6d ahrs = sweepFrameCovariance(reference, Matrix6d::Zero(), attitudes);
  const Eigen::Matrix3d cov_w_level = s.frames[0].camera_R_level.transpose() * ahrs.bottomRightCorner<3, 3>() *
                                      s.frames[0].camera_R_level;
  CHECK(cov_w_level(0, 0) == doctest::Approx(1e-4).epsilon(1e-5));
  CHECK(cov_w_level(1, 1) == doctest::Approx(1e-4).epsilon(1e-5));
  CHECK(cov_w_level(2, 2) == doctest::Approx(2.0 * 4e-4).epsilon(1e-5));
}
