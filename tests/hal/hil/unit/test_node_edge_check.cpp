// mapfix-node's pose.locate.edge_check_ratio: the tracker's model reaches the localizer
// (io::AutoStart::setScene), so Castle-simu's tower frame 18, which the localizer refuses as
// ambiguous by default, starts the tracker; a tracker model that is not the database's is refused
// when the node is set up.
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "castle_locate_db.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix_test.hpp"
#include "node_setup.hpp"
#include "tracker_source.hpp"

using namespace mapfix;
using namespace mapfix::node;

namespace {

constexpr int kTower = 18;

// Castle-simu on pose.init auto (castleAutoNode); `edge_check` the pose.locate key.
NodeConfig castleNode(const std::string& db_path, double edge_check, bool with_cube) {
  NodeConfig cfg = castleAutoNode(db_path, with_cube);
  std::string error;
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
  MESSAGE("frame " << kTower << ": located " << located << ", " << source->lastLocateReason());
  return located;
}

}  // namespace

TEST_CASE("pose.locate.edge_check_ratio: the tracker's model settles the castle tower's turned rival") {
  const std::string db_file = castleDbFile();
  if (db_file.empty()) return;  // no ViSP data
  const char* db_path = db_file.c_str();
  std::string error;
  std::vector<io::TrajectoryRow> truth;
  REQUIRE_MESSAGE(io::readTrajectoryCsv(MAPFIX_CASTLE_GT, &truth, &error), error);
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
