// The consistency tolerance that follows the map's accuracy (LocalizerConfig::map_sigma_m) on the
// four-building block of test_locate_db.cpp, with the database built from a map off as a survey's
// is (io::perturbMesh: each building shifted and turned, each wall plane off by its own offset) and
// the query's lines from the true buildings.
#include <cmath>
#include <string>
#include <vector>

#include "block_query.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/sim_scene.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix/locate/localizer.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

using test::MapDb;
using Run = test::LocatedRun;
using test::summary;

Run locate(const LocateDb& db, const LocateQuery& query, const LocalizerConfig& config) {
  return test::locateOnce(db, query, config);
}

Run locate(const LocateDb& db, const LocateQuery& query, double map_sigma_m) {
  LocalizerConfig config;
  config.map_sigma_m = map_sigma_m;
  return locate(db, query, config);
}

}  // namespace

// The pose absorbs most of what a building's shift does to its lines, so the fixed tolerance already
// locates this frame; the wider tolerance counts a line or two more for the right pose but more for the
// wrong ones (the runner-up), and the frame is refused, not guessed (docs/LOCALIZATION.md section 7,
// "Outdoor block", session 7: the same on the eval's block, and confident wrong poses on Castle-simu).
TEST_CASE("a map off by decimetres: the map-accuracy tolerance widens the count, the ambiguity rule still refuses") {
  const double block_sigma_m = 0.2, plane_sigma_m = 0.05;
  const MapDb map(io::perturbMesh(test::blockMesh(), block_sigma_m, plane_sigma_m, 11));
  const Pose truth = test::nearBestView(map.db.db);
  const test::ModelQuery model_query(test::blockScene(), truth);
  const Run fixed = locate(map.db.db, model_query.query, 0.0);
  const Run followed = locate(map.db.db, model_query.query, block_sigma_m);
  // 1 mm over ~30 m is far under the fixed 0.004: the base tolerance is the floor, nothing changes.
  const Run floor = locate(map.db.db, model_query.query, 0.001);
  MESSAGE("fixed tolerance: " << summary(fixed) << "; map accuracy 0.2 m: " << summary(followed));
  MESSAGE("fixed tolerance's pose: " << positionError(fixed.result.camera_T_model, truth) << " m, "
                                     << rotationErrorRad(fixed.result.camera_T_model, truth) * 180 / 3.14159265 << " deg");
  // Located at the right place; its pose carries the map's error (measured 0.61 m at ~30 m: the
  // building's 0.2 m shift and small turn are in the control points), which no tolerance removes.
  REQUIRE(ok(fixed.result.status));
  CHECK(followed.result.inliers >= fixed.result.inliers);
  CHECK(followed.result.runner_up > fixed.result.runner_up);
  CHECK(std::string(followed.result.reason).rfind("ambiguous", 0) == 0);
  // The rival it was refused for is reported (LocateResult::runner_up_pose / _view): a pose distinct
  // from the best's, of a view of this database, near the block (the query is ~30 m from it).
  const Eigen::Matrix3d level_R_model = levelRModel(UpAxis::kPosZ);
  const Eigen::Vector3d best_centre = followed.result.level_pose.centreModel(level_R_model);
  const LevelPose& rival = followed.result.runner_up_pose;
  const Eigen::Vector3d rival_centre = rival.centreModel(level_R_model);
  const double two_pi = 2 * 3.14159265358979323846;
  const double yaw_gap = std::abs(std::remainder(rival.yaw_rad - followed.result.level_pose.yaw_rad, two_pi));
  CHECK(((rival_centre - best_centre).norm() > LocalizerConfig().distinct_position_m ||
         yaw_gap > LocalizerConfig().distinct_yaw_rad));
  CHECK(rival.t.norm() > 0);
  CHECK(followed.result.runner_up_view < map.db.db.views.size());
  CHECK((rival_centre - truth.rotation.transpose() * -truth.translation).norm() < 100.0);
  // Weighing the rival by its own resection (rival_rms_ratio, session 10) does not pass it: the
  // twin facade's corners fit as well as the best's.
  LocalizerConfig weighed;
  weighed.map_sigma_m = block_sigma_m;
  weighed.rival_rms_ratio = 1.5;
  const Run rival_fit = locate(map.db.db, model_query.query, weighed);
  MESSAGE("rival_rms_ratio 1.5: " << summary(rival_fit) << ", rival rms " << rival_fit.result.runner_up_rms_px
                                  << " px, best rms " << rival_fit.result.rms_px << " px");
  CHECK(std::string(rival_fit.result.reason).rfind("ambiguous", 0) == 0);
  CHECK(rival_fit.allocations == 0);
  CHECK(floor.result.inliers == fixed.result.inliers);
  CHECK(floor.result.runner_up == fixed.result.runner_up);
  CHECK(positionError(floor.result.camera_T_model, fixed.result.camera_T_model) < 1e-9);
  CHECK(fixed.allocations == 0);
  CHECK(followed.allocations == 0);
}

