// LocalizerConfig::report_edge_share (docs/LOCALIZATION.md section 7 "Outdoor block", session 11
// edge share): the located single frame's resected pose asked of the image (the share of its
// visible model outline on the frame's Canny edges), reported only. Castle-simu's frame 1 under an
// exact AHRS is located by default; with the report it is located at the same pose, bit for bit,
// its outline on the edges as the eval's right Castle poses (0.68-0.91); without the image or the
// option nothing is scored. Through the real pipeline, then the localizer alone on that query,
// which must not allocate.
#include <string>

#include "castle_query.hpp"
#include "located_run.hpp"

using namespace mapfix;

TEST_CASE("report_edge_share: the located pose's outline share is reported and decides nothing") {
  if (!test::castleInstalled()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  std::string error;
  test::CastleFrameQuery castle;
  REQUIRE_MESSAGE(castle.load(1, true, &error), error);
  const LocateQuery& query = castle.locator.query();
  REQUIRE(query.image_support != nullptr);

  LocalizerConfig config = io::FrameLocator::localizerConfig(castle.options);
  const test::LocatedRun plain = test::locateOnce(castle.db.db, query, config);
  config.report_edge_share = true;
  const test::LocatedRun reported = test::locateOnce(castle.db.db, query, config);
  LocateQuery blind = query;  // no image: nothing to ask
  blind.image_support = nullptr;
  const test::LocatedRun unseen = test::locateOnce(castle.db.db, blind, config);
  const EdgeSupportScore& shown = reported.result.pose_edge_support;
  MESSAGE("frame 1: " << std::string(plain.result.reason) << ", outline share " << shown.share() << " ("
                      << shown.hits << " of " << shown.samples << ", " << shown.segments << " pieces)");

  REQUIRE(ok(plain.result.status));
  CHECK(plain.result.pose_edge_support.segments == 0);  // not asked by default
  REQUIRE(ok(reported.result.status));
  CHECK(samePose(reported.result.camera_T_model, plain.result.camera_T_model));
  CHECK(reported.result.position_std_m == plain.result.position_std_m);
  CHECK(shown.segments > 0);
  CHECK(shown.hits <= shown.samples);
  CHECK(shown.share() > 0.8);  // a right pose's outline lies on the image's edges
  REQUIRE(ok(unseen.result.status));
  CHECK(unseen.result.pose_edge_support.segments == 0);
  CHECK(plain.allocations == 0);
  CHECK(reported.allocations == 0);
}
