// mapfix-track --init auto (issue 7): the localizer starts the tracker with no prior pose, and a
// tracker that reports `lost` re-localizes by itself. Castle-simu with five blank frames (a
// covered lens) in the middle; the config loses the track after a few of them (the default
// 1 m position limit would carry the prediction through), so the recovery path runs.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace mapfix {

TEST_CASE("mapfix-track --init auto: starts from the localizer and re-localizes after lost") {
  REQUIRE_MESSAGE(::access(test::exe("mapfix-track").c_str(), X_OK) == 0,
                  "build mapfix-track and mapfix-db first");
  test::TempDir dir;
  std::string out, error;
  const std::string db = dir.path + "/castle.mfxdb";
  REQUIRE(test::run(test::exe("mapfix-db") + test::castleModelArgs() + " --size 640x480 --quiet --out " + db,
                    &out) == 0);
  std::vector<io::TrajectoryRow> truth;
  REQUIRE(io::readTrajectoryCsv(test::testData("castle_simu/gt.csv"), &truth, &error));
  REQUIRE(truth.size() >= 40);
  test::writeCastleAhrs(truth, 40, dir.path + "/ahrs.csv");
  constexpr int kBlankFirst = 11, kBlankLast = 15;
  for (int i = 1; i <= 40; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/Image_%04d.pgm", i);
    if (i < kBlankFirst || i > kBlankLast) {
      std::filesystem::create_symlink(test::castleDir() + "/Images" + name, dir.path + name);
      continue;
    }
    std::ofstream blank(dir.path + name, std::ios::binary);
    blank << "P5\n640 480\n255\n" << std::string(640 * 480, char(64));
  }
  {
    std::ofstream config(dir.path + "/lose.cfg");
    config << "ekf.lost_position_std_m = 0.05\n";
  }
  const std::string csv = dir.path + "/track.csv";
  out.clear();
  const int code =
      test::run(test::exe("mapfix-track") + test::castleModelArgs() + " --frames " + dir.path +
                    "/Image_%04d.pgm --first 1 --last 40 --init auto --db " + db + " --ahrs " + dir.path +
                    "/ahrs.csv --config " + dir.path + "/lose.cfg --quiet --out " + csv,
                &out);
  INFO(out);
  REQUIRE(code == 0);
  const std::vector<test::PoseRow> rows = test::readPoseRows(csv);
  REQUIRE(rows.size() == 40);
  CHECK(rows.front().status == "tracked");  // frame 1 located: no --init-pose needed
  int last_lost = 0;
  for (const test::PoseRow& r : rows) {
    if (r.status == "lost") last_lost = r.frame;
  }
  CHECK(last_lost >= kBlankFirst);  // the blank frames lose the track ...
  CHECK(last_lost <= kBlankLast + 1);
  // ... and the localizer restarts it on the next real frame, on the true pose; the tracker then
  // settles (frames 17-19 drift by up to 5 cm after the restart, see docs/LOCALIZATION.md), and the
  // rest of the sequence is tracked on the truth.
  const auto after =
      std::find_if(rows.begin(), rows.end(), [&](const test::PoseRow& r) { return r.frame > last_lost; });
  REQUIRE(after != rows.end());
  CHECK(after->frame == kBlankLast + 1);
  CHECK(after->status == "tracked");
  REQUIRE(after->has_pose);
  CHECK(positionError(after->camera_T_model, truth[std::size_t(after->frame - 1)].camera_T_model) < 0.02);
  for (const test::PoseRow& r : rows) {
    if (r.frame < last_lost + 6) continue;
    CHECK(r.status == "tracked");
    REQUIRE(r.has_pose);
    CHECK(positionError(r.camera_T_model, truth[std::size_t(r.frame - 1)].camera_T_model) < 0.02);
  }
  CHECK(out.find("2 (re)starts") != std::string::npos);
}

}  // namespace mapfix
