// The tracker with GPS fixes (TrackInput::gps): frames without model lines are bridged by them
// (predicted near the GPS track, where without them the filter drifts to lost), a fix far off is
// refused by its gate and counted, and nothing allocates per frame.
#include <cmath>
#include <vector>

#include "alloc_counter.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/scene_data.hpp"
#include "mapfix/track/tracker.hpp"
#include "mapfix_test.hpp"
#include "test_scenes.hpp"

using namespace mapfix;

namespace {

constexpr std::int64_t kFrameUs = 33333;
constexpr int kFrames = 150;  // 5 s: without fixes the filter is lost well before

io::SceneData oneBox() {
  io::SceneBuilder b;
  test::addBox(&b, Eigen::Vector3d(-1.5, -1.0, 0.0), Eigen::Vector3d(0.0, 1.0, 2.5), "box");
  return test::finishZUp(&b);
}

// 2 m/s on a circle of 7 m around the box, looking at it.
Pose truthAt(int frame) {
  const double a = 0.35 + 0.01 * frame;
  return test::lookAtZUp(Eigen::Vector3d(7.0 * std::sin(a), -7.0 * std::cos(a), 1.6),
                         Eigen::Vector3d(-0.7, 0, 1.2));
}

struct GpsRun {
  int predicted = 0, lost = 0, fused = 0, rejected = 0;
  double worst_error_m = 0.0;       // camera centre against the truth, over the predicted frames
  double error_at_far_fix_m = 0.0;  // on the frame whose fix is far off
  bool far_fix_rejected = false;
  std::size_t allocations = 0;
};

// Blank frames (no model line in any of them) with the true attitude from the AHRS and, when
// `gps_sigma_m` > 0, a fix per frame: the true centre plus a deterministic error of that sigma
// (frame `far_frame` gets one 40 m off).
GpsRun runBlank(double gps_sigma_m, int far_frame = -1) {
  TrackerConfig config;
  config.visible.up_model = upVector(UpAxis::kPosZ);
  config.ekf.level_R_model = levelRModel(UpAxis::kPosZ);
  const Camera camera(test::pinhole640(500));
  const io::SceneData scene = oneBox();
  std::vector<std::uint8_t> memory(Tracker::arenaBytes(config, camera.intrinsics()));
  Arena arena(memory.data(), memory.size());
  Tracker tracker;
  REQUIRE(ok(tracker.init(config, camera, scene.view(), arena)));
  Matrix6d start_cov = Matrix6d::Zero();
  start_cov.diagonal() << 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4;
  REQUIRE(ok(tracker.start(0, truthAt(0), start_cov)));
  const std::vector<std::uint8_t> blank(640 * 480, 90);
  GpsRun run;
  for (int f = 1; f < kFrames; ++f) {
    const Pose truth = truthAt(f);
    const Eigen::Vector3d centre = truth.originOfInverse();
    const Eigen::Matrix3d level_R_camera = config.ekf.level_R_model * truth.rotation.transpose();
    const Eigen::Vector3d error =
        gps_sigma_m * Eigen::Vector3d(std::sin(0.7 * f), std::cos(1.3 * f), std::sin(0.4 * f));
    Eigen::Vector3d p_level = config.ekf.level_R_model * centre + error;
    if (f == far_frame) p_level.x() += 40.0;
    const GpsFix fix = gpsFixFromLevel(p_level, gps_sigma_m, gps_sigma_m, config.ekf.level_R_model);
    TrackInput in;
    in.image = ConstImageU8(blank.data(), 640, 480);
    in.t_us = f * kFrameUs;
    in.level_R_camera_ahrs = &level_R_camera;
    in.gps = gps_sigma_m > 0.0 ? &fix : nullptr;
    TrackOutput out;
    {
      test::AllocationScope scope;
      REQUIRE(ok(tracker.track(in, &out)));
      run.allocations += scope.count();
    }
    run.predicted += out.status == TrackStatus::kPredicted ? 1 : 0;
    run.lost += out.status == TrackStatus::kLost ? 1 : 0;
    run.fused += out.gps_fused ? 1 : 0;
    run.rejected += out.gps_rejected ? 1 : 0;
    const double e = (out.camera_T_model.originOfInverse() - centre).norm();
    if (out.status == TrackStatus::kPredicted) run.worst_error_m = std::max(run.worst_error_m, e);
    if (f == far_frame) {
      run.error_at_far_fix_m = e;
      run.far_fix_rejected = out.gps_rejected;
    }
  }
  return run;
}

}  // namespace

TEST_CASE("without model lines, GPS fixes keep the tracker predicted near the GPS track instead of lost") {
  const GpsRun without = runBlank(0.0);
  const GpsRun with = runBlank(0.3);
  MESSAGE("no GPS: predicted ", without.predicted, " lost ", without.lost, "; GPS 0.3 m: predicted ",
          with.predicted, " lost ", with.lost, " worst error ", with.worst_error_m, " m");
  CHECK(without.lost > kFrames / 2);  // the control: the prediction alone drifts away
  CHECK(with.lost == 0);
  CHECK(with.predicted == kFrames - 1);
  CHECK(with.fused == kFrames - 1);
  CHECK(with.rejected == 0);
  CHECK(with.worst_error_m < 1.0);
  CHECK(with.allocations == 0);
}

TEST_CASE("a GPS fix far off is refused by its gate, counted, and does not move the pose") {
  const GpsRun run = runBlank(0.3, 100);
  CHECK(run.far_fix_rejected);
  CHECK(run.rejected == 1);
  CHECK(run.fused == kFrames - 2);
  CHECK(run.error_at_far_fix_m < 1.0);
  CHECK(run.lost == 0);
}
