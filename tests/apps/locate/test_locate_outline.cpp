// mapfix-locate --min-outline S and --outline-rival R (LocalizerConfig::min_pose_edge_share,
// outline_rival_ratio; docs/LOCALIZATION.md section 5; section 7 "Castle-simu", session 14): under
// the AHRS log of an unseen draw (tests/data/castle_simu/ahrs_seed3.csv) the default locates
// Castle-simu's frame 25 2.4 cm / 3.4 deg off; the image's edges show 0.395 of its outline, and
// --min-outline 0.5 refuses it. With both options every other row of frames 1-40 stays as it was
// (times aside). Both need the database's model; without it they are refused by name.
// --outline-climb DEG (outline_climb_step_rad, session 15) climbs the rival test's poses first: under
// draw 61 (tests/data/castle_simu/ahrs_seed61.csv) it refuses frame 20, the tower turned by 90 deg,
// which the two alone keep; it needs --outline-rival (or --max-climb-turn). --max-climb-turn DEG
// (located_climb_max_turn_rad, session 17) refuses a located pose whose climb turns it past DEG:
// under draw 160 (ahrs_seed160.csv) frame 29, resected 2.1 deg off. --orbit-rival R
// (orbit_rival_ratio, session 20) refuses a located pose whose orbit about its matched lines, climbed,
// shows R x its hits: under draw 5 (ahrs_seed5.csv) frame 29, the tower turned by 180 deg, which the
// defaults locate 0.73 m off.
#include <string>

#include "one_row_refused.hpp"

