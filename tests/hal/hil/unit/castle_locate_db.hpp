#pragma once
// Castle-simu's localizer database for the node's pose.init auto tests: one file, or a tile set,
// as mapfix-db --model chateau.cao --model cube.cao --place cube_placement.txt --up +y [--tile-size]
// writes it; and the autopilot attitude of a camera attitude.
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/track_inputs.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix_test.hpp"
#include "node_config.hpp"
#include "pose_output.hpp"
#include "pose_source.hpp"

namespace mapfix::node {

inline const std::string kCastle = test::vispData("mbt-depth/Castle-simu");

// chateau + cube where the data set has it.
inline bool castleScene(io::SceneData* scene, std::string* error) {
  io::ModelFile chateau{kCastle + "/Models/chateau.cao"};
  io::ModelFile cube{kCastle + "/Models/cube.cao"};
  Pose placement;
  if (!io::loadInitPose(std::string(MAPFIX_CASTLE_GT).replace(std::string(MAPFIX_CASTLE_GT).rfind('/'),
                                                               std::string::npos, "/cube_placement.txt"),
                        &placement, error))
    return false;
  cube.model_T_file = placement.matrix();
  io::ModelLoadOptions load;
  load.scene.up = upVector(UpAxis::kPosY);
  io::LoadError le;
  if (!io::loadModel({chateau, cube}, load, scene, &le)) return *error = le.toString(), false;
  return true;
}

inline io::LocateDbBuildOptions castleDbOptions(std::string* error) {
  io::LocateDbBuildOptions o;
  o.up = UpAxis::kPosY;
  if (!io::parseIntrinsics("700,700,320,240", &o.intrinsics, error)) return o;
  o.intrinsics.width = 640, o.intrinsics.height = 480;
  return o;
}

inline bool writeCastleDb(const std::string& path, std::string* error) {
  io::SceneData scene;
  if (!castleScene(&scene, error)) return false;
  io::LocateDbData data;
  return io::buildLocateDb(scene, castleDbOptions(error), &data, error) && io::writeLocateDb(path, data, error);
}

// The Castle-simu database in a temporary file (the caller unlinks it once the node has loaded
// it); empty, with a message, without ViSP's data.
inline std::string castleDbFile() {
  if (::access((kCastle + "/Images/Image_0001.pgm").c_str(), R_OK) != 0) {
    MESSAGE("skipped: no ViSP data (scripts/deps.sh data)");
    return "";
  }
  char path[] = "/tmp/mapfix_node_auto_XXXXXX";
  const int fd = ::mkstemp(path);
  REQUIRE(fd >= 0);
  ::close(fd);
  std::string error;
  REQUIRE_MESSAGE(writeCastleDb(path, &error), error);
  return path;
}

// What the node's pose.init auto tests start from: the database file (the test unlinks it) and the
// truth. False, with a message, without ViSP's data.
struct CastleAutoData {
  std::string db;
  std::vector<io::TrajectoryRow> truth;
};

inline bool loadCastleAutoData(CastleAutoData* data) {
  data->db = castleDbFile();
  if (data->db.empty()) return false;
  std::string error;
  REQUIRE_MESSAGE(io::readTrajectoryCsv(MAPFIX_CASTLE_GT, &data->truth, &error), error);
  return true;
}

// Tiles of tile_size_m as STEM_n<N>_e<E>.mfxdb (those with a usable view, as mapfix-db writes
// them); how many (0 on an error).
inline std::size_t writeCastleTiles(const std::string& stem, double tile_size_m, std::string* error) {
  io::SceneData scene;
  if (!castleScene(&scene, error)) return 0;
  io::LocateDbBuildOptions o = castleDbOptions(error);
  o.tile_size_m = tile_size_m;
  std::size_t written = 0;
  for (const auto& [n, e] : io::locateDbTiles(scene, o)) {
    o.tile_north = n, o.tile_east = e;
    io::LocateDbData tile;
    std::string why;
    if (!io::buildLocateDb(scene, o, &tile, &why)) continue;  // a tile no view of which sees enough lines: as mapfix-db
    if (!io::writeLocateDb(io::locateTilePath(stem, n, e), tile, error)) return 0;
    ++written;
  }
  return written;
}

// A file of tests/data/castle_simu (beside the ground truth MAPFIX_CASTLE_GT).
inline std::string castleTestData(const std::string& name) {
  const std::string gt = MAPFIX_CASTLE_GT;
  return gt.substr(0, gt.rfind('/')) + "/" + name;
}

// The simulator's Castle-simu on pose.init auto with the database at db_path, frames fed by hand
// (no time budget): chateau and the placed cube (the database's model), or chateau alone (a tracker
// model that is not the database's).
inline NodeConfig castleAutoNode(const std::string& db_path, bool with_cube = true) {
  NodeConfig cfg;
  cfg.model_up = "+y";
  cfg.sim.model_files = {kCastle + "/Models/chateau.cao"};
  if (with_cube) {
    cfg.sim.model_files.push_back(kCastle + "/Models/cube.cao");
    cfg.sim.model_places = {"", castleTestData("cube_placement.txt")};
  }
  cfg.sim.trajectory_file = MAPFIX_CASTLE_GT;
  cfg.pose_init = "auto";
  cfg.database_file = db_path;
  cfg.locate_budget_given = true;
  return cfg;
}

// The autopilot's body attitude for a camera attitude (the node's default mounting).
inline AutopilotState autopilotAttitude(const RollPitchYaw& camera_in_level, const OutputFrames& frames,
                                        std::int64_t t_ns) {
  const Eigen::Matrix3d ned_R_camera = cameraRLevel(camera_in_level).transpose();
  const Eigen::Matrix3d ned_R_body = ned_R_camera * frames.body_T_camera.rotation.transpose();
  const RollPitchYaw rpy = rollPitchYawFromRotation(ned_R_body.transpose());
  AutopilotState ap;
  ap.has_attitude = true;
  ap.roll = float(rpy.roll_rad), ap.pitch = float(rpy.pitch_rad), ap.yaw = float(rpy.yaw_rad);
  ap.t_attitude_ns = t_ns - 5000000;
  return ap;
}

// Castle-simu's frame `frame` fed by hand to a pose source with the camera attitude
// `camera_in_level` (the AHRS's roll / pitch / yaw): whether the localizer located it (the
// source's located count went up); the source's estimate in *est.
inline bool processCastleFrame(PoseSource* source, int frame, const RollPitchYaw& camera_in_level,
                               const OutputFrames& frames, PoseEstimate* est) {
  io::GreyImage image;
  std::string error;
  char path[64];
  std::snprintf(path, sizeof path, "/Images/Image_%04d.pgm", frame);
  REQUIRE_MESSAGE(io::readGrey(kCastle + path, &image, &error), error);
  FrameSlot slot;
  slot.luma = ImageU8(image.pixels.data(), 640, 480);
  slot.t_capture_ns = slot.t_frame_ns = 1000000000;
  const AutopilotState ap = autopilotAttitude(camera_in_level, frames, slot.t_capture_ns);
  const std::uint64_t located = source->stats().located;
  REQUIRE(source->process(slot, ap, est) >= 0);
  return source->stats().located == located + 1;
}

}  // namespace mapfix::node

namespace mapfix::node {

// Castle-simu's frame `frame` fed to the pose source with the attitude of an AHRS log of
// tests/data/castle_simu (`ahrs_file`, one of the eval's unseen draws): whether it was located;
// *est the source's estimate.
inline bool locatesUnderDraw(PoseSource* source, int frame, const std::string& ahrs_file,
                             const OutputFrames& frames, PoseEstimate* est) {
  std::vector<io::AhrsSample> samples;
  std::string error;
  REQUIRE_MESSAGE(io::loadAhrsCsv(castleTestData(ahrs_file), &samples, &error), error);
  REQUIRE(samples.size() >= std::size_t(frame));
  REQUIRE(samples[std::size_t(frame - 1)].frame == frame);
  return processCastleFrame(source, frame, samples[std::size_t(frame - 1)].rpy_rad, frames, est);
}

}  // namespace mapfix::node
