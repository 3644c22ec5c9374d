// The seed's hypothesis search on Castle-simu: from a prediction turned 10 degrees in yaw and
// moved 5 cm (at 0.6 m from the castle, what 0.3 m is at a few metres), the plain refinement
// does not find the frame's pose and the 2H+2V L2L hypotheses do, without allocating.
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/track_inputs.hpp"
#include "mapfix/track/tracker.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

const std::string kCastle = "mbt-depth/Castle-simu/";

bool haveCastle() { return std::ifstream(test::vispData(kCastle + "Images/Image_0001.pgm")).good(); }

io::SceneData loadCastle() {
  Eigen::Matrix4d cube_placement;
  cube_placement << -1, 0, 0, -0.2, 0, 0, 1, 0.12, 0, 1, 0, -0.15, 0, 0, 0, 1;
  io::ModelLoadOptions options;
  options.scene.up = Eigen::Vector3d::UnitY();
  io::SceneData scene;
  io::LoadError error;
  REQUIRE(io::loadModel({io::ModelFile{test::vispData(kCastle + "Models/chateau.cao"), Eigen::Matrix4d::Identity()},
                         io::ModelFile{test::vispData(kCastle + "Models/cube.cao"), cube_placement}},
                        options, &scene, &error));
  return scene;
}

Pose truthAt(int frame) {
  char name[64];
  std::snprintf(name, sizeof name, "CameraPose/Camera_%03d.txt", frame);
  Pose p;
  std::string error;
  REQUIRE(io::loadInitPose(test::vispData(kCastle + name), &p, &error));
  return p;
}

struct CastleRun {
  TrackOutput out;
  double position_error_m = 0;
  double rotation_error_deg = 0;
  std::size_t allocations = 0;
};

// One frame tracked from a poor prediction (with a covariance that admits the truth).
CastleRun trackFromPoorPrediction(const io::SceneData& scene, bool hypotheses, int frame) {
  Intrinsics k;
  k.fx = k.fy = 700;
  k.cx = 320;
  k.cy = 240;
  k.width = 640;
  k.height = 480;
  TrackerConfig config;
  config.hypotheses.enabled = hypotheses;
  config.visible.up_model = Eigen::Vector3d::UnitY();
  std::vector<std::uint8_t> memory(Tracker::arenaBytes(config, k));
  Arena arena(memory.data(), memory.size());
  Tracker tracker;
  REQUIRE(ok(tracker.init(config, Camera(k), scene.view(), arena)));
  io::GreyImage image;
  std::string error;
  char name[64];
  std::snprintf(name, sizeof name, "Images/Image_%04d.pgm", frame);
  REQUIRE(io::readGrey(test::vispData(kCastle + name), &image, &error));
  const Pose truth = truthAt(frame);
  const double yaw = 10.0 * 3.14159265358979 / 180.0;
  const Pose predicted = Pose(expSO3(Eigen::Vector3d(0, yaw, 0)), Eigen::Vector3d(0.03, -0.02, 0.035)) * truth;
  Matrix6d cov = Matrix6d::Zero();
  cov.diagonal() << 0.04, 0.04, 0.04, 0.0036, 0.0036, 0.0036;  // 11 degrees, 6 cm
  REQUIRE(ok(tracker.start(0, predicted, cov)));
  TrackInput in;
  in.image = ConstImageU8(image.pixels.data(), image.width, image.height);
  in.t_us = 1;  // no time for the motion model to move the prediction
  CastleRun run;
  {
    test::AllocationScope scope;
    REQUIRE(ok(tracker.track(in, &run.out)));
    run.allocations = scope.count();
  }
  run.position_error_m = positionError(run.out.candidate, truth);
  run.rotation_error_deg = rotationErrorRad(run.out.candidate, truth) * 180 / 3.14159265358979;
  return run;
}

}  // namespace

TEST_CASE("Castle-simu: the hypothesis search recovers a pose the plain refinement misses") {
  if (!haveCastle()) {
    MESSAGE("visp-images-data not installed; skipping");
    return;
  }
  const io::SceneData scene = loadCastle();
  for (int frame : {1, 10}) {
    CAPTURE(frame);
    const CastleRun plain = trackFromPoorPrediction(scene, false, frame);
    const bool plain_found = plain.out.status == TrackStatus::kTracked && plain.position_error_m < 0.005;
    CHECK_FALSE(plain_found);
    CHECK(plain.out.hypotheses_tested == 0);
    const CastleRun searched = trackFromPoorPrediction(scene, true, frame);
    CHECK(searched.out.status == TrackStatus::kTracked);
    CHECK(searched.out.from_hypothesis);
    CHECK(searched.out.hypotheses_tested > 0);
    CHECK(searched.out.hypotheses_accepted > 0);
    CHECK(searched.position_error_m < 0.005);
    CHECK(searched.rotation_error_deg < 0.5);
    CHECK(searched.allocations == 0);
    // The vertical lines' shift undoes the 10 degree turn (f tan(10 deg) = 123 px) and most of
    // the 3 cm sideways step (f 0.03 / 0.6 m = 35 px): about -158 px.
    CHECK(searched.out.shift_px < -120.0);
    CHECK(searched.out.shift_px > -190.0);
  }
}
