// mapfix-node's pose.locate.edge_check_ratio: the tracker's model reaches the localizer
// (io::AutoStart::setScene), so Castle-simu's tower frame 18, which the localizer refuses as
// ambiguous by default, starts the tracker; a tracker model that is not the database's is refused
// when the node is set up.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "castle_locate_db.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix_test.hpp"
#include "node_setup.hpp"
#include "temp_dir.hpp"
#include "tracker_source.hpp"

using namespace mapfix;
using namespace mapfix::node;

namespace {

constexpr int kTower = 18;

// Castle-simu on pose.init auto (castleAutoNode); `edge_check` the pose.locate key.
NodeConfig castleNode(const std::string& db_path, double edge_check, bool with_cube) {
  NodeConfig cfg = castleAutoNode(db_path, with_cube);
  std::string error;
  // The key alone: the exact-map checks (on by default on an exact map) are off.
  REQUIRE(io::setAutoStartOption(io::kExactMapKey, 0, &cfg.locate, &error));
  REQUIRE(io::setAutoStartOption("edge_check_ratio", edge_check, &cfg.locate, &error));
  return cfg;
}

// Frame kTower fed to the pose source with its true attitude: whether it was located.
bool locatesTower(TrackerPoseSource* source, const std::vector<io::TrajectoryRow>& truth,
                  const OutputFrames& frames) {
  const Pose& true_pose = truth[kTower - 1].camera_T_model;
  PoseEstimate est;
  const bool located = processCastleFrame(
      source, kTower, ahrsFromCameraRModel(true_pose.rotation, UpAxis::kPosY), frames, &est);
  MESSAGE("frame " << kTower << ": located " << located << ", " << std::string(source->lastLocateReason()));
  return located;
}

}  // namespace

TEST_CASE("pose.locate.edge_check_ratio: the tracker's model settles the castle tower's turned rival") {
  CastleAutoData data;
  if (!loadCastleAutoData(&data)) return;  // no ViSP data
  const char* db_path = data.db.c_str();
  const std::vector<io::TrajectoryRow>& truth = data.truth;
  std::string error;
  bool located[2] = {true, false};
  for (int with_check = 0; with_check < 2; ++with_check) {
    NodeParts parts;
    REQUIRE_MESSAGE(makeNodeParts(castleNode(db_path, with_check ? 1.5 : 0.0, true), &parts, &error), error);
    auto* source = dynamic_cast<TrackerPoseSource*>(parts.poses.get());
    REQUIRE(source != nullptr);
    REQUIRE(source->autoStart() != nullptr);
    CHECK(source->autoStart()->options().locate.localizer.edge_check_ratio == (with_check ? 1.5 : 0.0));
    located[with_check] = locatesTower(source, truth, parts.frames);
  }
  CHECK_FALSE(located[0]);  // ambiguous by default
  CHECK(located[1]);
  // The chateau alone as the tracker's model: not the database's (its cube lines have no edge).
  NodeParts parts;
  CHECK_FALSE(makeNodeParts(castleNode(db_path, 1.5, false), &parts, &error));
  CHECK(error.find("edge_check_ratio: the model is not the one the database was built from") !=
        std::string::npos);
  NodeParts plain;  // without the key the same model is taken as before
  CHECK_MESSAGE(makeNodeParts(castleNode(db_path, 0.0, false), &plain, &error), error);
  ::unlink(db_path);
}

