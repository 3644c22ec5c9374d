// LocalizerConfig::edge_check_ratio (docs/LOCALIZATION.md section 7 "Castle-simu", session 11 edge
// check): Castle-simu's frame 18 under an exact AHRS has the castle turned 180 degrees 0.8 m away as
// its runner-up (6 lines to the best's 7: refused as ambiguous by default, and by rival_rms_ratio,
// whose fits differ by 1.1x). Every model edge at each resected pose, hidden lines removed, walked
// along the frame's Canny edges: the image shows 0.90 of the best's outline and twice the rival's
// supported length, so with a ratio of 1.5 the rival is dropped and the frame is located at the
// truth. Through the real pipeline (ViSP's image, its corner features and edges), then the localizer
// alone on that query, which must not allocate.
#include <string>

#include "castle_query.hpp"
#include "located_run.hpp"

using namespace mapfix;

namespace {

using Run = test::LocatedRun;

bool ambiguous(const Run& run) { return std::string(run.result.reason).rfind("ambiguous", 0) == 0; }

}  // namespace

TEST_CASE("edge_check_ratio: a runner-up whose model outline the image shows far less of is no rival") {
  if (!test::castleInstalled()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  std::string error;
  test::CastleFrameQuery castle;
  REQUIRE_MESSAGE(castle.load(18, true, &error), error);
  const io::LoadedLocateDb& db = castle.db;
  const io::TrajectoryRow& row = castle.row;
  const LocateQuery& query = castle.locator.query();
  REQUIRE(query.image_support != nullptr);

  LocalizerConfig config = io::FrameLocator::localizerConfig(castle.options);
  const Run plain = test::locateOnce(db.db, query, config);
  config.rival_rms_ratio = 1.5;  // session 10's test does not pass this rival
  const Run fitted = test::locateOnce(db.db, query, config);
  config.rival_rms_ratio = 0;
  config.edge_check_ratio = 1.5;
  const Run checked = test::locateOnce(db.db, query, config);
  LocateQuery blind = query;  // no image: nothing to weigh the rival by
  blind.image_support = nullptr;
  const Run unseen = test::locateOnce(db.db, blind, config);
  config.edge_check_min_share =
      checked.result.edge_support.share() + 0.01;  // the image must show more of the best
  const Run too_little = test::locateOnce(db.db, query, config);
  config.edge_check_min_share = LocalizerConfig().edge_check_min_share;
  config.rival_min_control_points = checked.result.runner_up_control_points + 1;
  const Run too_few = test::locateOnce(db.db, query, config);
  const EdgeSupportScore& best = checked.result.edge_support;
  const EdgeSupportScore& rival = checked.result.runner_up_edge_support;
  MESSAGE("default: " << std::string(plain.result.reason)
                      << "; edge check: " << std::string(checked.result.reason) << ", best " << best.share()
                      << " (" << best.hits << " of " << best.samples << "), rival " << rival.share() << " ("
                      << rival.hits << " of " << rival.samples << ")");
  REQUIRE(ambiguous(plain));
  CHECK(plain.result.edge_support.segments == 0);  // not scored without the option
  CHECK(ambiguous(fitted));
  REQUIRE(ok(checked.result.status));
  CHECK(checked.result.runner_up == plain.result.runner_up);
  CHECK(double(best.hits) >= 1.5 * double(rival.hits));
  CHECK(best.share() >= LocalizerConfig().edge_check_min_share);
  CHECK(positionError(checked.result.camera_T_model, row.camera_T_model) < 0.02);
  CHECK(rotationErrorRad(checked.result.camera_T_model, row.camera_T_model) < 2.0 * 3.14159265358979 / 180.0);
  CHECK(ambiguous(unseen));
  CHECK(unseen.result.edge_support.segments == 0);
  CHECK(ambiguous(too_little));
  CHECK(ambiguous(too_few));
  CHECK(plain.allocations == 0);
  CHECK(checked.allocations == 0);
}
