// Tiled databases (mapfix-db --tile-size, io::loadLocateDbSource): the tiles around a position
// estimate merged into one database; the margin; refusals. The block of buildings is cut so that
// the best view of a query stands 0.5 m inside one tile and the position estimate 0.5 m inside its
// neighbour.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "alloc_counter.hpp"
#include "block_query.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/locate_tile_index.hpp"
#include "mapfix/io/locate_tiles.hpp"
#include "mapfix/io/tile_reloader.hpp"
#include "temp_dir.hpp"
#include "tile_windows_reference.hpp"

using namespace mapfix;

namespace {

using TileDir = mapfix::test::TempDir;

io::LocateDbBuildOptions blockOptions() {
  io::LocateDbBuildOptions o;
  o.up = UpAxis::kPosZ;
  o.intrinsics = test::blockCamera();
  return o;
}

// The scene, its whole database, the query pose, and a tiling whose boundary (along the level
// axis `axis`) lies 0.5 m before the best view's centre.
struct TiledBlock {
  io::SceneData scene = test::blockScene();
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
    truth = test::nearBestView(whole_db.db);
    std::size_t best = 0;
    for (std::size_t v = 0; v < whole.views.size(); ++v)
      best = whole.views[v].line_count > whole.views[best].line_count ? v : best;
    view_level = levelRModel(UpAxis::kPosZ) * test::viewPose(whole_db.db, best).originOfInverse();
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
    io::LocateDbSource s;
    s.path = path;
    s.near_set = true;
    s.north_m = axis == 0 ? boundary_m - 0.5 : view_level.x();
    s.east_m = axis == 1 ? boundary_m - 0.5 : view_level.y();
    s.radius_m = radius_m;
    return s;
  }
};

struct Located {
  bool located = false;
  double position_error_m = 1e9;
  std::size_t allocations = 1;
};

Located locate(const io::SceneData& scene, const LocateDb& db, const Pose& truth) {
  const test::ModelQuery q(scene, truth);
  LocalizerConfig config;
  std::vector<unsigned char> memory(Localizer::arenaBytes(config, db));
  Arena arena(memory.data(), memory.size());
  Localizer localizer;
  REQUIRE(ok(localizer.init(config, db, &arena)));
  LocateResult result;
  Located out;
  {
    test::AllocationScope scope;
    const Status s = localizer.locate(q.query, LocateMethod::kConventional, &result);
    out.allocations = scope.count();
    REQUIRE(ok(s));
  }
  out.located = ok(result.status);
  if (out.located) out.position_error_m = positionError(result.camera_T_model, truth);
  return out;
}

// A database independent of its view order: per view (by pose and kind) its lines, bases and
// series; the table as sorted (key, view, basis lines) entries.
using ViewId = std::vector<std::uint8_t>;
struct Canonical {
  std::map<ViewId, std::vector<std::uint8_t>> views;
  std::vector<std::tuple<std::size_t, ViewId, std::uint16_t, std::uint16_t>> table;
  bool operator==(const Canonical& o) const { return views == o.views && table == o.table; }
};

ViewId viewId(const DbView& v) {
  ViewId id(sizeof v.camera_T_model + sizeof v.kind);
  std::memcpy(id.data(), v.camera_T_model, sizeof v.camera_T_model);
  std::memcpy(id.data() + sizeof v.camera_T_model, &v.kind, sizeof v.kind);
  return id;
}

template <typename T>
void appendBytes(const T* records, std::size_t count, std::vector<std::uint8_t>* out) {
  const auto* p = static_cast<const std::uint8_t*>(static_cast<const void*>(records));
  out->insert(out->end(), p, p + count * sizeof(T));
}

Canonical canonical(const LocateDb& db) {
  Canonical c;
  for (std::uint32_t v = 0; v < db.views.size(); ++v) {
    std::vector<std::uint8_t> bytes;
    appendBytes(db.viewLines(v).data(), db.views[v].line_count, &bytes);
    for (std::uint32_t b = 0; b < db.views[v].basis_count; ++b) {
      const DbBasis& basis = db.bases[db.views[v].first_basis + b];
      appendBytes(&basis.a, 1, &bytes);
      appendBytes(&basis.b, 1, &bytes);
    }
    if (ViewKind(db.views[v].kind) == ViewKind::kPanorama)
      appendBytes(db.lineSeries(v, 0), std::size_t(db.views[v].line_count) * db.series_length, &bytes);
    c.views[viewId(db.views[v])] = bytes;
  }
  for (std::size_t k = 0; k + 1 < db.key_offsets.size(); ++k) {
    for (std::uint32_t i = db.key_offsets[k]; i < db.key_offsets[k + 1]; ++i) {
      const DbBasis& basis = db.bases[db.entries[i]];
      c.table.emplace_back(k, viewId(db.views[basis.view]), basis.a, basis.b);
    }
  }
  std::sort(c.table.begin(), c.table.end());
  return c;
}

