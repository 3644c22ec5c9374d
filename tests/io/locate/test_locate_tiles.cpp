// Tiled databases (mapfix-db --tile-size, io::loadLocateDbSource): the tiles around a position
// estimate merged into one database; the margin; refusals. The block of buildings is cut so that
// the best view of a query stands 0.5 m inside one tile and the position estimate 0.5 m inside its
// neighbour (tile_fixture.hpp). The reloader and the tile-set index: test_tile_reloader.cpp,
// test_tile_index.cpp.
#include <algorithm>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "tile_fixture.hpp"

using namespace mapfix;
using namespace mapfix::test;

namespace {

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
  // A tile whose model had another edge count (a file more or less when it was built) is refused too.
  {
    const std::string recount = dir.path + "/recount";
    REQUIRE(b.writeTiles(recount, 0.0) >= 4);
    io::LocateDbSource s = b.near(recount, 1.0);
    REQUIRE(io::loadLocateDbSource(s, &db, &report, &error));
    REQUIRE(report.loaded.size() >= 2);
    const std::string victim = report.loaded.back();
    std::vector<std::uint8_t> bytes = fileBytes(victim);
    const double edges = double(b.scene.edges.size() + 1);
    std::memcpy(bytes.data() + offsetof(LocateDbHeader, reserved) + 6 * sizeof(double), &edges, sizeof edges);
    writeBytes(victim, bytes);
    CHECK(loadError(s).find(victim + ": refused, its model (its edge count)") != std::string::npos);
  }
  // A corrupted tile is refused with its name and the reason.
  REQUIRE(io::loadLocateDbSource(b.near(stem, 1.0), &db, &report, &error));
  const std::string victim = report.loaded.front();
  std::vector<std::uint8_t> bytes = fileBytes(victim);
  bytes[bytes.size() / 2] ^= 0x55;  // the middle byte
  writeBytes(victim, bytes);
  const std::string why = loadError(b.near(stem, 1.0));
  CHECK(why.find(victim) != std::string::npos);
  CHECK(why.find("checksum mismatch") != std::string::npos);
  CHECK(why.find("refused") != std::string::npos);
  // Two sets in one directory: ask for a prefix.
  CHECK(loadError(b.near(dir.path, 1.0)).find("tile sets") != std::string::npos);
}
