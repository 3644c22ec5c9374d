// LocalizerConfig::rival_rms_ratio (docs/LOCALIZATION.md section 7 "Castle-simu", session 10
// rival's resection): Castle-simu's frame 36 under an exact AHRS has the castle turned 90 degrees
// 0.53 m away as its runner-up (4 lines to the best's 5: refused as ambiguous by default); resected
// as the best is, its corners fit one camera at 1.3 px where the right best's fit at 0.6 px, so
// with a ratio of 1.5 it is no rival and the frame is located at the truth (both resections have
// the 8 control points the comparison needs; asked for more, the frame stays refused). Through the real
// pipeline (corner features of ViSP's image), then the localizer alone on that query, which must
// not allocate.
#include <string>

#include "castle_query.hpp"
#include "located_run.hpp"

using namespace mapfix;

namespace {

using Run = test::LocatedRun;

Run locate(const LocateDb& db, const LocateQuery& query, const LocalizerConfig& config) {
  return test::locateOnce(db, query, config);
}

}  // namespace

TEST_CASE("rival_rms_ratio: a runner-up whose corners fit one camera far worse than the best's is no rival") {
  if (!test::castleInstalled()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  std::string error;
  test::CastleFrameQuery castle;
  REQUIRE_MESSAGE(castle.load(36, false, &error), error);
  const io::LoadedLocateDb& db = castle.db;
  const io::FrameLocator& locator = castle.locator;
  const io::TrajectoryRow& row = castle.row;

  LocalizerConfig config = io::FrameLocator::localizerConfig(castle.options);
  const Run plain = locate(db.db, locator.query(), config);
  config.rival_rms_ratio = 1.5;
  const Run weighed = locate(db.db, locator.query(), config);
  // Its RMS weighed only with enough control points on both sides (the rival has 8).
  config.rival_min_control_points = weighed.result.runner_up_control_points + 1;
  const Run too_few = locate(db.db, locator.query(), config);
  MESSAGE("default: " << std::string(plain.result.reason) << ", " << plain.result.inliers
                      << " lines, runner-up " << plain.result.runner_up
                      << "; ratio 1.5: " << std::string(weighed.result.reason) << ", rival rms "
                      << weighed.result.runner_up_rms_px << " px, best rms " << weighed.result.rms_px
                      << " px");
  REQUIRE(std::string(plain.result.reason).rfind("ambiguous", 0) == 0);
  CHECK(plain.result.runner_up_rms_px == 0.0);  // not resected without the option
  REQUIRE(ok(weighed.result.status));
  CHECK(weighed.result.runner_up == plain.result.runner_up);
  CHECK(weighed.result.runner_up_rms_px > 1.5 * weighed.result.rms_px);
  CHECK(!weighed.result.runner_up_moved);
  CHECK(positionError(weighed.result.camera_T_model, row.camera_T_model) < 0.02);
  CHECK(rotationErrorRad(weighed.result.camera_T_model, row.camera_T_model) < 2.0 * 3.14159265358979 / 180.0);
  CHECK(weighed.result.runner_up_control_points >= LocalizerConfig().rival_min_control_points);
  CHECK(weighed.result.control_points >= LocalizerConfig().rival_min_control_points);
  CHECK(std::string(too_few.result.reason).rfind("ambiguous", 0) == 0);
  CHECK(plain.allocations == 0);
  CHECK(weighed.allocations == 0);
}