std::string loadError(const io::LocateDbSource& source) {
  io::LoadedLocateDb db;
  io::LocateTileReport report;
  std::string error;
  return io::loadLocateDbSource(source, &db, &report, &error) ? "loaded" : error;
}

}  // namespace

TEST_CASE("tile names: only the writer's names belong to a set; --near parses N,E[,R]") {
  io::LocateDbSource s;
  std::string error;
  CHECK(io::parseLocateNear("12.5,-3", &s, &error));
  CHECK(s.near_set);
  CHECK(s.north_m == 12.5);
  CHECK(s.east_m == -3.0);
  CHECK(s.radius_m == -1.0);
  CHECK(io::parseLocateNear("1,2,40", &s, &error));
  CHECK(s.radius_m == 40.0);
  for (const char* bad : {"1", "1,2,", "1,2,-3", "a,b", "1,2,3,4", "1;2"}) {
    CHECK_FALSE(io::parseLocateNear(bad, &s, &error));
    CHECK(error.find("--near wants") != std::string::npos);
  }
}

TEST_CASE(
    "tiles around a position: the neighbour's view is found with the margin or with both tiles loaded") {
  TiledBlock b;
  TileDir dir;
  const std::string bare = dir.path + "/bare", margin = dir.path + "/margin";
  const std::size_t tiles = b.writeTiles(bare, 0.0);
  INFO("tile size " << b.tile_size_m << " m, boundary " << b.boundary_m << " m on level axis " << b.axis
                    << ", " << tiles << " tiles");
  REQUIRE(tiles >= 4);
  REQUIRE(b.writeTiles(margin, 1.0) >= tiles);

  // The whole database finds the pose (the reference).
  const Located whole = locate(b.scene, b.whole_db.db, b.truth);
  REQUIRE(whole.located);
  CHECK(whole.position_error_m < 0.05);

  io::LoadedLocateDb db;
  io::LocateTileReport report;
  std::string error;
  // One tile (radius 0), no margin: the best view is across the edge, not loaded.
  REQUIRE(io::loadLocateDbSource(b.near(bare, 0.0), &db, &report, &error));
  CHECK(report.tiled);
  CHECK(report.loaded.size() == 1);
  CHECK(report.duplicate_views == 0);
  CHECK(db.db.views.size() < b.whole.views.size());
  const Located one_bare = locate(b.scene, db.db, b.truth);
  CHECK_FALSE(one_bare.located);
  // The same tile with a 1 m margin holds it.
  REQUIRE(io::loadLocateDbSource(b.near(margin, 0.0), &db, &report, &error));
  CHECK(report.loaded.size() == 1);
  const Located one_margin = locate(b.scene, db.db, b.truth);
  CHECK(one_margin.located);
  CHECK(one_margin.position_error_m < 0.05);
  CHECK(one_margin.allocations == 0);
  // Both tiles (radius 1 m reaches across the edge), no margin.
  REQUIRE(io::loadLocateDbSource(b.near(bare, 1.0), &db, &report, &error));
  CHECK(report.loaded.size() >= 2);
  const Located both = locate(b.scene, db.db, b.truth);
  CHECK(both.located);
  CHECK(both.position_error_m < 0.05);
  CHECK(both.allocations == 0);
  CHECK(report.summary().find("loaded  " + bare + "_n") != std::string::npos);
}

TEST_CASE("every tile merged is the whole database: views shared by margins are kept once") {
  TiledBlock b;
  TileDir dir;
  for (const double margin_m : {0.0, 5.0}) {
    const std::string stem = dir.path + "/m" + std::to_string(int(margin_m));
    REQUIRE(b.writeTiles(stem, margin_m) >= 4);
    io::LocateDbSource all;
    all.path = stem;  // no estimate: every tile
    io::LoadedLocateDb db;
    io::LocateTileReport report;
    std::string error;
    REQUIRE_MESSAGE(io::loadLocateDbSource(all, &db, &report, &error), error);
    CHECK(db.db.views.size() == b.whole.views.size());
    CHECK(db.db.lines.size() == b.whole.lines.size());
    CHECK(db.db.bases.size() == b.whole.bases.size());
    CHECK(db.db.entries.size() == b.whole.entries.size());
    CHECK((report.duplicate_views > 0) == (margin_m > 0));
    const Located merged = locate(b.scene, db.db, b.truth);
    CHECK(merged.located);
    CHECK(merged.position_error_m < 0.05);
  }
}

