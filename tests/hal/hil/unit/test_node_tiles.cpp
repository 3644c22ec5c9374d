// mapfix-node on a tile set (pose.db a tile prefix): pose.near / --near, the first 3D GPS fix
// as the position estimate when there is no pose.near (the tiles are loaded then, not at start-up),
// every tile with neither (a lost tracker's reloads: test_node_tile_loader.cpp).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "castle_locate_db.hpp"
#include "mapfix/geometry/geodetic.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/locate_tile_index.hpp"
#include "mapfix/io/locate_tiles.hpp"
#include "node_config.hpp"
#include "node_tiles_fixture.hpp"
#include "node_setup.hpp"
#include "temp_file.hpp"
#include "tracker_source.hpp"

using namespace mapfix;
using namespace mapfix::node;
using namespace mapfix::node::test_tiles;

namespace {

std::string configError(const std::string& json) {
  const std::string path = test::writeTempFile(json);
  NodeConfig cfg;
  std::string error;
  const bool loaded = loadConfigFile(path, &cfg, &error);
  ::unlink(path.c_str());
  return loaded ? "loaded" : error;
}

}  // namespace

TEST_CASE("pose.near and --near: [north, east] or [north, east, radius]; bad values are named") {
  NodeConfig cfg;
  std::string error;
  const std::string path = test::writeTempFile(R"({ "pose": { "init": "auto", "db": "t", "near": [12.5, -3, 40] } })");
  REQUIRE_MESSAGE(loadConfigFile(path, &cfg, &error), error);
  ::unlink(path.c_str());
  CHECK(cfg.near_set);
  CHECK(cfg.near_north_m == 12.5);
  CHECK(cfg.near_east_m == -3.0);
  CHECK(cfg.near_radius_m == 40.0);
  CHECK(configError(R"({ "pose": { "init": "auto", "db": "t", "near": [1, 2] } })") == "loaded");
  for (const char* bad : {R"([1])", R"([1, "a"])", R"([1, 2, -1])", R"("1,2")", R"([1, 2, 3, 4])"}) {
    const std::string e = configError(std::string(R"({ "pose": { "init": "auto", "db": "t", "near": )") + bad + "} }");
    CHECK_MESSAGE(e.find("pose.near wants [north, east] or [north, east, radius]") != std::string::npos, e);
  }
  CHECK(configError(R"({ "pose": { "db": "t", "near": [1, 2] } })").find("position estimate of pose.init auto") !=
        std::string::npos);
  bool help = false;
  NodeConfig cli;
  const char* args[] = {"mapfix-node", "--init", "auto", "--db", "t", "--near", "1,2,0.5"};
  REQUIRE_MESSAGE(parseCommandLine(7, const_cast<char**>(args), &cli, &error, &help), error);
  CHECK(cli.near_set);
  CHECK(cli.near_radius_m == 0.5);
  const char* bad[] = {"mapfix-node", "--init", "auto", "--db", "t", "--near", "1"};
  CHECK_FALSE(parseCommandLine(7, const_cast<char**>(bad), &cli, &error, &help));
  CHECK(error.find("--near wants N,E or N,E,RADIUS") != std::string::npos);
}

