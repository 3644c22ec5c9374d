#pragma once
// What the tile tests share (test_locate_tiles.cpp, test_tile_reloader.cpp, test_tile_index.cpp):
// the block of buildings cut into tiles two ways, the localizer run on a merged database, and the
// loads and reloads whose images and refusals the tests compare.
//
// TiledBlock: cut so that the best view of a query stands 0.5 m inside one tile and the position
// estimate 0.5 m inside its neighbour. writeGridTiles: panoramas in 12 m tiles with 4 m margins.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "alloc_counter.hpp"
#include "block_query.hpp"
#include "file_bytes.hpp"
#include "initialized_localizer.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/locate_tile_index.hpp"
#include "mapfix/io/locate_tiles.hpp"
#include "mapfix/io/tile_reloader.hpp"
#include "temp_dir.hpp"

namespace mapfix::test {

using TileDir = TempDir;
using TileKeys = std::vector<std::pair<std::int32_t, std::int32_t>>;

inline io::LocateDbBuildOptions blockOptions() {
  io::LocateDbBuildOptions o;
  o.up = UpAxis::kPosZ;
  o.intrinsics = blockCamera();
  return o;
}

inline io::LocateDbSource nearSource(const std::string& path, double north_m, double east_m,
                                     double radius_m) {
  io::LocateDbSource s;
  s.path = path, s.near_set = true, s.north_m = north_m, s.east_m = east_m, s.radius_m = radius_m;
  return s;
}

// The scene, its whole database, the query pose, and a tiling whose boundary (along the level
// axis `axis`) lies 0.5 m before the best view's centre.
struct TiledBlock {
  io::SceneData scene = blockScene();
  io::LocateDbData whole;
  io::LoadedLocateDb whole_db;
  Pose truth;
  int axis = 0;
  double tile_size_m = 0, boundary_m = 0;
  Eigen::Vector3d view_level = Eigen::Vector3d::Zero();

  TiledBlock() {
    std::string error;
    REQUIRE(io::buildLocateDb(scene, blockOptions(), &whole, &error));
    REQUIRE(io::bindLocateDbBytes(io::serializeLocateDb(whole), &whole_db, &error));
    truth = nearBestView(whole_db.db);
    std::size_t best = 0;
    for (std::size_t v = 0; v < whole.views.size(); ++v)
      best = whole.views[v].line_count > whole.views[best].line_count ? v : best;
    view_level = levelRModel(UpAxis::kPosZ) * viewPose(whole_db.db, best).originOfInverse();
    axis = std::abs(view_level.x() - 0.5) > std::abs(view_level.y() - 0.5) ? 0 : 1;
    boundary_m = view_level[axis] - 0.5;
    REQUIRE(std::abs(boundary_m) > 3.0);
    // n tiles of about 15 m between the level origin and the boundary.
    tile_size_m = std::abs(boundary_m) / std::max(1.0, std::round(std::abs(boundary_m) / 15.0));
  }

  // Every tile of the tiling (those holding a view) as DIR/block_n<N>_e<E>.mfxdb; the count.
  std::size_t writeTiles(const std::string& stem, double margin_m,
                         const HashConfig& hash = HashConfig()) const {
    io::LocateDbBuildOptions o = blockOptions();
    o.tile_size_m = tile_size_m;
    o.tile_margin_m = margin_m;
    o.hash = hash;
    std::size_t written = 0;
    for (const auto& [n, e] : io::locateDbTiles(scene, o)) {
      o.tile_north = n;
      o.tile_east = e;
      io::LocateDbData tile;
      std::string error;
      REQUIRE_MESSAGE(io::buildLocateDb(scene, o, &tile, &error), error);
      REQUIRE(io::writeLocateDb(io::locateTilePath(stem, n, e), tile, &error));
      ++written;
    }
    return written;
  }