TEST_CASE(
    "merging re-indexes everything: views, lines, bases, panorama series and table entries as in the whole") {
  const io::SceneData scene = test::blockScene();
  io::LocateDbBuildOptions o = blockOptions();
  o.grid = true;  // panoramas: their enhanced series are merged too
  o.grid_spacing_m = 8.0;
  io::LocateDbData whole;
  io::LoadedLocateDb whole_db;
  std::string error;
  REQUIRE(io::buildLocateDb(scene, o, &whole, &error));
  REQUIRE(io::bindLocateDbBytes(io::serializeLocateDb(whole), &whole_db, &error));
  REQUIRE(whole.series.size() > 0);
  o.tile_size_m = 12.0;
  o.tile_margin_m = 4.0;
  std::vector<io::LoadedLocateDb> tiles(io::locateDbTiles(scene, o).size());
  std::vector<const LocateDb*> dbs;
  std::vector<std::string> names;
  std::size_t i = 0;
  for (const auto& [n, e] : io::locateDbTiles(scene, o)) {
    o.tile_north = n;
    o.tile_east = e;
    io::LocateDbData tile;
    REQUIRE(io::buildLocateDb(scene, o, &tile, &error));
    REQUIRE(io::bindLocateDbBytes(io::serializeLocateDb(tile), &tiles[i], &error));
    dbs.push_back(&tiles[i].db);
    names.push_back(io::locateTilePath("t", n, e));
    ++i;
  }
  REQUIRE(dbs.size() >= 4);
  io::LocateDbData merged;
  io::LoadedLocateDb merged_db;
  std::size_t shared = 0;
  REQUIRE(io::mergeLocateDbs(dbs, names, &merged, &shared, &error));
  REQUIRE(io::bindLocateDbBytes(io::serializeLocateDb(merged), &merged_db, &error));
  CHECK(shared > 0);
  CHECK(merged_db.db.series.size() == whole_db.db.series.size());
  CHECK(canonical(merged_db.db) == canonical(whole_db.db));
}

TEST_CASE("tile sets: a directory, missing neighbours, corrupted and mismatched tiles") {
  TiledBlock b;
  TileDir dir;
  const std::string stem = dir.path + "/block";
  REQUIRE(b.writeTiles(stem, 0.0) >= 4);
  io::LoadedLocateDb db;
  io::LocateTileReport report;
  std::string error;
  // A directory of one set loads as its prefix does.
  REQUIRE(io::loadLocateDbSource(b.near(dir.path, 1.0), &db, &report, &error));
  const std::size_t from_dir = db.db.views.size();
  REQUIRE(io::loadLocateDbSource(b.near(stem, 1.0), &db, &report, &error));
  CHECK(db.db.views.size() == from_dir);
  // A radius reaching past the map: the tiles there are missing, a warning, not a failure.
  REQUIRE(io::loadLocateDbSource(b.near(stem, 200.0), &db, &report, &error));
  CHECK(report.missing.size() > 0);
  CHECK(db.db.views.size() == b.whole.views.size());
  CHECK(report.summary().find("missing " + stem + "_n") != std::string::npos);
  // Nowhere near the map, or no tile at all: an error.
  io::LocateDbSource far = b.near(stem, 1.0);
  far.north_m += 1e5;
  CHECK(loadError(far).find("no tile within the radius") != std::string::npos);
  CHECK(loadError(b.near(dir.path + "/nothing", 1.0)).find("no database file and no tiles") !=
        std::string::npos);

  // A tile of the set built with other hashing parameters is refused, named.
  const std::string other = dir.path + "/other";
  REQUIRE(b.writeTiles(other, 0.0) >= 4);
  HashConfig finer;
  finer.conventional_bin = 0.04;
  {
    TileDir scratch;
    b.writeTiles(scratch.path + "/x", 0.0, finer);
    // Replace one tile of `other` (the one the estimate is in) by its finer twin.
    io::LocateDbSource s = b.near(other, 1.0);
    REQUIRE(io::loadLocateDbSource(s, &db, &report, &error));
    REQUIRE(report.loaded.size() >= 2);
    const std::string victim = report.loaded.back();
    const std::string name = std::filesystem::path(victim).filename().string();
    std::filesystem::copy_file(scratch.path + "/x" + name.substr(std::string("other").size()), victim,
                               std::filesystem::copy_options::overwrite_existing);
    const std::string why = loadError(s);
    CHECK(why.find(victim + ": refused, its conventional table") != std::string::npos);
  }
  // A corrupted tile is refused with its name and the reason.
  REQUIRE(io::loadLocateDbSource(b.near(stem, 1.0), &db, &report, &error));
  const std::string victim = report.loaded.front();
  {
    std::fstream f(victim, std::ios::in | std::ios::out | std::ios::binary);
    const auto middle = std::streamoff(std::filesystem::file_size(victim) / 2);
    f.seekg(middle);
    const char byte = char(f.get() ^ 0x55);
    f.seekp(middle);
    f.put(byte);
  }
  const std::string why = loadError(b.near(stem, 1.0));
  CHECK(why.find(victim) != std::string::npos);
  CHECK(why.find("checksum mismatch") != std::string::npos);
  CHECK(why.find("refused") != std::string::npos);
  // Two sets in one directory: ask for a prefix.
  CHECK(loadError(b.near(dir.path, 1.0)).find("tile sets") != std::string::npos);
}

