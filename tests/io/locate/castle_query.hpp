#pragma once
// A Castle-simu frame through the real pipeline, as mapfix-locate-eval castle runs it (chateau +
// cube, facade views, 640x480, f 700, --verify-radius 1 --min-lines 5) but with an exact AHRS tilt
// (the truth's roll and pitch, its yaw 0.7 rad off): the localizer tests' query of that frame.
#include <fstream>
#include <string>
#include <vector>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/locate_frames.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/track_inputs.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix_test.hpp"

namespace mapfix::test {

inline std::string castleDir() { return vispData("mbt-depth/Castle-simu"); }
inline bool castleInstalled() { return std::ifstream(castleDir() + "/Models/chateau.cao").good(); }

// Castle-simu's criterion: located within 2 cm and 2 degrees of the truth.
inline bool castleRight(const LocateResult& result, const Pose& truth) {
  return ok(result.status) && positionError(result.camera_T_model, truth) < 0.02 &&
         rotationErrorRad(result.camera_T_model, truth) < 2.0 * 3.14159265358979 / 180.0;
}

// The eval's database and the model it is built from.
inline bool castleDb(io::LoadedLocateDb* db, io::SceneData* scene, std::string* error) {
  const std::string dir = castleDir();
  io::ModelFile chateau{dir + "/Models/chateau.cao"};
  io::ModelFile cube{dir + "/Models/cube.cao"};
  Pose placement;
  if (!io::loadInitPose(testData("castle_simu/cube_placement.txt"), &placement, error)) return false;
  cube.model_T_file = placement.matrix();
  io::ModelLoadOptions load;
  load.scene.up = upVector(UpAxis::kPosY);
  io::LoadError le;
  if (!io::loadModel({chateau, cube}, load, scene, &le)) return *error = le.toString(), false;
  io::LocateDbBuildOptions o;
  o.up = UpAxis::kPosY;
  if (!io::parseIntrinsics("700,700,320,240", &o.intrinsics, error)) return false;
  o.intrinsics.width = 640, o.intrinsics.height = 480;
  io::LocateDbData data;
  return io::buildLocateDb(*scene, o, &data, error) &&
         io::bindLocateDbBytes(io::serializeLocateDb(data), db, error);
}

struct CastleFrameQuery {
  io::LoadedLocateDb db;
  io::SceneData scene;
  io::LocateFramesOptions options;
  io::FrameLocator locator;
  io::TrajectoryRow row;  // the frame's truth

  // Frame `frame` (1-based) located once by the locator (with the scene for the edge check when
  // use_scene); its query is then locator.query(). `ahrs_error` (rad) is added to the exact
  // AHRS: one of the eval's noisy draws (mapfix-locate-eval castle --ahrs-seed S --ahrs-out).
  bool load(int frame, bool use_scene, std::string* error, const RollPitchYaw& ahrs_error = RollPitchYaw()) {
    std::vector<io::TrajectoryRow> truth;
    if (!castleDb(&db, &scene, error) ||
        !io::readTrajectoryCsv(testData("castle_simu/gt.csv"), &truth, error))
      return false;
    row = truth.at(std::size_t(frame - 1));
    io::GreyImage image;
    char name[32];
    std::snprintf(name, sizeof name, "/Images/Image_%04d.pgm", frame);
    if (row.frame != frame || !io::readGrey(castleDir() + name, &image, error)) return false;
    RollPitchYaw ahrs = ahrsFromCameraRModel(row.camera_T_model.rotation, UpAxis::kPosY);
    ahrs.yaw_rad += 0.7;                      // the eval's unknown heading offset
    ahrs.roll_rad += ahrs_error.roll_rad;
    ahrs.pitch_rad += ahrs_error.pitch_rad;
    ahrs.yaw_rad += ahrs_error.yaw_rad;
    options.localizer.verify_radius_m = 1.0;  // the eval's settings
    options.localizer.min_inliers = 5;
    Intrinsics k;
    if (!io::parseIntrinsics("700,700,320,240", &k, error)) return false;
    k.width = 640, k.height = 480;
    if (!locator.init(db.db, k, options, error) || (use_scene && !locator.useScene(scene.view(), error)))
      return false;
    io::LocateOutcome out;
    return locator.locate({image.view()}, {ahrs}, LocateMethod::kConventional, &out, error);
  }
};

}  // namespace mapfix::test