// The exact-map checks (io::AutoStartOptions::exact_map): on when the tracker's map is exact
// (map.sigma_m 0, the default), off when pose.tracker_config declares its error or pose.locate
// turns them off; and left off, with the start going on, when the tracker's model is not the
// database's.
TEST_CASE("pose.init auto: the exact-map checks follow the tracker's map.sigma_m") {
  CastleAutoData data;
  if (!loadCastleAutoData(&data)) return;  // no ViSP data
  test::TempDir dir;
  const std::string inexact = dir.path + "/inexact.cfg";
  std::ofstream(inexact) << "map.sigma_m = 0.05\n";
  std::string error;
  auto options = [&](const NodeConfig& cfg) {
    NodeParts parts;
    REQUIRE_MESSAGE(makeNodeParts(cfg, &parts, &error), error);
    auto* source = dynamic_cast<TrackerPoseSource*>(parts.poses.get());
    REQUIRE(source != nullptr);
    REQUIRE(source->autoStart() != nullptr);
    return source->autoStart()->options();
  };
  const io::AutoStartOptions exact = options(castleAutoNode(data.db));
  CHECK(exact.locate.localizer.min_pose_edge_share == 0.5);
  CHECK(exact.locate.localizer.min_inliers == 4u);
  CHECK(exact.locate.localizer.located_climb_max_turn_rad > 0);
  CHECK(exact.locate.localizer.orbit_rival_ratio == 0.8);
  NodeConfig declared = castleAutoNode(data.db);
  declared.tracker_config_file = inexact;
  NodeConfig off = castleAutoNode(data.db);
  REQUIRE(io::setAutoStartOption(io::kExactMapKey, 0, &off.locate, &error));
  NodeConfig other_model = castleAutoNode(data.db, false);
  for (const NodeConfig& cfg : {declared, off, other_model}) {
    const io::AutoStartOptions o = options(cfg);
    CHECK(o.locate.localizer.min_pose_edge_share == 0.0);
    CHECK(o.locate.localizer.min_inliers == 5u);  // io::AutoStart's own default
  }
  // A key given keeps its value under the checks.
  NodeConfig given = castleAutoNode(data.db);
  REQUIRE(io::setAutoStartOption("min_inliers", 6, &given.locate, &error));
  CHECK(options(given).locate.localizer.min_inliers == 6u);
  CHECK(options(given).locate.localizer.min_pose_edge_share == 0.5);
  ::unlink(data.db.c_str());
}

// pose.locate.min_pose_edge_share (docs/LOCALIZATION.md section 7 "Session 14 (outline tests)"): the
// node's localizer asks the tracker's model about the pose's whole outline too. Frame 25 under draw
// 3's AHRS log, which the default starts on 2.4 cm / 3.4 deg off, is refused with the key; without
// the database's model (chateau alone) the node refuses the key at set-up, by name.
TEST_CASE("pose.locate.min_pose_edge_share: draw 3's near-wrong frame 25 refused, not started on") {
  CastleAutoData data;
  if (!loadCastleAutoData(&data)) return;  // no ViSP data
  const char* db_path = data.db.c_str();
  const std::vector<io::TrajectoryRow>& truth = data.truth;
  std::string error;
  constexpr int kFrame = 25;
  bool located[2] = {false, true};
  std::string reason[2];
  PoseEstimate est[2];
  for (int floor = 0; floor < 2; ++floor) {
    NodeConfig cfg = castleAutoNode(db_path);
    // The key alone: the exact-map checks (on by default on an exact map) are off.
    REQUIRE(io::setAutoStartOption(io::kExactMapKey, 0, &cfg.locate, &error));
    REQUIRE(io::setAutoStartOption("min_pose_edge_share", floor ? 0.5 : 0.0, &cfg.locate, &error));
    NodeParts parts;
    REQUIRE_MESSAGE(makeNodeParts(cfg, &parts, &error), error);
    auto* source = dynamic_cast<TrackerPoseSource*>(parts.poses.get());
    REQUIRE(source != nullptr);
    located[floor] = locatesUnderDraw(source, kFrame, "ahrs_seed3.csv", parts.frames, &est[floor]);
    reason[floor] = source->lastLocateReason();
    MESSAGE("floor " << floor << ": located " << located[floor] << ", " << reason[floor]);
  }
  REQUIRE(located[0]);  // the premise: the default starts 2.4 cm / 3.4 deg off
  const Pose& true_pose = truth[kFrame - 1].camera_T_model;
  CHECK(rotationErrorRad(est[0].camera_T_model, true_pose) > 2.0 * 3.14159265358979 / 180.0);
  CHECK_FALSE(located[1]);
  CHECK(reason[1] == "the image shows too little of the pose's outline");
  NodeConfig other_model = castleAutoNode(db_path, false);
  REQUIRE(io::setAutoStartOption("min_pose_edge_share", 0.5, &other_model.locate, &error));
  NodeParts parts;
  error.clear();
  CHECK_FALSE(makeNodeParts(other_model, &parts, &error));
  CHECK_MESSAGE(error.find("min_pose_edge_share: the model is not the one the database was built from") !=
                    std::string::npos,
                error);
  ::unlink(db_path);
}