namespace {

// The file image loadLocateDbSource makes of the tiles around an estimate (allocating).
std::vector<std::uint8_t> mergedImage(const io::LocateDbSource& s) {
  io::LoadedLocateDb db;
  io::LocateTileReport report;
  std::string error;
  REQUIRE_MESSAGE(io::loadLocateDbSource(s, &db, &report, &error), error);
  const auto* p = static_cast<const std::uint8_t*>(static_cast<const void*>(db.storage.data()));
  return std::vector<std::uint8_t>(p, p + db.bytes);
}

std::vector<std::uint8_t> activeImage(const io::TileReloader& r) {
  return std::vector<std::uint8_t>(r.activeImage().data(), r.activeImage().data() + r.activeImage().size());
}

// load() + swap(); the allocations load() made.
std::size_t reload(io::TileReloader* r, double north_m, double east_m) {
  std::string error;
  const std::size_t before = test::threadAllocationCount();
  const bool loaded = r->load(north_m, east_m, &error);
  const std::size_t allocations = test::threadAllocationCount() - before;
  REQUIRE_MESSAGE(loaded, error);
  r->swap();
  return allocations;
}

}  // namespace

namespace {

// The block with panoramas in 12 m tiles with 4 m margins, at stem; the keys.
std::vector<std::pair<std::int32_t, std::int32_t>> writeGridTiles(const std::string& stem) {
  const io::SceneData scene = test::blockScene();
  io::LocateDbBuildOptions o = blockOptions();
  o.grid = true;
  o.grid_spacing_m = 8.0;
  o.tile_size_m = 12.0;
  o.tile_margin_m = 4.0;
  const auto keys = io::locateDbTiles(scene, o);
  std::string error;
  for (const auto& [n, e] : keys) {
    o.tile_north = n, o.tile_east = e;
    io::LocateDbData tile;
    REQUIRE(io::buildLocateDb(scene, o, &tile, &error));
    REQUIRE(io::writeLocateDb(io::locateTilePath(stem, n, e), tile, &error));
  }
  return keys;
}

void writeIndexOf(const std::string& stem) {
  std::map<std::pair<std::int32_t, std::int32_t>, std::string> files;
  io::LocateTileIndex index;
  std::string error;
  REQUIRE_MESSAGE(io::findLocateTiles(stem, &files, &error), error);
  REQUIRE_MESSAGE(io::indexLocateTiles(files, &index, &error), error);
  REQUIRE_MESSAGE(io::writeLocateTileIndex(io::locateTileIndexPath(stem), index, &error), error);
}

std::vector<std::uint8_t> fileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeBytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

}  // namespace

TEST_CASE("io::TileReloader: every window around a moving estimate, no allocation, the merge's bytes") {
  // Panoramas (their series re-indexed) and 4 m margins (views shared by neighbours).
  TileDir dir;
  const std::string stem = dir.path + "/g";
  const auto keys = writeGridTiles(stem);
  REQUIRE(keys.size() >= 4);
  std::string error;
  const double radius_m = 7.0;  // up to 3 x 3 tiles of 12 m
  io::TileReloader r;
  REQUIRE_MESSAGE(r.init(stem, radius_m, LocalizerConfig(), &error), error);
  CHECK(r.tileSizeM() == 12.0);
  std::size_t allocations = 0, windows = 0, largest = 0;
  for (const auto& [n, e] : keys) {
    for (const double dn : {0.5, 6.0, 11.5}) {
      for (const double de : {0.5, 6.0, 11.5}) {
        const double north = n * 12.0 + dn, east = e * 12.0 + de;
        allocations += reload(&r, north, east);
        io::LocateDbSource s;
        s.path = stem, s.near_set = true, s.north_m = north, s.east_m = east, s.radius_m = radius_m;
        INFO("estimate " << north << ", " << east);
        CHECK(activeImage(r) == mergedImage(s));
        CHECK(r.activeBytes() <= r.mergedCapacityBytes());
        CHECK(Localizer::arenaBytes(LocalizerConfig(), r.active()) <= r.localizerBytes());
        largest = std::max(largest, r.report().loaded.size());
        ++windows;
      }
    }
  }
  CHECK(windows == 9 * keys.size());
  CHECK(largest >= 4);  // merges of several tiles were compared, not only single tiles
  CHECK(allocations == 0);

  // Radius 0 at a tile's centre: that tile alone, as its file is.
  io::TileReloader one;
  REQUIRE(one.init(stem, 0.0, LocalizerConfig(), &error));
  CHECK(reload(&one, keys[0].first * 12.0 + 6.0, keys[0].second * 12.0 + 6.0) == 0);
  std::ifstream in(io::locateTilePath(stem, keys[0].first, keys[0].second), std::ios::binary);
  const std::vector<std::uint8_t> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(activeImage(one) == file);
  CHECK(one.report().loaded.size() == 1);
}

