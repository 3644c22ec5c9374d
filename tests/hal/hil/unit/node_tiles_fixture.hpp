#pragma once
// Castle-simu's 0.25 m tiles and frames for the node's tile tests (test_node_tiles.cpp,
// test_node_tile_loader.cpp): a temporary directory, the node configured on the tiles, the frames
// as FrameSlots and the camera centres in the level frame.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "castle_locate_db.hpp"
#include "mapfix/geometry/geodetic.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/trajectory.hpp"
#include "node_config.hpp"
#include "temp_dir.hpp"

namespace mapfix::node::test_tiles {

inline constexpr double kDeg = 3.14159265358979323846 / 180.0;
inline constexpr double kTileM = 0.25;

using mapfix::test::TempDir;

// The data set's frames, truth, and the node set up on Castle-simu 0.25 m tiles at `stem`.
struct CastleNode {
  std::vector<io::TrajectoryRow> truth;
  std::vector<io::GreyImage> images;
  NodeConfig cfg;
  CastleNode(const std::string& stem) {
    std::string error;
    REQUIRE_MESSAGE(io::readTrajectoryCsv(MAPFIX_CASTLE_GT, &truth, &error), error);
    images.resize(truth.size());
    for (std::size_t i = 0; i < truth.size(); ++i) {
      char path[64];
      std::snprintf(path, sizeof path, "/Images/Image_%04d.pgm", int(truth[i].frame));
      REQUIRE_MESSAGE(io::readGrey(kCastle + path, &images[i], &error), error);
    }
    cfg.model_up = "+y";
    cfg.sim.model_files = {kCastle + "/Models/chateau.cao"};
    cfg.sim.trajectory_file = MAPFIX_CASTLE_GT;
    cfg.pose_init = "auto";
    cfg.database_file = stem;
    cfg.locate_budget_given = true;  // frames fed by hand: no time budget
  }
  // A model.origin for the GPS tests (any place: the fixes are made through it).
  void setOrigin() {
    cfg.has_origin = true;
    cfg.origin_lat_deg = 47.397742, cfg.origin_lon_deg = 8.545594, cfg.origin_alt_m = 488.0;
  }
  // A 3D fix at `level` (through model.origin, as GPS_RAW_INT carries it), 1 ms before t_ns.
  void setGpsFix(const Eigen::Vector3d& level, std::int64_t t_ns, AutopilotState* ap) const {
    const LocalNed origin(Geodetic{cfg.origin_lat_deg * kDeg, cfg.origin_lon_deg * kDeg, cfg.origin_alt_m});
    const Geodetic g = origin.geodeticFromNed(level);
    ap->has_gps = true;
    ap->lat_e7 = std::int32_t(std::lround(g.lat_rad / kDeg * 1e7));
    ap->lon_e7 = std::int32_t(std::lround(g.lon_rad / kDeg * 1e7));
    ap->alt_mm = std::int32_t(std::lround(g.height_m * 1e3));
    ap->eph = ap->epv = 100;
    ap->t_gps_ns = t_ns - 1000000;
  }
  // *ap with the AHRS's attitude on frame i's true pose, stamped at t_ns (its GPS fields kept).
  void setAttitude(io::SimAhrs* ahrs, const OutputFrames& frames, std::size_t i, std::int64_t t_ns,
                   AutopilotState* ap) const {
    const AutopilotState att = autopilotAttitude(ahrs->next(truth[i].camera_T_model.rotation, UpAxis::kPosY), frames, t_ns);
    ap->has_attitude = att.has_attitude;
    ap->roll = att.roll, ap->pitch = att.pitch, ap->yaw = att.yaw, ap->t_attitude_ns = att.t_attitude_ns;
  }
  // Frame i's camera centre in the model's level frame (north, east, down).
  Eigen::Vector3d level(std::size_t i) const {
    return levelRModel(UpAxis::kPosY) * truth[i].camera_T_model.originOfInverse();
  }
  FrameSlot slot(std::size_t i, std::uint64_t k) {
    FrameSlot s;
    s.luma = ImageU8(images[i].pixels.data(), 640, 480);
    s.sequence = k;
    s.t_capture_ns = s.t_frame_ns = 1000000000 + std::int64_t(k) * 33333333;
    return s;
  }
};

// Castle-simu's 0.25 m tiles at stem; how many, 0 (skipped, said) without ViSP's data.
inline std::size_t castleTilesOrSkip(const std::string& stem) {
  if (::access((kCastle + "/Images/Image_0001.pgm").c_str(), R_OK) != 0) {
    MESSAGE("skipped: no ViSP data (scripts/deps.sh data)");
    return 0;
  }
  std::string error;
  const std::size_t tiles = writeCastleTiles(stem, kTileM, &error);
  REQUIRE_MESSAGE(tiles >= 4, error);
  return tiles;
}

inline std::pair<std::int32_t, std::int32_t> tileOf(const Eigen::Vector3d& level) {
  return {std::int32_t(std::floor(level.x() / kTileM)), std::int32_t(std::floor(level.y() / kTileM))};
}

inline bool holds(const io::LocateTileReport& r, std::pair<std::int32_t, std::int32_t> key) {
  for (const auto& k : r.around) {
    if (k == key) return true;
  }
  return false;
}

}  // namespace mapfix::node::test_tiles
