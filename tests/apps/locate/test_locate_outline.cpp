// mapfix-locate --min-outline S and --outline-rival R (LocalizerConfig::min_pose_edge_share,
// outline_rival_ratio; docs/LOCALIZATION.md section 5; section 7 "Castle-simu", session 14): under
// the AHRS log of an unseen draw (tests/data/castle_simu/ahrs_seed3.csv) the default locates
// Castle-simu's frame 25 2.4 cm / 3.4 deg off; the image's edges show 0.395 of its outline, and
// --min-outline 0.5 refuses it. With both options every other row of frames 1-40 stays as it was
// (times aside). Both need the database's model; without it they are refused by name.
// --outline-climb DEG (outline_climb_step_rad, session 15) climbs the rival test's poses first: under
// draw 61 (tests/data/castle_simu/ahrs_seed61.csv) it refuses frame 20, the tower turned by 90 deg,
// which the two alone keep; it needs --outline-rival.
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

TEST_CASE("mapfix-locate --min-outline and --outline-rival need the model and a number in range") {
  const std::string locate = test::exe("mapfix-locate") +
                             " --db none.mfxdb --intrinsics 700,700,320,240 --frames f%04d.pgm --ahrs a.csv"
                             " --out none.csv";
  const char* const kRefused[][2] = {
      {" --min-outline 0.5", "--min-outline needs --model FILE"},
      {" --outline-rival 1", "--outline-rival needs --model FILE"},
      {" --min-outline 1.5", "--min-outline wants a number in [0, 1], not '1.5'"},
      {" --outline-rival -1", "--outline-rival wants a number in [0, 100], not '-1'"},
      {" --outline-climb 0.5", "--outline-climb needs --outline-rival R"},
      {" --outline-rival 1 --outline-climb 6", "--outline-climb wants a number in [0, 5], not '6'"}};
  for (const auto& r : kRefused) {
    std::string out;
    INFO(r[0]);
    CHECK(test::run(locate + r[0], &out) == 2);
    CHECK_MESSAGE(out.find(r[1]) != std::string::npos, out);
  }
}

}  // namespace mapfix