TEST_CASE("io::TileReloader: the neighbour's tiles brought by a move locate the frame; refusals keep the active set") {
  TiledBlock b;
  TileDir dir;
  const std::string bare = dir.path + "/bare";
  REQUIRE(b.writeTiles(bare, 0.0) >= 4);
  io::TileReloader r;
  std::string error;
  REQUIRE_MESSAGE(r.init(bare, 1.0, LocalizerConfig(), &error), error);
  const io::LocateDbSource near = b.near(bare, 1.0);
  // Far from the query first (the centre of the tile farthest from it): not located there.
  io::LocateDbBuildOptions o = blockOptions();
  o.tile_size_m = b.tile_size_m;
  double far_n = near.north_m, far_e = near.east_m;
  for (const auto& [n, e] : io::locateDbTiles(b.scene, o)) {
    const double cn = (n + 0.5) * b.tile_size_m, ce = (e + 0.5) * b.tile_size_m;
    if (std::hypot(cn - near.north_m, ce - near.east_m) > std::hypot(far_n - near.north_m, far_e - near.east_m))
      far_n = cn, far_e = ce;
  }
  REQUIRE(std::hypot(far_n - near.north_m, far_e - near.east_m) > 2 * b.tile_size_m);
  std::size_t allocations = reload(&r, far_n, far_e);
  CHECK_FALSE(locate(b.scene, r.active(), b.truth).located);
  // Moved to the estimate by the boundary: both tiles, located within 5 cm.
  allocations += reload(&r, near.north_m, near.east_m);
  CHECK(allocations == 0);
  CHECK(r.report().loaded.size() >= 2);
  const Located moved = locate(b.scene, r.active(), b.truth);
  CHECK(moved.located);
  CHECK(moved.position_error_m < 0.05);
  // The same estimate needs no other window; one off the map is refused, the active set stays.
  CHECK(r.windowAround(near.north_m + 1e-3, near.east_m) == r.activeWindow());
  const std::vector<std::uint8_t> before = activeImage(r);
  CHECK_FALSE(r.load(near.north_m + 1e5, near.east_m, &error));
  CHECK(error.find("no tile within the radius") != std::string::npos);
  // A tile rewritten after init (other size) is refused at the next load, named.
  const std::string victim = r.report().loaded.front();
  std::filesystem::resize_file(victim, std::filesystem::file_size(victim) - 8);
  CHECK_FALSE(r.load(near.north_m, near.east_m, &error));
  CHECK(error.find(victim) != std::string::npos);
  CHECK(activeImage(r) == before);
  // A corrupted tile is refused at init, before any flight.
  io::TileReloader refused;
  CHECK_FALSE(refused.init(bare, 1.0, LocalizerConfig(), &error));
  CHECK(error.find(victim) != std::string::npos);
}

