// The tile-set index (mapfix-db --tile-size writes <stem>.mfxtiles): its round trip, start-up from
// the index alone, refusals of a bad index or of a tile that disagrees with it, and its readers
// (mapfix-locate's load, the GPS fix's tile check).
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "tile_fixture.hpp"

using namespace mapfix;
using namespace mapfix::test;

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
  const auto [n0, e0] = gridTileCentre(keys[0]);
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

TEST_CASE(
    "tile-set index: a tile that disagrees with the index is refused at its load, the loaded tiles kept") {
  TileDir dir;
  const std::string stem = dir.path + "/g";
  const auto keys = writeGridTiles(stem);
  writeIndexOf(stem);
  io::TileReloader r;
  std::string error;
  REQUIRE_MESSAGE(r.init(stem, 0.0, LocalizerConfig(), &error), error);
  const auto [north0, east0] = gridTileCentre(keys[0]);
  const auto [north1, east1] = gridTileCentre(keys[1]);
  reload(&r, north0, east0);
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
    CHECK_FALSE(r.load(north1, east1, &error));
    CHECK(error == victim + ": refused: its CRC is not the tile index's (a tile of another build?)");
  }
  SUBCASE("another tile's file in its place (other size)") {
    writeBytes(victim, fileBytes(io::locateTilePath(stem, keys[0].first, keys[0].second)));
    REQUIRE(std::filesystem::file_size(victim) != original.size());
    CHECK_FALSE(r.load(north1, east1, &error));
    CHECK(error.find(victim + ": refused: its size is not the tile index's") == 0);
  }
  SUBCASE("its own CRC fails (a flipped byte): refused by its check") {
    std::vector<std::uint8_t> bad = original;
    bad[sizeof(LocateDbHeader)] ^= 0x01;
    writeBytes(victim, bad);
    CHECK_FALSE(r.load(north1, east1, &error));
    CHECK(error.find(victim) == 0);
    CHECK(error.find("checksum") != std::string::npos);
  }
  CHECK(activeImage(r) == before);  // the loaded tile stays in use
  writeBytes(victim, original);
  CHECK(reload(&r, north1, east1) == 0);
}

TEST_CASE(
    "tile-set index: mapfix-locate's load and the GPS fix's tile check read it; without one, the names") {
  TileDir dir;
  const std::string stem = dir.path + "/g";
  const auto keys = writeGridTiles(stem);
  REQUIRE(keys.size() >= 4);
  const auto [n0, e0] = keys[0];
  const auto [north, east] = gridTileCentre(keys[0]);
  const auto [stray_north, stray_east] = gridTileCentre({50, 50});
  std::string error;
  const std::vector<std::uint8_t> from_names = mergedImage(nearSource(stem, north, east, 7.0));
  // An older tile of the prefix, not one the index lists (far off the map: its own window).
  const std::string stray = io::locateTilePath(stem, 50, 50);
  writeBytes(stray, fileBytes(io::locateTilePath(stem, n0, e0)));
  CHECK(io::hasLocateTileAround(nearSource(stem, stray_north, stray_east, 0.0), &error));  // no index: names
  std::filesystem::remove(stray);
  writeIndexOf(stem);
  writeBytes(stray, fileBytes(io::locateTilePath(stem, n0, e0)));  // listed by no index row
  const std::string dirs[] = {stem, dir.path};
  for (const std::string& path : dirs) {
    CAPTURE(path);
    CHECK(io::hasLocateTileAround(nearSource(path, north, east, 0.0), &error));
    bool refused = true;
    CHECK_FALSE(io::hasLocateTileAround(nearSource(path, stray_north, stray_east, 0.0), &error, &refused));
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
  CHECK(loadError(nearSource(stem, north, east, 0.0)) ==
        gone + ": refused: its size is not the tile index's");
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
  const auto [north, east] = gridTileCentre(keys[0]);
  const io::LocateDbSource s = nearSource(stem, north, east, 7.0);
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
