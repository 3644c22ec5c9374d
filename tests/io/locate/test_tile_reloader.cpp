// io::TileReloader: the tiles around a moving estimate reloaded into buffers sized at init, without
// allocation, byte for byte as loadLocateDbSource merges them; refusals keep the active set.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "tile_fixture.hpp"
#include "tile_windows_reference.hpp"

using namespace mapfix;
using namespace mapfix::test;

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
        INFO("estimate " << north << ", " << east);
        CHECK(activeImage(r) == mergedImage(nearSource(stem, north, east, radius_m)));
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
  const auto [north0, east0] = gridTileCentre(keys[0]);
  CHECK(reload(&one, north0, east0) == 0);
  CHECK(activeImage(one) == fileBytes(io::locateTilePath(stem, keys[0].first, keys[0].second)));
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
    if (std::hypot(cn - near.north_m, ce - near.east_m) >
        std::hypot(far_n - near.north_m, far_e - near.east_m))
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
