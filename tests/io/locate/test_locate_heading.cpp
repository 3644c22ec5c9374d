// The compass window (LocalizerConfig::heading_window_rad) on a town of two identical blocks, the
// second the first turned by 180 degrees 2 km away: a frame sees the same lines from either, as a
// Castle-simu frame sees its near-square tower from two sides (docs/LOCALIZATION.md section 7
// "Castle-simu", session 10).
#include <cmath>
#include <string>
#include <vector>

#include "block_query.hpp"
#include "mapfix/locate/localizer.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

constexpr double kDeg = 3.14159265358979 / 180.0;

// The block and its copy turned by 180 degrees about a vertical axis 1 km east: each one's lines
// are under 4 px from the other's views, so the two are the same to the localizer.
io::SimMesh twinBlocks() {
  io::SimMesh town = test::blockMesh();
  io::SimMesh turned = town;
  const Eigen::Vector3d centre(1000, 0, 0);
  for (Eigen::Vector3d& v : turned.vertices) v = Eigen::Vector3d(2 * centre.x() - v.x(), 2 * centre.y() - v.y(), v.z());
  town.append(turned);
  return town;
}

using Run = test::LocatedRun;
using test::summary;

Run locate(const LocateDb& db, const LocateQuery& query, double window_rad) {
  LocalizerConfig config;
  config.heading_window_rad = window_rad;
  return test::locateOnce(db, query, config);
}

}  // namespace

TEST_CASE("a compass within its window tells a block from its turned twin; without it the frame is refused") {
  const io::SimMesh mesh = twinBlocks();
  const test::MapDb town(mesh);
  const Pose truth = test::nearBestView(town.db.db);
  test::ModelQuery model_query(test::sceneOf(mesh), truth);
  LocateQuery& query = model_query.query;
  REQUIRE(query.lines.size() >= 6);
  const double true_heading = ahrsFromCameraRModel(truth.rotation, UpAxis::kPosZ).yaw_rad;
  query.heading_known = true;
  query.heading_rad = true_heading + 10 * kDeg;  // a compass 10 degrees off

  // No window (the default): the twin explains every line the true place does.
  const Run blind = locate(town.db.db, query, 0.0);
  INFO("no window: " << summary(blind));
  CHECK_FALSE(ok(blind.result.status));
  CHECK(std::string(blind.result.reason).rfind("ambiguous", 0) == 0);

  // A 30-degree window holds the compass's error: only the true side is tried.
  const Run compass = locate(town.db.db, query, 30 * kDeg);
  INFO("30-degree window: " << summary(compass));
  REQUIRE(ok(compass.result.status));
  CHECK(positionError(compass.result.camera_T_model, truth) < 0.05);
  CHECK(rotationErrorRad(compass.result.camera_T_model, truth) < 0.0017);
  CHECK(compass.result.runner_up < compass.result.inliers);
  CHECK(compass.result.hypotheses < blind.result.hypotheses);
  CHECK(compass.allocations == 0);

  // The window is trusted: a compass 180 degrees off puts the twin in it and the true place out,
  // and the twin's pose is located, 2 km from the truth (why the option is off by default).
  query.heading_rad = true_heading + 180 * kDeg;
  const Run reversed = locate(town.db.db, query, 30 * kDeg);
  INFO("compass reversed: " << summary(reversed));
  REQUIRE(ok(reversed.result.status));
  CHECK(positionError(reversed.result.camera_T_model, truth) > 1000.0);
}