TEST_CASE("pose.db tiles: around pose.near at start-up, around the first GPS fix later, all of them with neither") {
  TempDir dir;
  const std::string stem = dir.path + "/castle";
  const std::size_t tiles = castleTilesOrSkip(stem);
  if (tiles == 0) return;
  std::string error;
  CastleNode c(stem);
  const auto frame1_tile = tileOf(c.level(0));

  SUBCASE("pose.near: the tiles around it, loaded at start-up") {
    c.cfg.near_set = true;
    c.cfg.near_north_m = c.level(0).x(), c.cfg.near_east_m = c.level(0).y(), c.cfg.near_radius_m = 0.1;
    NodeParts parts;
    REQUIRE_MESSAGE(makeNodeParts(c.cfg, &parts, &error), error);
    auto* source = dynamic_cast<TrackerPoseSource*>(parts.poses.get());
    REQUIRE(source->autoStart() != nullptr);
    const io::LocateTileReport& r = source->autoStart()->tiles();
    CHECK(r.tiled);
    CHECK(holds(r, frame1_tile));
    CHECK(r.loaded.size() < tiles);
    CHECK(std::string(source->state()) == "tracker: locating (no pose yet)");
  }
  SUBCASE("model.origin, no pose.near, a pose.db that is no tile set: refused at start-up") {
    c.cfg.has_origin = true;
    c.cfg.database_file = dir.path + "/nothing";
    NodeParts parts;
    CHECK_FALSE(makeNodeParts(c.cfg, &parts, &error));
    CHECK(error.find("pose.db " + dir.path + "/nothing: no database file and no tiles") != std::string::npos);
  }
  SUBCASE("model.origin, an index that fails its check: the GPS fix's tiles refused (said so), nothing loaded") {
    std::map<std::pair<std::int32_t, std::int32_t>, std::string> files;
    io::LocateTileIndex index;
    REQUIRE_MESSAGE(io::findLocateTiles(stem, &files, &error), error);
    REQUIRE_MESSAGE(io::indexLocateTiles(files, &index, &error), error);
    REQUIRE_MESSAGE(io::writeLocateTileIndex(io::locateTileIndexPath(stem), index, &error), error);
    std::FILE* f = std::fopen(io::locateTileIndexPath(stem).c_str(), "r+b");  // a row's byte changed: its CRC fails
    REQUIRE(f != nullptr);
    const long at = long(sizeof(io::LocateTileIndexHeader)) + 9;
    std::fseek(f, at, SEEK_SET);
    const int byte = std::fgetc(f);
    std::fseek(f, at, SEEK_SET);
    std::fputc(byte ^ 0x40, f);
    std::fclose(f);
    c.setOrigin();
    NodeParts parts;
    REQUIRE_MESSAGE(makeNodeParts(c.cfg, &parts, &error), error);
    auto* source = dynamic_cast<TrackerPoseSource*>(parts.poses.get());
    io::SimAhrs ahrs(7, 30.0, 0.5, 40.0);
    PoseEstimate est;
    AutopilotState ap = autopilotAttitude(ahrs.next(c.truth[0].camera_T_model.rotation, UpAxis::kPosY), parts.frames,
                                          c.slot(0, 0).t_capture_ns);
    c.setGpsFix(c.level(0), c.slot(1, 1).t_capture_ns, &ap);  // on the map: a tile is there
    REQUIRE(source->process(c.slot(1, 1), ap, &est) == 0);
    CHECK(source->autoStart() == nullptr);
    CHECK(std::string(source->takeNotice()) == "mapfix: tiles at the GPS fix refused, retrying");
  }
  SUBCASE("neither pose.near nor model.origin: every tile") {
    NodeParts parts;
    REQUIRE_MESSAGE(makeNodeParts(c.cfg, &parts, &error), error);
    auto* source = dynamic_cast<TrackerPoseSource*>(parts.poses.get());
    REQUIRE(source->autoStart() != nullptr);
    CHECK(source->autoStart()->tiles().loaded.size() == tiles);
  }
  SUBCASE("model.origin, no pose.near: nothing loaded until a 3D GPS fix; then the tiles around it") {
    c.setOrigin();
    NodeParts parts;
    REQUIRE_MESSAGE(makeNodeParts(c.cfg, &parts, &error), error);
    auto* source = dynamic_cast<TrackerPoseSource*>(parts.poses.get());
    CHECK(source->autoStart() == nullptr);
    CHECK(std::string(source->state()) == "tracker: waiting for a GPS fix (tiles)");
    CHECK(source->locating());
    io::SimAhrs ahrs(7, 30.0, 0.5, 40.0);
    PoseEstimate est;
    AutopilotState ap = autopilotAttitude(ahrs.next(c.truth[0].camera_T_model.rotation, UpAxis::kPosY), parts.frames,
                                          c.slot(0, 0).t_capture_ns);
    REQUIRE(source->process(c.slot(0, 0), ap, &est) == 0);  // no fix yet: not located, nothing loaded
    CHECK(source->autoStart() == nullptr);
    CHECK(source->takeNotice() == nullptr);
    // A 3D fix (through model.origin, as GPS_RAW_INT carries it) 1 km off the map: no tile there,
    // said, nothing loaded; retried with a fix at least 5 s later.
    c.setGpsFix(c.level(0) + Eigen::Vector3d(1000, 0, 0), c.slot(1, 1).t_capture_ns, &ap);
    REQUIRE(source->process(c.slot(1, 1), ap, &est) == 0);
    CHECK(source->autoStart() == nullptr);
    CHECK(std::string(source->takeNotice()) == "mapfix: no tiles at the GPS fix, retrying");
    // The fix at frame 1's camera, 6 s later.
    constexpr std::uint64_t kLater = 200;
    c.setGpsFix(c.level(0), c.slot(1, kLater + 1).t_capture_ns, &ap);
    int located_at = -1;
    for (std::uint64_t k = kLater + 1; k < kLater + 10 && located_at < 0; ++k) {
      const std::size_t i = std::size_t(k % 3);  // frames 1-3, where the camera barely moves
      c.setAttitude(&ahrs, parts.frames, i, c.slot(i, k).t_capture_ns, &ap);
      REQUIRE(source->process(c.slot(i, k), ap, &est) >= 0);
      if (k == kLater + 1) {  // the fix's frame: the tiles load on the loader thread, none used yet
        CHECK(source->autoStart() == nullptr);
        CHECK(std::string(source->takeNotice()) == "mapfix: loading the tiles at the first GPS fix");
        CHECK(std::string(source->state()) == "tracker: loading the tiles at the first GPS fix");
        REQUIRE(source->tileLoader().waitForLoad(60000.0));  // as a load shorter than a frame period
      }
      if (k == kLater + 2) {  // swapped in at this frame's start, located from it on
        REQUIRE(source->autoStart() != nullptr);
        CHECK(std::string(source->takeNotice()) == "mapfix: tiles loaded at the first GPS fix");
        CHECK(source->stats().locate_attempts == 1);
        const io::LocateTileReport& r = source->autoStart()->tiles();
        CHECK(holds(r, frame1_tile));
        CHECK(r.loaded.size() < tiles);
      }
      if (source->stats().located > 0) located_at = int(k);
    }
    CHECK(located_at >= 1);
  }
}
