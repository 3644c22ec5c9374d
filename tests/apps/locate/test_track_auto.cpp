// mapfix-track --init auto (issue 7): the localizer starts the tracker with no prior pose, and a
// tracker that reports `lost` re-localizes by itself. Castle-simu with five blank frames (a
// covered lens) in the middle; the config loses the track after a few of them (the default
// 1 m position limit would carry the prediction through), so the recovery path runs. The shipped
// exact-map config (docs/examples/exact_map_auto_start.cfg) refuses a wrong start that the
// defaults take, and a tracked pose on too few lines.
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
  int first_lost = 0, last_lost = 0;
  for (const test::PoseRow& r : rows) {
    if (r.status != "lost") continue;
    if (first_lost == 0) first_lost = r.frame;
    last_lost = r.frame;
  }
  CHECK(first_lost >= kBlankFirst);  // the blank frames lose the track ...
  CHECK(first_lost <= kBlankLast + 1);
  // ... and the localizer restarts it on the first real frame after the lost ones, on the true pose.
  const auto restart = std::find_if(rows.begin(), rows.end(), [&](const test::PoseRow& r) {
    return r.frame > first_lost && r.status != "lost";
  });
  REQUIRE(restart != rows.end());
  CHECK(restart->frame == kBlankLast + 1);
  CHECK(restart->status == "tracked");
  REQUIRE(restart->has_pose);
  // The localizer's P2P pose: 0.16 mm measured (session 11), asserted with a margin.
  CHECK(positionError(restart->camera_T_model, truth[std::size_t(restart->frame - 1)].camera_T_model) < 0.002);
  // From the restart on every frame is tracked on the truth, the first ones after it included: the
  // camera moves 19 mm (27 px) a frame there, and a filter that took the velocity for zero
  // predicted frame 17 at frame 16's pose, where a wrong match fitted well (tracked 15, 30 mm off,
  // then lost again). The velocity is unknown until two poses are tracked, and the frame after a
  // (re)start runs the hypothesis search as after predicted frames. Measured (session 11): frame
  // 17 1.34 mm / 0.18 deg, 18-40 0.16-0.58 mm; asserted with a margin for the hypothesis search's
  // time budget on a loaded machine.
  CHECK(last_lost == restart->frame - 1);
  for (const test::PoseRow& r : rows) {
    if (r.frame < restart->frame) continue;
    INFO("frame " << r.frame);
    CHECK(r.status == "tracked");
    REQUIRE(r.has_pose);
    const Pose& t = truth[std::size_t(r.frame - 1)].camera_T_model;
    CHECK(positionError(r.camera_T_model, t) < 0.005);
    CHECK(rotationErrorRad(r.camera_T_model, t) < 0.5 * 0.0174533);
  }
  const std::size_t at = out.find(" (re)starts");
  REQUIRE(at != std::string::npos);
  const std::size_t from = out.rfind(' ', at - 1);
  const int restarts = std::atoi(out.substr(from + 1, at - from - 1).c_str());
  CHECK(restarts >= 2);  // the start and at least one recovery
}

namespace {

// mapfix-track --init auto with the --config file CONFIG over Castle-simu's frames FIRST-LAST
// under the AHRS log AHRS (tests/data); every row read back.
std::vector<test::PoseRow> trackWithConfig(int first, int last, const std::string& ahrs,
                                           const std::string& config) {
  test::TempDir dir;
  std::string out;
  const std::string db = dir.path + "/castle.mfxdb";
  REQUIRE(test::run(test::exe("mapfix-db") + test::castleModelArgs() + " --size 640x480 --quiet --out " + db,
                    &out) == 0);
  const std::string csv = dir.path + "/track.csv";
  out.clear();
  const int code =
      test::run(test::exe("mapfix-track") + test::castleModelArgs() + " --frames " + test::castleDir() +
                    "/Images/Image_%04d.pgm --first " + std::to_string(first) + " --last " +
                    std::to_string(last) + " --init auto --db " + db + " --ahrs " + test::testData(ahrs) +
                    " --config " + config + " --quiet --out " + csv,
                &out);
  INFO(out);
  REQUIRE(code == 0);
  return test::readPoseRows(csv);
}

// The same with docs/examples/exact_map_auto_start.cfg, as its users run it.
std::vector<test::PoseRow> trackWithExampleConfig(int first, int last, const std::string& ahrs) {
  return trackWithConfig(first, last, ahrs, test::testData("../../docs/examples/exact_map_auto_start.cfg"));
}

// The rows tracked, each checked against the truth: within 5 mm and 0.5 deg.
int trackedOnTruth(const std::vector<test::PoseRow>& rows) {
  std::vector<io::TrajectoryRow> truth;
  std::string error;
  REQUIRE(io::readTrajectoryCsv(test::testData("castle_simu/gt.csv"), &truth, &error));
  int tracked = 0;
  for (const test::PoseRow& r : rows) {
    if (r.status != "tracked") continue;
    INFO("frame " << r.frame);
    REQUIRE(r.has_pose);
    REQUIRE(std::size_t(r.frame) <= truth.size());
    const Pose& t = truth[std::size_t(r.frame - 1)].camera_T_model;
    CHECK(positionError(r.camera_T_model, t) < 0.005);
    CHECK(rotationErrorRad(r.camera_T_model, t) < 0.5 * 0.0174533);
    ++tracked;
  }
  return tracked;
}

}  // namespace

