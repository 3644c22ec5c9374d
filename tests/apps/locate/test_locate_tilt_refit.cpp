// mapfix-locate --refit-tilt (LocalizerConfig::refit_tilt_before_ranking, docs/LOCALIZATION.md
// section 5; section 7 "Castle-simu", session 12 tilt re-fit): under the AHRS log of an unseen draw
// (tests/data/castle_simu/ahrs_seed5.csv) the default locates Castle-simu's frame 29 with the tower
// turned, 0.73 m off; the re-fit refusal test rejects it as ambiguous and leaves every other row of
// frames 1-40 as it was (times aside). It needs no model. The flag takes no value.
#include <string>

#include "one_row_refused.hpp"

namespace mapfix {

TEST_CASE(
    "mapfix-locate --refit-tilt: draw 5's confident wrong frame 29 refused, every other row as without") {
  test::OneRowRefused c;
  c.ahrs = "castle_simu/ahrs_seed5.csv";
  c.flag = "--refit-tilt";
  c.frame = 29;  // 0.73 m, 180 deg off under draw 5 (the io.locate test's frame)
  c.reason = "ambiguous: another pose fits nearly as well";
  c.min_located = 10;  // 12 measured
  test::checkOneRowRefused(c);
}

TEST_CASE("mapfix-locate --refit-tilt takes no value") {
  // The eval's form `--refit-tilt 1` is refused by name, not read as the next option (before any
  // file is read).
  std::string out;
  const std::string locate = test::exe("mapfix-locate") + " --db none.mfxdb --out none.csv";
  CHECK(test::run(locate + " --refit-tilt 1", &out) == 2);
  CHECK(out.find("--refit-tilt is a flag: it takes no value, not '1'") != std::string::npos);
}

}  // namespace mapfix