TEST_CASE("tile-set index: round trip; start-up reads only the index, sized as from every tile; old sets as before") {
  TileDir dir;
  const std::string stem = dir.path + "/g";
  const auto keys = writeGridTiles(stem);
  REQUIRE(keys.size() >= 4);
  const double radius_m = 7.0;
  std::string error;
  io::TileReloader old_set;  // no index yet: every tile read
  REQUIRE_MESSAGE(old_set.init(stem, radius_m, LocalizerConfig(), &error), error);
  CHECK_FALSE(old_set.indexed());
  CHECK(old_set.initFilesRead().size() == keys.size());

  writeIndexOf(stem);
  io::LocateTileIndex index, back;
  std::map<std::pair<std::int32_t, std::int32_t>, std::string> files;
  REQUIRE(io::findLocateTiles(stem, &files, &error));  // the index is not taken for a tile
  CHECK(files.size() == keys.size());
  REQUIRE(io::indexLocateTiles(files, &index, &error));
  REQUIRE_MESSAGE(io::readLocateTileIndex(io::locateTileIndexPath(stem), &back, &error), error);
  CHECK(back.tile_size_m == 12.0);
  CHECK(back.enhanced_bins == index.enhanced_bins);
  REQUIRE(back.rows.size() == keys.size());
  CHECK(std::memcmp(back.rows.data(), index.rows.data(), back.rows.size() * sizeof back.rows[0]) == 0);
  for (const io::LocateTileIndexRow& row : back.rows)
    CHECK(row.bytes == std::filesystem::file_size(io::locateTilePath(stem, row.north, row.east)));

  // The tiles moved away: a start-up that reads only the index does not notice (the loads do).
  const std::string away = dir.path + "/away";
  std::filesystem::create_directory(away);
  for (const auto& [n, e] : keys)
    std::filesystem::rename(io::locateTilePath(stem, n, e), io::locateTilePath(away + "/g", n, e));
  io::TileReloader r;
  REQUIRE_MESSAGE(r.init(stem, radius_m, LocalizerConfig(), &error), error);
  CHECK(r.indexed());
  CHECK(r.initFilesRead() == std::vector<std::string>{io::locateTileIndexPath(stem)});
  CHECK(r.mergedCapacityBytes() == old_set.mergedCapacityBytes());
  CHECK(r.readCapacityBytes() == old_set.readCapacityBytes());
  CHECK(r.localizerBytes() == old_set.localizerBytes());  // the arena from the index's counts
  CHECK(r.sizing().find(std::to_string(keys.size()) + " tiles from the index") != std::string::npos);
  const double n0 = keys[0].first * 12.0 + 6.0, e0 = keys[0].second * 12.0 + 6.0;
  CHECK_FALSE(r.load(n0, e0, &error));
  CHECK(error.find("cannot open") != std::string::npos);
  for (const auto& [n, e] : keys)
    std::filesystem::rename(io::locateTilePath(away + "/g", n, e), io::locateTilePath(stem, n, e));
  // Every window as the old set loads it, byte for byte, without allocation.
  std::size_t allocations = 0;
  for (const auto& [n, e] : keys) {
    for (const double d : {0.5, 11.5}) {
      allocations += reload(&r, n * 12.0 + d, e * 12.0 + d);
      reload(&old_set, n * 12.0 + d, e * 12.0 + d);
      CHECK(activeImage(r) == activeImage(old_set));
    }
  }
  CHECK(allocations == 0);
  // A directory of the set finds its index too.
  io::TileReloader by_dir;
  REQUIRE_MESSAGE(by_dir.init(dir.path, radius_m, LocalizerConfig(), &error), error);
  CHECK(by_dir.initFilesRead() == std::vector<std::string>{io::locateTileIndexPath(stem)});
}

TEST_CASE("io::TileReloader: its buffers are sized for the windows the quadratic scan found, on the block's tiles") {
  TileDir dir;
  const std::string stem = dir.path + "/g";
  const auto keys = writeGridTiles(stem);
  std::vector<io::TileTerms> terms;  // what the scan before session 9 summed, from the files
  std::string error;
  for (const auto& [n, e] : keys) {
    io::LoadedLocateDb tile;
    REQUIRE_MESSAGE(io::loadLocateDb(io::locateTilePath(stem, n, e), &tile, &error), error);
    io::TileTerms t;
    t.north = n, t.east = e, t.bytes = (tile.bytes + 7) & ~std::size_t(7), t.views = tile.db.views.size();
    t.bases = tile.db.bases.size(), t.arena = Localizer::arenaBytes(LocalizerConfig(), tile.db);
    terms.push_back(t);
  }
  for (const bool indexed : {false, true}) {
    if (indexed) writeIndexOf(stem);
    for (const double radius_m : {0.0, 5.0, 6.0, 7.0, 13.0, 30.0}) {
      CAPTURE(indexed);
      CAPTURE(radius_m);
      io::TileReloader r;
      REQUIRE_MESSAGE(r.init(stem, radius_m, LocalizerConfig(), &error), error);
      CHECK(r.indexed() == indexed);
      const auto edge = std::int32_t(std::ceil(2.0 * radius_m / 12.0 - 1e-9)) + 1;
      const io::TileWindowSums want = test::quadraticLargestTileWindow(terms, edge);
      CHECK(r.mergedCapacityBytes() == want.bytes);
      CHECK(r.readCapacityBytes() == want.bytes);
      CHECK(r.localizerBytes() == want.arena);
      CHECK(io::largestTileWindow(terms, edge) == want);
    }
  }
}

