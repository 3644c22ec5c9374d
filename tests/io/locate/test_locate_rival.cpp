// LocalizerConfig::rival_rms_ratio (docs/LOCALIZATION.md section 7 "Castle-simu", session 10
// rival's resection): Castle-simu's frame 36 under an exact AHRS has the castle turned 90 degrees
// 0.53 m away as its runner-up (4 lines to the best's 5: refused as ambiguous by default); resected
// as the best is, its corners fit one camera at 1.3 px where the right best's fit at 0.6 px, so
// with a ratio of 1.5 it is no rival and the frame is located at the truth (both resections have
// the 8 control points the comparison needs; asked for more, the frame stays refused). Through the real
// pipeline (corner features of ViSP's image), then the localizer alone on that query, which must
// not allocate.
#include <fstream>
#include <string>
#include <vector>

#include "located_run.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/locate_frames.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/track_inputs.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

const std::string kCastle = test::vispData("mbt-depth/Castle-simu");

// The eval's database (mapfix-locate-eval castle): chateau + cube, facade views, 640x480, f 700.
bool castleDb(io::LoadedLocateDb* db, std::string* error) {
  io::ModelFile chateau{kCastle + "/Models/chateau.cao"};
  io::ModelFile cube{kCastle + "/Models/cube.cao"};
  Pose placement;
  if (!io::loadInitPose(test::testData("castle_simu/cube_placement.txt"), &placement, error)) return false;
  cube.model_T_file = placement.matrix();
  io::ModelLoadOptions load;
  load.scene.up = upVector(UpAxis::kPosY);
  io::SceneData scene;
  io::LoadError le;
  if (!io::loadModel({chateau, cube}, load, &scene, &le)) return *error = le.toString(), false;
  io::LocateDbBuildOptions o;
  o.up = UpAxis::kPosY;
  if (!io::parseIntrinsics("700,700,320,240", &o.intrinsics, error)) return false;
  o.intrinsics.width = 640, o.intrinsics.height = 480;
  io::LocateDbData data;
  return io::buildLocateDb(scene, o, &data, error) && io::bindLocateDbBytes(io::serializeLocateDb(data), db, error);
}

using Run = test::LocatedRun;

Run locate(const LocateDb& db, const LocateQuery& query, const LocalizerConfig& config) {
  return test::locateOnce(db, query, config);
}

}  // namespace

TEST_CASE("rival_rms_ratio: a runner-up whose corners fit one camera far worse than the best's is no rival") {
  if (!std::ifstream(kCastle + "/Models/chateau.cao").good()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  std::string error;
  io::LoadedLocateDb db;
  REQUIRE_MESSAGE(castleDb(&db, &error), error);
  std::vector<io::TrajectoryRow> truth;
  REQUIRE(io::readTrajectoryCsv(test::testData("castle_simu/gt.csv"), &truth, &error));
  const io::TrajectoryRow& row = truth.at(35);
  REQUIRE(row.frame == 36);
  io::GreyImage image;
  REQUIRE(io::readGrey(kCastle + "/Images/Image_0036.pgm", &image, &error));
  RollPitchYaw ahrs = ahrsFromCameraRModel(row.camera_T_model.rotation, UpAxis::kPosY);
  ahrs.yaw_rad += 0.7;  // the eval's unknown heading offset
  io::LocateFramesOptions options;
  options.localizer.verify_radius_m = 1.0;  // the eval's settings
  options.localizer.min_inliers = 5;
  Intrinsics k;
  REQUIRE(io::parseIntrinsics("700,700,320,240", &k, &error));
  k.width = 640, k.height = 480;
  io::FrameLocator locator;
  REQUIRE(locator.init(db.db, k, options, &error));
  io::LocateOutcome out;
  REQUIRE(locator.locate({image.view()}, {ahrs}, LocateMethod::kConventional, &out, &error));

  LocalizerConfig config = io::FrameLocator::localizerConfig(options);
  const Run plain = locate(db.db, locator.query(), config);
  config.rival_rms_ratio = 1.5;
  const Run weighed = locate(db.db, locator.query(), config);
  // Its RMS weighed only with enough control points on both sides (the rival has 8).
  config.rival_min_control_points = weighed.result.runner_up_control_points + 1;
  const Run too_few = locate(db.db, locator.query(), config);
  MESSAGE("default: " << std::string(plain.result.reason) << ", " << plain.result.inliers << " lines, runner-up "
                      << plain.result.runner_up << "; ratio 1.5: " << std::string(weighed.result.reason) << ", rival rms "
                      << weighed.result.runner_up_rms_px << " px, best rms " << weighed.result.rms_px << " px");
  REQUIRE(std::string(plain.result.reason).rfind("ambiguous", 0) == 0);
  CHECK(plain.result.runner_up_rms_px == 0.0);  // not resected without the option
  REQUIRE(ok(weighed.result.status));
  CHECK(weighed.result.runner_up == plain.result.runner_up);
  CHECK(weighed.result.runner_up_rms_px > 1.5 * weighed.result.rms_px);
  CHECK(!weighed.result.runner_up_moved);
  CHECK(positionError(weighed.result.camera_T_model, row.camera_T_model) < 0.02);
  CHECK(rotationErrorRad(weighed.result.camera_T_model, row.camera_T_model) < 2.0 * 3.14159265358979 / 180.0);
  CHECK(weighed.result.runner_up_control_points >= LocalizerConfig().rival_min_control_points);
  CHECK(weighed.result.control_points >= LocalizerConfig().rival_min_control_points);
  CHECK(std::string(too_few.result.reason).rfind("ambiguous", 0) == 0);
  CHECK(plain.allocations == 0);
  CHECK(weighed.allocations == 0);
}
