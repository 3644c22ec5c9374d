// mapfix-node's pose.locate.refit_tilt_before_ranking reaches the localizer of pose.init auto:
// Castle-simu's frame 29 under an unseen AHRS draw (tests/data/castle_simu/ahrs_seed5.csv), which
// the default localizer locates with the tower turned (0.73 m off, docs/LOCALIZATION.md section
// 7, session 12 tilt re-fit), is refused as ambiguous with the key; the node's JSON and --locate
// take it as 0 or 1 and refuse any other value by name.
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "castle_locate_db.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/track_inputs.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix_test.hpp"
#include "node_config.hpp"
#include "node_setup.hpp"
#include "temp_file.hpp"
#include "tracker_source.hpp"

using namespace mapfix;
using namespace mapfix::node;

namespace {

constexpr int kTurnedFrame = 29;

// Castle-simu (chateau and the placed cube) on pose.init auto with the key at `refit`.
NodeConfig castleNode(const std::string& db_path, bool refit) {
  NodeConfig cfg = castleAutoNode(db_path);
  std::string error;
  // The key alone: the exact-map checks (on by default on an exact map) are off.
  REQUIRE(io::setAutoStartOption(io::kExactMapKey, 0, &cfg.locate, &error));
  REQUIRE(io::setAutoStartOption("refit_tilt_before_ranking", refit ? 1 : 0, &cfg.locate, &error));
  return cfg;
}

// Frame kTurnedFrame fed to the pose source with the draw-5 log's attitude: whether it was located;
// *est the source's estimate.
bool locatesTurnedFrame(TrackerPoseSource* source, const OutputFrames& frames, PoseEstimate* est) {
  const bool located = locatesUnderDraw(source, kTurnedFrame, "ahrs_seed5.csv", frames, est);
  MESSAGE("frame " << kTurnedFrame << ": located " << located << ", "
                   << std::string(source->lastLocateReason()));
  return located;
}

}  // namespace

TEST_CASE("pose.locate.refit_tilt_before_ranking: draw 5's turned-tower frame refused, not started on") {
  CastleAutoData data;
  if (!loadCastleAutoData(&data)) return;  // no ViSP data
  const char* db_path = data.db.c_str();
  const std::vector<io::TrajectoryRow>& truth = data.truth;
  std::string error;
  bool located[2] = {false, true};
  std::string reason[2];
  PoseEstimate est[2];
  for (int refit = 0; refit < 2; ++refit) {
    NodeParts parts;
    REQUIRE_MESSAGE(makeNodeParts(castleNode(db_path, refit == 1), &parts, &error), error);
    auto* source = dynamic_cast<TrackerPoseSource*>(parts.poses.get());
    REQUIRE(source != nullptr);
    REQUIRE(source->autoStart() != nullptr);
    CHECK(source->autoStart()->options().locate.localizer.refit_tilt_before_ranking == (refit == 1));
    located[refit] = locatesTurnedFrame(source, parts.frames, &est[refit]);
    reason[refit] = source->lastLocateReason();
  }
  REQUIRE(located[0]);  // the premise: the default starts on the turned tower
  CHECK(positionError(est[0].camera_T_model, truth[kTurnedFrame - 1].camera_T_model) > 0.5);
  CHECK_FALSE(located[1]);
  CHECK(reason[1].rfind("ambiguous", 0) == 0);
  ::unlink(db_path);
}

TEST_CASE("pose.locate.refit_tilt_before_ranking: 0 or 1 from the JSON and --locate, other values refused") {
  NodeConfig cfg;
  std::string error;
  bool help = false;
  const char* args[] = {"mapfix-node", "--locate", "refit_tilt_before_ranking=1"};
  REQUIRE_MESSAGE(parseCommandLine(3, const_cast<char**>(args), &cfg, &error, &help), error);
  CHECK(cfg.locate.locate.localizer.refit_tilt_before_ranking);
  CHECK_FALSE(cfg.locate.locate.localizer.refit_tilt_counts_lines);
  CHECK(io::describeAutoStartOptions(io::AutoStartOptions(), "pose.locate.")
            .find("pose.locate.refit_tilt_before_ranking = 0  #") != std::string::npos);
  const char* bad[] = {"mapfix-node", "--locate", "refit_tilt_before_ranking=0.5"};
  NodeConfig c;
  CHECK_FALSE(parseCommandLine(3, const_cast<char**>(bad), &c, &error, &help));
  CHECK_MESSAGE(error.find("refit_tilt_before_ranking 0.5: want 0 or 1") != std::string::npos, error);
  NodeConfig on, refused;
  const std::string on_json =
      test::writeTempFile("{ \"pose\": { \"locate\": { \"refit_tilt_before_ranking\": 1 } } }");
  CHECK_MESSAGE(loadConfigFile(on_json, &on, &error), error);
  CHECK(on.locate.locate.localizer.refit_tilt_before_ranking);
  const std::string bad_json =
      test::writeTempFile("{ \"pose\": { \"locate\": { \"refit_tilt_before_ranking\": 2 } } }");
  CHECK_FALSE(loadConfigFile(bad_json, &refused, &error));
  CHECK_MESSAGE(error.find("pose.locate.refit_tilt_before_ranking 2: want 0 or 1") != std::string::npos,
                error);
  ::unlink(on_json.c_str());
  ::unlink(bad_json.c_str());
}