// The file's locate.* keys: the start refused until the localizer's pose is right. Under draw
// 160's AHRS log the plain localizer (no such key, locate.exact_map_checks = 0) locates frame 29
// 1.4 cm / 2.14 deg off (tests/data/castle_simu/README.md) and the track starts there (without
// any of them the run's largest error is 14.6 mm; without located_climb_max_turn_rad alone frame
// 29 is tracked too).
// Measured with the file (session 18): frames 29-31 refused (init), located at 32, 8 of the 12
// frames tracked within 1.6 mm / 0.1 deg.
TEST_CASE("mapfix-track --init auto with docs/examples/exact_map_auto_start.cfg starts on a right pose") {
  REQUIRE_MESSAGE(::access(test::exe("mapfix-track").c_str(), X_OK) == 0,
                  "build mapfix-track and mapfix-db first");
  const std::vector<test::PoseRow> rows = trackWithExampleConfig(29, 40, "castle_simu/ahrs_seed160.csv");
  REQUIRE(rows.size() == 12);
  CHECK(rows.front().status == "init");  // frame 29 refused
  CHECK(trackedOnTruth(rows) >= 6);      // 8 measured
}

// Without the file's locate lines, on an exact map (map.sigma_m 0, the default), io::AutoStart's
// exact-map checks refuse frame 29 as the file does (measured: 29-31 init, 32 located, tracked
// within 1.6 mm / 0.1 deg); with locate.exact_map_checks = 0 the localizer starts on frame 29,
// 2.14 deg off, which the tracker then refines on this exact map.
TEST_CASE("mapfix-track --init auto on an exact map: the exact-map checks are the default") {
  REQUIRE_MESSAGE(::access(test::exe("mapfix-track").c_str(), X_OK) == 0,
                  "build mapfix-track and mapfix-db first");
  test::TempDir dir;
  const std::string tracker_lines =
      "accept.min_line_share = 0.5\naccept.line_share_cap = 12\n"
      "ekf.attitude_increment_window = 30\n";
  const std::string checked = dir.path + "/checked.cfg", unchecked = dir.path + "/unchecked.cfg";
  std::ofstream(checked) << tracker_lines;
  std::ofstream(unchecked) << "locate.exact_map_checks = 0\n" << tracker_lines;
  std::vector<test::PoseRow> rows = trackWithConfig(29, 40, "castle_simu/ahrs_seed160.csv", checked);
  REQUIRE(rows.size() == 12);
  CHECK(rows.front().status == "init");
  CHECK(trackedOnTruth(rows) >= 6);  // 8 measured
  rows = trackWithConfig(29, 40, "castle_simu/ahrs_seed160.csv", unchecked);
  REQUIRE(rows.size() == 12);
  CHECK(rows.front().status == "tracked");
}

// The file's accept.min_line_share: a pose on too few of the lines in view is not taken. Under draw
// 161's AHRS log the localizer starts the track right at frame 1 (1 mm / 0.1 deg), and with the
// tracker's default 5 lines frame 2 is taken 26 mm / 2.8 deg off on 6 lines, where the AHRS noise
// put its prediction, and 30 of the 31 frames tracked stay 21-34 mm / 2.1-4.0 deg off. Measured
// with the file (sessions 18 and 19: accept.min_lines = 12, then the share): 39 of 40 tracked
// within 1.9 mm / 0.21 deg.
TEST_CASE("mapfix-track --init auto with docs/examples/exact_map_auto_start.cfg stays on the truth") {
  REQUIRE_MESSAGE(::access(test::exe("mapfix-track").c_str(), X_OK) == 0,
                  "build mapfix-track and mapfix-db first");
  const std::vector<test::PoseRow> rows = trackWithExampleConfig(1, 40, "castle_simu/ahrs_seed161.csv");
  REQUIRE(rows.size() == 40);
  CHECK(rows.front().status == "tracked");  // located at frame 1
  CHECK(trackedOnTruth(rows) >= 36);        // 39 measured
}

}  // namespace mapfix
