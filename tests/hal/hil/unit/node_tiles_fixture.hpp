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
