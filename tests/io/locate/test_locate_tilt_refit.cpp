// LocalizerConfig::refit_tilt_before_ranking (docs/LOCALIZATION.md section 7 "Castle-simu", session
// 12 tilt re-fit): Castle-simu's frame 29 under the AHRS draw of `mapfix-locate-eval castle
// --ahrs-seed 5` (roll +2.01, pitch -0.83, yaw -0.63 deg off) is located by default with the tower
// turned by 180 degrees, 0.73 m off: the true pose's hypothesis is the runner-up, its lines lost to
// the draw's tilt. Re-fitting both hypotheses' tilt before the count compare makes the true pose the
// best: the two tilts disagree, so the frame is refused, not guessed; with refit_tilt_counts_lines
// the re-fitted hypotheses go on and the frame is located at the truth. The localizer alone on the pipeline's query, which must not allocate.
#include <cmath>
#include <string>

#include "castle_query.hpp"
#include "located_run.hpp"

using namespace mapfix;

namespace {

constexpr double kDeg = 3.14159265358979 / 180.0;

bool right(const test::LocatedRun& run, const io::TrajectoryRow& row) {
  return test::castleRight(run.result, row.camera_T_model);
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

  MESSAGE("default: " << std::string(plain.result.reason) << ", " << plain.result.inliers << " lines vs "
                      << plain.result.runner_up << "; refit: " << std::string(refitted.result.reason)
                      << "; counted: " << std::string(counted.result.reason) << ", " << counted.result.inliers
                      << " lines vs " << counted.result.runner_up);
  // The premise: by default a confident wrong pose, the tower turned, not within the ambiguity ratio.
  REQUIRE(ok(plain.result.status));
  CHECK(positionError(plain.result.camera_T_model, row.camera_T_model) > 0.5);
  // Re-fitted, the pose near the truth outranks the twin: refused, and otherwise the default's
  // hypotheses go on (the same best and counts).
  CHECK_FALSE(ok(refitted.result.status));
  CHECK(std::string(refitted.result.reason).rfind("ambiguous", 0) == 0);
  CHECK(refitted.result.inliers == plain.result.inliers);
  CHECK(refitted.result.runner_up == plain.result.runner_up);
  // With the re-fitted hypotheses going on, the true one is located.
  CHECK(counted.result.inliers > plain.result.inliers);
  CHECK(right(counted, row));
  CHECK(plain.allocations == 0);
  CHECK(refitted.allocations == 0);
  CHECK(counted.allocations == 0);
}
