// The single-frame agreement test (LocalizerConfig::single_keeps_agreement, docs/LOCALIZATION.md
// section 7, "Outdoor block", "Session 11 (audit)"): a frame whose corner ends pull the resection
// off the pose its lines agreed on is refused, not located.
#include <string>

#include "block_query.hpp"
#include "mapfix/io/sim_scene.hpp"
#include "mapfix/locate/localizer.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Every corner end seen `dx_px` to the right of where the camera sees it: inside the end tolerance
// (0.03 x 500 px = 15 px), so each is still a control point, while the lines' azimuths (the
// hypothesis) stay the camera's. The resection turns the camera by about dx_px / fx to fit them.
void shiftCornerEnds(test::ModelQuery* q, double dx_px) {
  for (std::size_t i = 0; i < q->lines.size(); ++i) {
    q->lines[i].top_px.x() += dx_px;
    q->lines[i].bottom_px.x() += dx_px;
  }
}

}  // namespace

TEST_CASE("a single frame whose resection leaves its lines' pose: located by default, refused with the agreement test") {
  const test::MapDb map(test::blockMesh());
  const Pose truth = test::nearBestView(map.db.db);
  test::ModelQuery model_query(test::blockScene(), truth);
  const test::LocatedRun clean = test::locateOnce(map.db.db, model_query.query, LocalizerConfig());
  REQUIRE(ok(clean.result.status));
  CHECK(positionError(clean.result.camera_T_model, truth) < 0.05);
  LocalizerConfig tested;
  tested.single_keeps_agreement = true;
  // Corners and lines that agree: the test keeps the pose, bit for bit.
  const test::LocatedRun clean_tested = test::locateOnce(map.db.db, model_query.query, tested);
  REQUIRE(ok(clean_tested.result.status));
  CHECK(positionError(clean_tested.result.camera_T_model, clean.result.camera_T_model) < 1e-12);
  CHECK(clean_tested.allocations == 0);

  shiftCornerEnds(&model_query, 12.0);
  LocalizerConfig reported;  // the default's decisions, the kept lines reported
  reported.report_resection_move = true;
  const test::LocatedRun plain = test::locateOnce(map.db.db, model_query.query, reported);
  const test::LocatedRun refused = test::locateOnce(map.db.db, model_query.query, tested);
  MESSAGE("corners 12 px off: default " << test::summary(plain) << ", turned "
                                        << rotationErrorRad(plain.result.camera_T_model, truth) / kDeg
                                        << " deg, resection kept " << plain.result.resection_kept << " of "
                                        << plain.result.inliers << " lines; with the test " << test::summary(refused));
  REQUIRE(ok(plain.result.status));
  CHECK(rotationErrorRad(plain.result.camera_T_model, truth) > 1.0 * kDeg);
  CHECK(plain.result.resection_kept + LocalizerConfig().max_resection_loss < plain.result.inliers);
  CHECK_FALSE(ok(refused.result.status));
  CHECK(std::string(refused.result.reason) == "the resection leaves the lines' pose");
  CHECK(refused.allocations == 0);
}

TEST_CASE("report_resection_move: the kept lines reported, nothing decided; off by default, none counted") {
  const test::MapDb map(test::blockMesh());
  const Pose truth = test::nearBestView(map.db.db);
  test::ModelQuery model_query(test::blockScene(), truth);
  shiftCornerEnds(&model_query, 12.0);  // a resection that leaves the lines' pose: kept < inliers
  const test::LocatedRun plain = test::locateOnce(map.db.db, model_query.query, LocalizerConfig());
  LocalizerConfig reported;
  reported.report_resection_move = true;
  const test::LocatedRun counted = test::locateOnce(map.db.db, model_query.query, reported);
  REQUIRE(ok(plain.result.status));
  REQUIRE(ok(counted.result.status));
  CHECK(plain.result.resection_kept == 0);
  CHECK(plain.result.resection_kept_wide == 0);
  CHECK(counted.result.resection_kept_wide > 0);
  CHECK(counted.result.resection_kept <= counted.result.resection_kept_wide);
  // The move itself is reported either way (it costs nothing), the same.
  CHECK(plain.result.resection_shift_m == counted.result.resection_shift_m);
  CHECK(plain.result.resection_turn_rad == counted.result.resection_turn_rad);
  CHECK(plain.result.camera_T_model.rotation == counted.result.camera_T_model.rotation);
  CHECK(plain.result.camera_T_model.translation == counted.result.camera_T_model.translation);
  CHECK(plain.result.inliers == counted.result.inliers);
  CHECK(counted.allocations == 0);
}
