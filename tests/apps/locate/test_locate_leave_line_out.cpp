// mapfix-locate --leave-line-out DEG (LocalizerConfig::single_leave_line_out_max_turn_rad,
// docs/LOCALIZATION.md section 5; section 7 "Castle-simu", session 13 leave-one-line-out): under the
// AHRS log of an unseen draw (tests/data/castle_simu/ahrs_seed3.csv) the default locates
// Castle-simu's frame 25 2.4 cm / 3.4 deg off, one of its six matched lines off its model edge under
// the truth; without that line's corners the rest cannot be resected, and with the option the frame
// is refused. Every other row of frames 1-40 stays as it was (times aside). It needs no model.
#include <string>

#include "one_row_refused.hpp"

namespace mapfix {

TEST_CASE(
    "mapfix-locate --leave-line-out 180: draw 3's near-wrong frame 25 refused, every other row as without") {
  test::OneRowRefused c;
  c.ahrs = "castle_simu/ahrs_seed3.csv";
  c.flag = "--leave-line-out 180";
  c.frame = 25;
  c.reason = "the pose rests on one line's corners";
  c.min_located = 18;  // 21 measured
  test::checkOneRowRefused(c);
}

TEST_CASE("mapfix-locate --leave-line-out wants degrees in [0, 180]") {
  const std::string locate = test::exe("mapfix-locate") + " --db none.mfxdb --out none.csv --leave-line-out ";
  for (const char* bad : {"181", "-1", "x", "4deg"}) {
    std::string out;
    INFO(bad);
    CHECK(test::run(locate + bad, &out) == 2);
    CHECK(out.find(std::string("--leave-line-out wants degrees in [0, 180] (0: off), not '") + bad + "'") !=
          std::string::npos);
  }
}

}  // namespace mapfix