  // The position estimate 0.5 m before the boundary (in the neighbour tile), with a radius.
  io::LocateDbSource near(const std::string& path, double radius_m) const {
    return nearSource(path, axis == 0 ? boundary_m - 0.5 : view_level.x(),
                      axis == 1 ? boundary_m - 0.5 : view_level.y(), radius_m);
  }
};

struct Located {
  bool located = false;
  double position_error_m = 1e9;
  std::size_t allocations = 1;
};

// The model's query from `truth` located (conventional) in `db`, counting the locate's allocations.
inline Located locate(const io::SceneData& scene, const LocateDb& db, const Pose& truth) {
  const ModelQuery q(scene, truth);
  InitializedLocalizer on(LocalizerConfig(), db);
  LocateResult result;
  Located out;
  {
    AllocationScope scope;
    const Status s = on.localizer.locate(q.query, LocateMethod::kConventional, &result);
    out.allocations = scope.count();
    REQUIRE(ok(s));
  }
  out.located = ok(result.status);
  if (out.located) out.position_error_m = positionError(result.camera_T_model, truth);
  return out;
}

// "loaded", or the reason loadLocateDbSource refused the source.
inline std::string loadError(const io::LocateDbSource& source) {
  io::LoadedLocateDb db;
  io::LocateTileReport report;
  std::string error;
  return io::loadLocateDbSource(source, &db, &report, &error) ? "loaded" : error;
}

// The file image loadLocateDbSource makes of the tiles around an estimate (allocating).
inline std::vector<std::uint8_t> mergedImage(const io::LocateDbSource& s) {
  io::LoadedLocateDb db;
  io::LocateTileReport report;
  std::string error;
  REQUIRE_MESSAGE(io::loadLocateDbSource(s, &db, &report, &error), error);
  const auto* p = static_cast<const std::uint8_t*>(static_cast<const void*>(db.storage.data()));
  return std::vector<std::uint8_t>(p, p + db.bytes);
}

inline std::vector<std::uint8_t> activeImage(const io::TileReloader& r) {
  return std::vector<std::uint8_t>(r.activeImage().data(), r.activeImage().data() + r.activeImage().size());
}

// load() + swap(); the allocations load() made.
inline std::size_t reload(io::TileReloader* r, double north_m, double east_m) {
  std::string error;
  const std::size_t before = threadAllocationCount();
  const bool loaded = r->load(north_m, east_m, &error);
  const std::size_t allocations = threadAllocationCount() - before;
  REQUIRE_MESSAGE(loaded, error);
  r->swap();
  return allocations;
}

// The block with panoramas in 12 m tiles with 4 m margins, at stem; the keys.
inline TileKeys writeGridTiles(const std::string& stem) {
  const io::SceneData scene = blockScene();
  io::LocateDbBuildOptions o = blockOptions();
  o.grid = true;
  o.grid_spacing_m = 8.0;
  o.tile_size_m = 12.0;
  o.tile_margin_m = 4.0;
  const TileKeys keys = io::locateDbTiles(scene, o);
  std::string error;
  for (const auto& [n, e] : keys) {
    o.tile_north = n, o.tile_east = e;
    io::LocateDbData tile;
    REQUIRE(io::buildLocateDb(scene, o, &tile, &error));
    REQUIRE(io::writeLocateDb(io::locateTilePath(stem, n, e), tile, &error));
  }
  return keys;
}

// The centre of a 12 m grid tile, (north, east) in metres.
inline std::pair<double, double> gridTileCentre(const std::pair<std::int32_t, std::int32_t>& key) {
  return {key.first * 12.0 + 6.0, key.second * 12.0 + 6.0};
}

inline void writeIndexOf(const std::string& stem) {
  std::map<std::pair<std::int32_t, std::int32_t>, std::string> files;
  io::LocateTileIndex index;
  std::string error;
  REQUIRE_MESSAGE(io::findLocateTiles(stem, &files, &error), error);
  REQUIRE_MESSAGE(io::indexLocateTiles(files, &index, &error), error);
  REQUIRE_MESSAGE(io::writeLocateTileIndex(io::locateTileIndexPath(stem), index, &error), error);
}

}  // namespace mapfix::test