namespace mapfix {

TEST_CASE(
    "mapfix-locate --min-outline 0.5 --outline-rival 1: draw 3's near-wrong frame 25 refused, the rest "
    "kept") {
  test::OneRowRefused c;
  c.ahrs = "castle_simu/ahrs_seed3.csv";
  c.flag = test::castleModelArgs() + " --min-outline 0.5 --outline-rival 1";
  c.frame = 25;
  c.reason = "the image shows too little of the pose's outline";
  c.min_located = 18;  // 21 measured
  test::checkOneRowRefused(c);
}

TEST_CASE("mapfix-locate --outline-climb 0.5: draw 61's turned tower at frame 20 refused, the rest kept") {
  test::OneRowRefused c;
  c.ahrs = "castle_simu/ahrs_seed61.csv";
  c.base = " " + test::castleModelArgs() + " --min-outline 0.5 --outline-rival 1";
  c.flag = "--outline-climb 0.5";
  c.frame = 20;
  c.reason = "ambiguous: another pose fits nearly as well";
  c.min_located = 12;  // 15 measured
  test::checkOneRowRefused(c);
}

TEST_CASE("mapfix-locate --max-climb-turn 1: draw 160's frame 29, 2.1 deg off, refused, the rest kept") {
  test::OneRowRefused c;
  c.ahrs = "castle_simu/ahrs_seed160.csv";
  c.base = " " + test::castleModelArgs() + " --min-outline 0.5 --outline-rival 1 --outline-climb 0.5";
  c.flag = "--max-climb-turn 1";
  c.frame = 29;
  c.reason = "the image's edges turn the pose away";
  c.min_located = 12;  // 16 measured
  test::checkOneRowRefused(c);
}

TEST_CASE(
    "mapfix-locate --orbit-rival 0.8: draw 5's tower turned by 180 deg at frame 29 refused, the rest kept") {
  test::OneRowRefused c;
  c.ahrs = "castle_simu/ahrs_seed5.csv";
  c.base = " " + test::castleModelArgs();
  c.flag = "--outline-climb 0.5 --orbit-rival 0.8";
  c.frame = 29;
  c.reason = "ambiguous: the pose turned about the scene shows as much";
  c.min_located = 10;  // 12 measured
  test::checkOneRowRefused(c);
}

// Session 21: on the on-axes views the checks set locates draw 5's frame 33 with the tower turned by
// 89 deg, 0.52 m off, on three of its four corners; the orbits about their mean fall short, the
// orbits about the centre of the turn that lands them on the model's corners refuse it.
TEST_CASE(
    "mapfix-locate --orbit-rival 0.8, on-axes views: draw 5's tower turned by 89 deg at frame 33 refused, "
    "the "
    "rest kept") {
  test::OneRowRefused c;
  c.ahrs = "castle_simu/ahrs_seed5.csv";
  c.db = " --facade-bins on-axes";
  c.base = " " + test::castleModelArgs() +
           " --min-lines 4 --edge-check 1.5 --min-outline 0.5 --outline-rival 1 --outline-climb 0.5"
           " --max-climb-turn 1";
  c.flag = "--orbit-rival 0.8";
  c.frame = 33;
  c.reason = "ambiguous: the pose turned about the scene shows as much";
  c.min_located = 16;  // 19 measured
  test::checkOneRowRefused(c);
}

// With every outline test and the climb test, 4 agreeing lines instead of 5 (session 17, docs/LOCALIZATION.md
// section 7 "Session 17 (four lines with the outline tests)"): under draw 160's AHRS log 26 -> 29 of
// frames 1-40 located, every one within 2 cm / 2 deg.
TEST_CASE("mapfix-locate with the outline tests and the climb test: four agreeing lines, every pose right") {
  REQUIRE_MESSAGE(::access(test::exe("mapfix-db").c_str(), X_OK) == 0,
                  "build mapfix-db and mapfix-locate first");
  test::TempDir dir;
  std::string out;
  test::CastleTower tower;
  REQUIRE_MESSAGE(test::castleTower(dir.path, &tower, &out), out);
  const std::string locate = tower.locate + " --first 1 --last 40 --ahrs " +
                             test::testData("castle_simu/ahrs_seed160.csv") + " " + test::castleModelArgs() +
                             " --edge-check 1.5 --min-outline 0.5 --outline-rival 1 --outline-climb 0.5"
                             " --max-climb-turn 1";
  int located[2] = {0, 0};
  for (const int lines : {5, 4}) {
    out.clear();
    REQUIRE_MESSAGE(test::run(locate + " --min-lines " + std::to_string(lines), &out) == 0, out);
    const std::vector<test::PoseRow> rows = test::readPoseRows(tower.csv);
    REQUIRE(rows.size() == 40);
    for (const test::PoseRow& row : rows) {
      if (row.status != "located") continue;
      REQUIRE(row.has_pose);
      const Pose& truth = tower.truth[std::size_t(row.frame - 1)].camera_T_model;
      INFO("--min-lines " << lines << ", frame " << row.frame);
      CHECK(positionError(row.camera_T_model, truth) < 0.02);
      CHECK(rotationErrorRad(row.camera_T_model, truth) * 180.0 / 3.14159265358979 < 2.0);
      ++located[lines - 4];
    }
  }
  CHECK(located[1] >= 24);         // 5 lines: 26 measured
  CHECK(located[0] > located[1]);  // 4 lines: 29
}

TEST_CASE("mapfix-locate --min-outline and --outline-rival need the model and a number in range") {
  const std::string locate = test::exe("mapfix-locate") +
                             " --db none.mfxdb --intrinsics 700,700,320,240 --frames f%04d.pgm --ahrs a.csv"
                             " --out none.csv";
  const char* const kRefused[][2] = {
      {" --min-outline 0.5", "--min-outline needs --model FILE"},
      {" --outline-rival 1", "--outline-rival needs --model FILE"},
      {" --min-outline 1.5", "--min-outline wants a number in [0, 1], not '1.5'"},
      {" --outline-rival -1", "--outline-rival wants a number in [0, 100], not '-1'"},
      {" --outline-climb 0.5", "--outline-climb needs --outline-rival R or --max-climb-turn DEG"},
      {" --max-climb-turn 1", "--max-climb-turn needs --outline-climb DEG"},
      {" --outline-climb 0.5 --max-climb-turn 1", "--max-climb-turn needs --model FILE"},
      {" --outline-climb 0.5 --max-climb-turn 11", "--max-climb-turn wants a number in [0, 10], not '11'"},
      {" --outline-rival 1 --outline-climb 6", "--outline-climb wants a number in [0, 5], not '6'"},
      {" --orbit-rival 0.8", "--orbit-rival needs --outline-climb DEG"},
      {" --outline-climb 0.5 --orbit-rival 0.8", "--orbit-rival needs --model FILE"},
      {" --outline-climb 0.5 --orbit-rival 101", "--orbit-rival wants a number in [0, 100], not '101'"}};
  for (const auto& r : kRefused) {
    std::string out;
    INFO(r[0]);
    CHECK(test::run(locate + r[0], &out) == 2);
    CHECK_MESSAGE(out.find(r[1]) != std::string::npos, out);
  }
}

}  // namespace mapfix