// The position-uncertainty test (LocalizerConfig::max_position_std_m, docs/LOCALIZATION.md section
// 1): the same frame is located by default, its corners fitted to the pixel, but 0.61 m off the
// truth (outside the 0.5 m): the map's error is in its control points. Told that the map
// is accurate to 0.2 m, the test finds that its corners cannot fix the position to 0.5 m at two
// standard deviations (max_position_std_m 0.25, what the block eval uses) and refuses the frame;
// told nothing (0 m), its corners fix it and the frame is located as before.
TEST_CASE("a map off by decimetres: the position test refuses the pose its control points cannot fix") {
  const double block_sigma_m = 0.2, plane_sigma_m = 0.05;
  const MapDb map(io::perturbMesh(test::blockMesh(), block_sigma_m, plane_sigma_m, 11));
  const Pose truth = test::nearBestView(map.db.db);
  const test::ModelQuery model_query(test::blockScene(), truth);
  const Run plain = locate(map.db.db, model_query.query, LocalizerConfig());
  REQUIRE(ok(plain.result.status));
  CHECK(positionError(plain.result.camera_T_model, truth) > 0.5);
  LocalizerConfig tested;
  tested.max_position_std_m = 0.25;
  const Run pixels_only = locate(map.db.db, model_query.query, tested);
  tested.position_map_sigma_m = block_sigma_m;
  const Run with_map = locate(map.db.db, model_query.query, tested);
  MESSAGE("position std: pixels only " << pixels_only.result.position_std_m << " m, with the 0.2 m map "
                                       << with_map.result.position_std_m << " m; "
                                       << std::string(with_map.result.reason));
  CHECK(ok(pixels_only.result.status));
  CHECK(positionError(pixels_only.result.camera_T_model, plain.result.camera_T_model) < 1e-9);
  CHECK(pixels_only.result.position_std_m < 0.25);
  CHECK_FALSE(ok(with_map.result.status));
  CHECK(with_map.result.position_std_m > 0.25);
  CHECK(std::string(with_map.result.reason) == "the position is not fixed by its control points");
  CHECK(with_map.allocations == 0);
}

// One basis per query line (LocalizerConfig::max_bases_per_query_line = 1) on the frame above with
// the 0.2 m tolerance: the capped vote never tries the rival's hypothesis (9 of 15 lines, its
// centre 1.25 m from the truth's), so the ambiguity rule has nothing to weigh. With the bases the cap left out voted too (cap_adds_best_bases),
// every hypothesis of the uncapped vote is tried and the frame is refused as ambiguous again
// (docs/LOCALIZATION.md section 7, "Session 10 (chance pose)").
TEST_CASE("one basis per query line loses the ambiguity rule's rival; the bases it left out bring it back") {
  const double block_sigma_m = 0.2, plane_sigma_m = 0.05;
  const MapDb map(io::perturbMesh(test::blockMesh(), block_sigma_m, plane_sigma_m, 11));
  const Pose truth = test::nearBestView(map.db.db);
  const test::ModelQuery model_query(test::blockScene(), truth);
  LocalizerConfig config;
  config.map_sigma_m = block_sigma_m;
  const Run uncapped = locate(map.db.db, model_query.query, config);
  config.max_bases_per_query_line = 1;
  const Run capped = locate(map.db.db, model_query.query, config);
  config.cap_adds_best_bases = true;
  const Run both = locate(map.db.db, model_query.query, config);
  MESSAGE("uncapped: " << summary(uncapped) << "; cap 1: " << summary(capped) << " ("
                       << positionError(capped.result.camera_T_model, truth) << " m); cap 1 + best: "
                       << summary(both));
  const Eigen::Matrix3d level_R_model = levelRModel(UpAxis::kPosZ);
  const Eigen::Vector3d centre = truth.rotation.transpose() * -truth.translation;
  MESSAGE("the uncapped rival's centre is "
          << (uncapped.result.runner_up_pose.centreModel(level_R_model) - centre).norm() << " m from the truth's");
  REQUIRE(std::string(uncapped.result.reason).rfind("ambiguous", 0) == 0);
  CHECK(capped.result.runner_up < uncapped.result.runner_up);
  // Without the rival the cap accepts the frame: the true facade's pose with the map's error in it
  // (0.66 m; the fixed tolerance's 0.61 m above), not the rival's; outside the 0.5 m.
  CHECK(ok(capped.result.status));
  CHECK(positionError(capped.result.camera_T_model, truth) < 1.0);
  CHECK(std::string(both.result.reason).rfind("ambiguous", 0) == 0);
  CHECK(both.result.runner_up >= uncapped.result.runner_up);
  CHECK(both.result.bases_voted > capped.result.bases_voted);
  CHECK(both.allocations == 0);
}