TEST_CASE("tile-set index: a corrupt, truncated or other-version index is refused by name") {
  TileDir dir;
  const std::string stem = dir.path + "/g";
  writeGridTiles(stem);
  writeIndexOf(stem);
  const std::string path = io::locateTileIndexPath(stem);
  const std::vector<std::uint8_t> good = fileBytes(path);
  const auto refusal = [&](const std::vector<std::uint8_t>& bytes) {
    writeBytes(path, bytes);
    io::LocateTileIndex index;
    std::string error, init_error;
    CHECK_FALSE(io::readLocateTileIndex(path, &index, &error));
    io::TileReloader r;
    CHECK_FALSE(r.init(stem, 7.0, LocalizerConfig(), &init_error));  // refused, not read around
    CHECK(init_error == error);
    CHECK(error.find(path) == 0);
    return error;
  };
  std::vector<std::uint8_t> bytes = good;
  bytes[sizeof(io::LocateTileIndexHeader) + 9] ^= 0x40;  // a row's size
  CHECK(refusal(bytes).find("checksum mismatch") != std::string::npos);
  bytes = good;
  bytes[8] = 2;  // version 2
  CHECK(refusal(bytes).find("version 2, this program reads version 1") != std::string::npos);
  bytes = good;
  bytes.resize(bytes.size() - 8);
  CHECK(refusal(bytes).find("truncated") != std::string::npos);
  bytes = good;
  bytes[0] = 'X';
  CHECK(refusal(bytes).find("not a tile index") != std::string::npos);
  writeBytes(path, good);
  io::TileReloader r;
  std::string error;
  CHECK_MESSAGE(r.init(stem, 7.0, LocalizerConfig(), &error), error);
}

TEST_CASE("tile-set index: a tile that disagrees with the index is refused at its load, the loaded tiles kept") {
  TileDir dir;
  const std::string stem = dir.path + "/g";
  const auto keys = writeGridTiles(stem);
  writeIndexOf(stem);
  io::TileReloader r;
  std::string error;
  REQUIRE_MESSAGE(r.init(stem, 0.0, LocalizerConfig(), &error), error);
  const auto centre = [](const std::pair<std::int32_t, std::int32_t>& k) {
    return std::make_pair(k.first * 12.0 + 6.0, k.second * 12.0 + 6.0);
  };
  reload(&r, centre(keys[0]).first, centre(keys[0]).second);
  const std::vector<std::uint8_t> before = activeImage(r);
  const std::string victim = io::locateTilePath(stem, keys[1].first, keys[1].second);
  const std::vector<std::uint8_t> original = fileBytes(victim);
  SUBCASE("a valid tile of the same size, other bytes (its own CRC right): the index's CRC refuses it") {
    std::vector<std::uint8_t> other = original;
    other[sizeof(LocateDbHeader)] ^= 0x01;  // the first view's pose, lowest mantissa byte
    LocateDbHeader h;
    std::memcpy(&h, other.data(), sizeof h);
    h.payload_crc32 = crc32(other.data() + sizeof h, other.size() - sizeof h);
    std::memcpy(other.data(), &h, sizeof h);
    writeBytes(victim, other);
    io::LoadedLocateDb valid;
    REQUIRE_MESSAGE(io::loadLocateDb(victim, &valid, &error), error);  // a good tile on its own
    CHECK_FALSE(r.load(centre(keys[1]).first, centre(keys[1]).second, &error));
    CHECK(error == victim + ": refused: its CRC is not the tile index's (a tile of another build?)");
  }
  SUBCASE("another tile's file in its place (other size)") {
    writeBytes(victim, fileBytes(io::locateTilePath(stem, keys[0].first, keys[0].second)));
    REQUIRE(std::filesystem::file_size(victim) != original.size());
    CHECK_FALSE(r.load(centre(keys[1]).first, centre(keys[1]).second, &error));
    CHECK(error.find(victim + ": refused: its size is not the tile index's") == 0);
  }
  SUBCASE("its own CRC fails (a flipped byte): refused by its check") {
    std::vector<std::uint8_t> bad = original;
    bad[sizeof(LocateDbHeader)] ^= 0x01;
    writeBytes(victim, bad);
    CHECK_FALSE(r.load(centre(keys[1]).first, centre(keys[1]).second, &error));
    CHECK(error.find(victim) == 0);
    CHECK(error.find("checksum") != std::string::npos);
  }
  CHECK(activeImage(r) == before);  // the loaded tile stays in use
  writeBytes(victim, original);
  CHECK(reload(&r, centre(keys[1]).first, centre(keys[1]).second) == 0);
}

