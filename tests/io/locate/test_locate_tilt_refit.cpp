// LocalizerConfig::refit_tilt_before_ranking (docs/LOCALIZATION.md section 7 "Castle-simu", session
// 12 tilt re-fit): Castle-simu's frame 29 under the AHRS draw of `mapfix-locate-eval castle
// --ahrs-seed 5` (roll +2.01, pitch -0.83, yaw -0.63 deg off) is located by default with the tower
// turned by 180 degrees, 0.73 m off: the true pose's hypothesis is the runner-up, its lines lost to
// the draw's tilt. Re-fitting both hypotheses' tilt before the count compare makes the true pose the
// best; the line floors still weigh its count under the AHRS tilt, so the frame is refused, not
// guessed; with refit_tilt_counts_lines the re-fitted count passes and the frame is located at the
// truth. The localizer alone on the pipeline's query, which must not allocate.
#include <cmath>
#include <string>

#include "castle_query.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "located_run.hpp"

using namespace mapfix;

namespace {

constexpr double kDeg = 3.14159265358979 / 180.0;

bool right(const test::LocatedRun& run, const io::TrajectoryRow& row) {
  return ok(run.result.status) && positionError(run.result.camera_T_model, row.camera_T_model) < 0.02 &&
         rotationErrorRad(run.result.camera_T_model, row.camera_T_model) < 2.0 * kDeg;
}

}  // namespace

TEST_CASE("refit_tilt_before_ranking: the true pose tilted out of its lines by the AHRS is no longer outranked") {
  if (!test::castleInstalled()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  std::string error;
  test::CastleFrameQuery castle;
  RollPitchYaw draw;  // seed 5's frame 29 minus the exact AHRS (--noise-deg 0)
  draw.roll_rad = 2.005523 * kDeg;
  draw.pitch_rad = -0.825887 * kDeg;
  draw.yaw_rad = -0.630122 * kDeg;
  REQUIRE_MESSAGE(castle.load(29, false, &error, draw), error);
  const io::TrajectoryRow& row = castle.row;
  const LocateQuery& query = castle.locator.query();

  LocalizerConfig config = io::FrameLocator::localizerConfig(castle.options);
  const test::LocatedRun plain = test::locateOnce(castle.db.db, query, config);
  config.refit_tilt_before_ranking = true;
  const test::LocatedRun refitted = test::locateOnce(castle.db.db, query, config);
  config.refit_tilt_counts_lines = true;
  const test::LocatedRun counted = test::locateOnce(castle.db.db, query, config);

  const Eigen::Vector3d truth_centre = row.camera_T_model.inverse().translation;
  const Eigen::Matrix3d level_R_model = levelRModel(UpAxis::kPosY);
  const auto fromTruth = [&](const LevelPose& pose) {
    return (pose.centreModel(level_R_model) - truth_centre).norm();
  };
  MESSAGE("default: " << std::string(plain.result.reason) << " " << plain.result.inliers << " vs "
                      << plain.result.runner_up << ", " << fromTruth(plain.result.level_pose)
                      << " m; refit: " << std::string(refitted.result.reason) << " " << refitted.result.inliers
                      << " vs " << refitted.result.runner_up << ", best hypothesis "
                      << fromTruth(refitted.result.level_pose) << " m; counted: " << std::string(counted.result.reason));
  // The premise: by default a confident wrong pose, the tower turned.
  REQUIRE(ok(plain.result.status));
  CHECK(positionError(plain.result.camera_T_model, row.camera_T_model) > 0.5);
  // Re-fitted, the hypothesis near the truth leads and nothing wrong is handed out.
  CHECK_FALSE(ok(refitted.result.status));
  CHECK(std::string(refitted.result.reason) == "too few consistent lines");
  CHECK(refitted.result.inliers > refitted.result.runner_up);
  CHECK(fromTruth(refitted.result.level_pose) < 0.05);
  // The fitted tilt is the draw's error (2.17 deg of roll and pitch), not any turn that gains lines.
  CHECK(std::abs(refitted.result.level_pose.tilt_rad.norm() - std::hypot(draw.roll_rad, draw.pitch_rad)) <
        0.5 * kDeg);
  CHECK(refitted.result.level_pose.tilt_rad.norm() <= 3.0 * LocalizerConfig().refit_tilt_sigma_rad + 1e-12);
  CHECK(right(counted, row));
  CHECK(plain.allocations == 0);
  CHECK(refitted.allocations == 0);
  CHECK(counted.allocations == 0);
}
