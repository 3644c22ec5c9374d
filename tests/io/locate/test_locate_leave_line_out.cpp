// LocalizerConfig::single_leave_line_out_max_turn_rad (docs/LOCALIZATION.md section 7 "Castle-simu",
// session 13): Castle-simu's frame 25 under the AHRS draw of `mapfix-locate-eval castle --ahrs-seed
// 3` (roll -1.61, pitch +0.06, yaw +0.81 deg off) is located by default 2.4 cm / 3.4 deg off: one of
// its six matched lines is off its model edge under the truth (16 px) and its corner is one of the
// few control points. Without some line the rest cannot be resected: the pose rests on one line, and
// with the option the frame is refused. A frame with redundant control points (frame 9 under the
// exact AHRS) keeps its pose, and leaving any line out turns it by little. No allocation.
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

struct Runs {
  test::LocatedRun plain, checked;
};

Runs locateBoth(const test::CastleFrameQuery& castle) {
  LocalizerConfig config = io::FrameLocator::localizerConfig(castle.options);
  Runs runs;
  runs.plain = test::locateOnce(castle.db.db, castle.locator.query(), config);
  config.single_leave_line_out_max_turn_rad = 180.0 * kDeg;  // only a line the pose rests on refuses
  runs.checked = test::locateOnce(castle.db.db, castle.locator.query(), config);
  return runs;
}

}  // namespace

TEST_CASE("single_leave_line_out_max_turn_rad: a near-wrong pose resting on one line is refused") {
  if (!test::castleInstalled()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  std::string error;
  test::CastleFrameQuery castle;
  RollPitchYaw draw;  // seed 3's frame 25 minus the exact AHRS (--noise-deg 0)
  draw.roll_rad = -1.611296 * kDeg;
  draw.pitch_rad = 0.058691 * kDeg;
  draw.yaw_rad = 0.809235 * kDeg;
  REQUIRE_MESSAGE(castle.load(25, false, &error, draw), error);
  const Runs runs = locateBoth(castle);
  MESSAGE("default: " << std::string(runs.plain.result.reason) << "; checked: "
                      << std::string(runs.checked.result.reason) << ", " << runs.checked.result.leave_line_out_lines
                      << " lines");
  // The premise: by default a confident near-wrong pose.
  REQUIRE(ok(runs.plain.result.status));
  CHECK_FALSE(right(runs.plain, castle.row));
  CHECK(positionError(runs.plain.result.camera_T_model, castle.row.camera_T_model) < 0.05);
  CHECK(runs.plain.result.leave_line_out_lines == 0);  // not asked
  CHECK_FALSE(ok(runs.checked.result.status));
  CHECK(std::string(runs.checked.result.reason) == "the pose rests on one line's corners");
  CHECK(std::isinf(runs.checked.result.leave_line_out_turn_rad));
  CHECK(runs.plain.allocations == 0);
  CHECK(runs.checked.allocations == 0);
}

TEST_CASE("single_leave_line_out_max_turn_rad: a pose every line confirms is kept as it was") {
  if (!test::castleInstalled()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  std::string error;
  test::CastleFrameQuery castle;
  REQUIRE_MESSAGE(castle.load(9, false, &error), error);
  const Runs runs = locateBoth(castle);
  REQUIRE(right(runs.plain, castle.row));
  CHECK(right(runs.checked, castle.row));
  CHECK(runs.checked.result.camera_T_model.matrix() == runs.plain.result.camera_T_model.matrix());
  CHECK(runs.checked.result.leave_line_out_lines >= 4);
  CHECK(runs.checked.result.leave_line_out_turn_rad < 0.5 * kDeg);
  CHECK(runs.checked.allocations == 0);
}
