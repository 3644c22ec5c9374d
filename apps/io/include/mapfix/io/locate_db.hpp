#pragma once
// Building, writing and loading the localization database (core/locate/locate_db.hpp is the
// format and the in-place query structure). Allocates; offline and start-up only.
//
//   LocateDbBuildOptions o;  o.up = UpAxis::kPosY;  o.intrinsics = k;  o.facade = true;
//   LocateDbData data;  buildLocateDb(scene, o, &data, &error);  writeLocateDb("castle.mfxdb", data, &error);
//   LoadedLocateDb db;  loadLocateDb("castle.mfxdb", &db, &error);   // db.db is a bound LocateDb
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/scene_data.hpp"
#include "mapfix/locate/locate_db.hpp"

namespace mapfix::io {

struct LocateDbBuildOptions {
  UpAxis up = UpAxis::kPosZ;
  Intrinsics intrinsics;  // the facade views' camera (width, height set)
  HashConfig hash;
  bool facade = true;
  bool grid = false;
  // Facade views (seed 7.2.1.1): faces whose normal is within 60 deg of horizontal, grouped by
  // direction (peaks of an area-weighted azimuth histogram) and by proximity; per group the
  // camera looks at the group's centroid from where the group fills fill_fraction of the view,
  // from each of these azimuth offsets and elevation angles.
  std::vector<double> facade_azimuths_deg = {-30.0, 0.0, 30.0};
  std::vector<double> facade_elevations_deg = {0.0, 25.0};
  double fill_fraction = 0.8;
  double group_gap_m = 2.0;  // faces of one direction closer than this are one group
  // The direction histogram's 10-degree bins. false (the default, every figure measured so far):
  // bins from 0 deg, so walls along the model's axes sit on a bin edge and a map off by a
  // nanometre can turn the facade views by 10 deg (Castle-simu: 16 of 40 frames -> 10-16, one
  // wrong pose; docs/LOCALIZATION.md section 4). true: bins centred on multiples of 10 deg, each
  // peak refined to the area-weighted mean azimuth of its walls within 15 deg, so the views move
  // with the map only as much as its walls turn. Opt-in until the results and tests set on the
  // default views are measured again on these.
  bool facade_bins_on_axes = false;
  // Panoramic grid (seed 7.3.2): positions spaced grid_spacing_m over the model's horizontal
  // extent at grid_height_m above its lowest point; explicit positions (model frame) are added.
  double grid_spacing_m = 2.0;
  double grid_height_m = 1.5;
  std::vector<Eigen::Vector3d> grid_positions;
  // View sphere around compact objects (connected parts of the model at most sphere_max_extent_m
  // across): rings of cameras at these elevations, every sphere_azimuth_step_deg, looking at the
  // object's centre from where it fills fill_fraction of the view.
  bool sphere = false;
  double sphere_max_extent_m = 30.0;
  double sphere_azimuth_step_deg = 30.0;
  std::vector<double> sphere_elevations_deg = {0.0, 30.0, 60.0};
  std::uint32_t min_view_lines = 4;  // views seeing fewer lines are dropped
  double min_line_length = 0.03;     // view units
  // Tile (north, east index of tile_size_m squares of the level frame); size 0: no tiling.
  double tile_size_m = 0.0;
  double map_sigma_m = 0.0;  // the model's error in metres, stored for the localizer (0: unknown)
  std::int32_t tile_north = 0, tile_east = 0;
  double tile_margin_m = 0.0;  // views this far outside the tile are kept too
  int threads = 2;
  std::function<void(std::size_t done, std::size_t total)> progress;
};

struct LocateDbData {
  std::vector<DbView> views;
  std::vector<DbLine> lines;
  std::vector<DbBasis> bases;
  std::vector<std::uint32_t> key_offsets;
  std::vector<std::uint32_t> entries;
  std::vector<std::uint8_t> series;
  HashConfig hash;
  UpAxis up = UpAxis::kPosZ;
  std::int32_t tile_north = 0, tile_east = 0;
  double tile_size_m = 0.0;
  // The model's dominant horizontal wall directions (LocateDb::wall_azimuth_rad), at most 4.
  std::vector<double> wall_azimuth_rad;
  double map_sigma_m = 0.0;  // LocateDb::map_sigma_m (0: unknown)
  std::uint32_t model_edge_count = 0;  // LocateDb::model_edge_count (0: unknown)
};

// False with *error when it cannot be built; *no_view (when given) then says whether the reason is
// that no viewpoint sees enough vertical lines (a tile of open ground: mapfix-db leaves it out).
bool buildLocateDb(const SceneData& scene, const LocateDbBuildOptions& options, LocateDbData* out,
                   std::string* error, bool* no_view = nullptr);
// The tiles (north, east) of options.tile_size_m that hold at least one viewpoint's camera centre
// within options.tile_margin_m of their square: what mapfix-db --tile-size builds. Empty when untiled.
std::vector<std::pair<std::int32_t, std::int32_t>> locateDbTiles(const SceneData& scene,
                                                                 const LocateDbBuildOptions& options);
std::vector<std::uint8_t> serializeLocateDb(const LocateDbData& data);
bool writeLocateDb(const std::string& path, const LocateDbData& data, std::string* error);

// The file in one 8-byte aligned buffer, bound.
struct LoadedLocateDb {
  std::vector<std::uint64_t> storage;
  std::size_t bytes = 0;
  LocateDb db;
};
// "path: reason" on failure (truncated, corrupted, other version, not a database).
bool loadLocateDb(const std::string& path, LoadedLocateDb* out, std::string* error);
bool bindLocateDbBytes(const std::vector<std::uint8_t>& bytes, LoadedLocateDb* out, std::string* error);

// The tile file name of a tile: <stem>_n<north>_e<east>.mfxdb, and the tiles within radius_m of a
// level-frame position (what a board loads around its position estimate).
std::string locateTilePath(const std::string& stem, std::int32_t north, std::int32_t east);
// The tiles within a radius of an estimate: the key rectangle [n0, n1] x [e0, e1] (what
// locateTilesAround lists), computed without allocating.
struct TileWindow {
  std::int32_t n0 = 0, n1 = -1, e0 = 0, e1 = -1;
  bool operator==(const TileWindow& o) const { return n0 == o.n0 && n1 == o.n1 && e0 == o.e0 && e1 == o.e1; }
  bool operator!=(const TileWindow& o) const { return !(*this == o); }
};
TileWindow tileWindowAround(double north_m, double east_m, double tile_size_m, double radius_m);
std::vector<std::pair<std::int32_t, std::int32_t>> locateTilesAround(double north_m, double east_m,
                                                                     double tile_size_m, double radius_m);

}  // namespace mapfix::io
