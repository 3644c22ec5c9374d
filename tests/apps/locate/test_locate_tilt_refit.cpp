// mapfix-locate --refit-tilt (LocalizerConfig::refit_tilt_before_ranking, docs/LOCALIZATION.md
// section 5; section 7 "Castle-simu", session 12 tilt re-fit): under the AHRS log of an unseen draw
// (tests/data/castle_simu/ahrs_seed5.csv) the default locates Castle-simu's frame 29 with the tower
// turned, 0.73 m off; the re-fit refusal test rejects it as ambiguous and leaves every other row of
// frames 1-40 as it was (times aside). It needs no model. The flag takes no value.
#include <unistd.h>

#include <string>
#include <vector>

#include "cli_support.hpp"

namespace mapfix {

namespace {
constexpr int kTurnedFrame = 29;  // 0.73 m, 180 deg off under draw 5 (the io.locate test's frame)
}

TEST_CASE(
    "mapfix-locate --refit-tilt: draw 5's confident wrong frame 29 refused, every other row as without") {
  REQUIRE_MESSAGE(::access(test::exe("mapfix-db").c_str(), X_OK) == 0,
                  "build mapfix-db and mapfix-locate first");
  test::TempDir dir;
  std::string out;
  test::CastleTower tower;  // the database and the truth
  REQUIRE_MESSAGE(test::castleTower(dir.path, &tower, &out), out);
  const std::string locate =
      tower.locate + " --first 1 --last 40 --ahrs " + test::testData("castle_simu/ahrs_seed5.csv");
  out.clear();
  REQUIRE_MESSAGE(test::run(locate, &out) == 0, out);
  const std::vector<std::string> plain = test::rowsWithoutTimes(tower.csv);
  const std::vector<test::PoseRow> plain_rows = test::readPoseRows(tower.csv);
  out.clear();
  REQUIRE_MESSAGE(test::run(locate + " --refit-tilt", &out) == 0, out);
  const std::vector<std::string> refit = test::rowsWithoutTimes(tower.csv);
  const std::vector<test::PoseRow> refit_rows = test::readPoseRows(tower.csv);
  REQUIRE(plain.size() == 41);  // the header and frames 1-40
  REQUIRE(refit.size() == plain.size());
  REQUIRE(refit_rows.size() == 40);

  // The premise: by default frame 29 is a confident wrong pose.
  const test::PoseRow& before = plain_rows[kTurnedFrame - 1];
  REQUIRE(before.frame == kTurnedFrame);
  REQUIRE(before.has_pose);
  const Pose& truth = tower.truth[kTurnedFrame - 1].camera_T_model;
  CHECK(positionError(before.camera_T_model, truth) > 0.5);
  // Re-fitted, refused as ambiguous.
  const test::PoseRow& after = refit_rows[kTurnedFrame - 1];
  CHECK(after.status == "rejected");
  CHECK(refit[kTurnedFrame].find(",\"ambiguous: another pose fits nearly as well\",") != std::string::npos);
  // Every other row (decision, pose, counts, stds) as without the flag.
  int located = 0;
  for (std::size_t i = 0; i < plain.size(); ++i) {
    if (i == std::size_t(kTurnedFrame)) continue;
    INFO("CSV line " << i);
    CHECK(refit[i] == plain[i]);
    located += i > 0 && plain_rows[i - 1].status == "located";
  }
  CHECK(located >= 10);  // the rows compared hold located frames (12 measured), not only refusals

  // The eval's form `--refit-tilt 1` is refused by name, not read as the next option.
  out.clear();
  CHECK(test::run(locate + " --refit-tilt 1", &out) == 2);
  CHECK(out.find("--refit-tilt is a flag: it takes no value, not '1'") != std::string::npos);
}

}  // namespace mapfix