namespace {

io::LocateDbSource nearSource(const std::string& path, double north_m, double east_m, double radius_m) {
  io::LocateDbSource s;
  s.path = path, s.near_set = true, s.north_m = north_m, s.east_m = east_m, s.radius_m = radius_m;
  return s;
}

}  // namespace

TEST_CASE("tile-set index: mapfix-locate's load and the GPS fix's tile check read it; without one, the names") {
  TileDir dir;
  const std::string stem = dir.path + "/g";
  const auto keys = writeGridTiles(stem);
  REQUIRE(keys.size() >= 4);
  const auto [n0, e0] = keys[0];
  const double north = n0 * 12.0 + 6.0, east = e0 * 12.0 + 6.0;
  std::string error;
  const std::vector<std::uint8_t> from_names = mergedImage(nearSource(stem, north, east, 7.0));
  // An older tile of the prefix, not one the index lists (far off the map: its own window).
  const std::string stray = io::locateTilePath(stem, 50, 50);
  writeBytes(stray, fileBytes(io::locateTilePath(stem, n0, e0)));
  CHECK(io::hasLocateTileAround(nearSource(stem, 50 * 12.0 + 6.0, 50 * 12.0 + 6.0, 0.0), &error));  // no index: names
  std::filesystem::remove(stray);
  writeIndexOf(stem);
  writeBytes(stray, fileBytes(io::locateTilePath(stem, n0, e0)));  // listed by no index row
  const std::string dirs[] = {stem, dir.path};
  for (const std::string& path : dirs) {
    CAPTURE(path);
    CHECK(io::hasLocateTileAround(nearSource(path, north, east, 0.0), &error));
    bool refused = true;
    CHECK_FALSE(io::hasLocateTileAround(nearSource(path, 50 * 12.0 + 6.0, 50 * 12.0 + 6.0, 0.0), &error, &refused));
    CHECK_FALSE(refused);
    CHECK(error.find("no tile within the radius") != std::string::npos);
    CHECK(mergedImage(nearSource(path, north, east, 7.0)) == from_names);  // the same merge
    io::LocateDbSource all;
    all.path = path;
    io::LoadedLocateDb db;
    io::LocateTileReport report;
    REQUIRE_MESSAGE(io::loadLocateDbSource(all, &db, &report, &error), error);
    CHECK(report.loaded.size() == keys.size());  // the index's tiles, not the stray one
    CHECK(std::find(report.loaded.begin(), report.loaded.end(), stray) == report.loaded.end());
  }
  // A tile the index lists but whose file is gone: the check trusts the index, the load names it.
  const std::string gone = io::locateTilePath(stem, n0, e0);
  const std::vector<std::uint8_t> gone_bytes = fileBytes(gone);
  std::filesystem::remove(gone);
  CHECK(io::hasLocateTileAround(nearSource(stem, north, east, 0.0), &error));
  CHECK(loadError(nearSource(stem, north, east, 0.0)).find(gone) == 0);
  // A tile that is not its row's: refused by name.
  writeBytes(gone, fileBytes(io::locateTilePath(stem, keys[1].first, keys[1].second)));
  REQUIRE(std::filesystem::file_size(gone) != gone_bytes.size());
  CHECK(loadError(nearSource(stem, north, east, 0.0)) == gone + ": refused: its size is not the tile index's");
  writeBytes(gone, gone_bytes);
  CHECK(loadError(nearSource(stem, north, east, 0.0)) == "loaded");
}

TEST_CASE("tile-set index: a bad index is refused by name by mapfix-locate's load and the GPS fix's check") {
  TileDir dir;
  const std::string stem = dir.path + "/g";
  const auto keys = writeGridTiles(stem);
  writeIndexOf(stem);
  const std::string path = io::locateTileIndexPath(stem);
  std::vector<std::uint8_t> bytes = fileBytes(path);
  bytes[sizeof(io::LocateTileIndexHeader) + 9] ^= 0x40;  // a row's size
  writeBytes(path, bytes);
  const io::LocateDbSource s = nearSource(stem, keys[0].first * 12.0 + 6.0, keys[0].second * 12.0 + 6.0, 7.0);
  std::string error;
  bool refused = false;
  CHECK_FALSE(io::hasLocateTileAround(s, &error, &refused));
  CHECK(refused);  // said as a refusal, not as the edge of the map
  CHECK(error == path + ": tile index refused: checksum mismatch (rewrite it: mapfix-db --tile-size)");
  CHECK(loadError(s) == error);  // not silently read from the tiles
  io::LocateDbSource all;
  all.path = dir.path;
  CHECK(loadError(all) == error);
}
