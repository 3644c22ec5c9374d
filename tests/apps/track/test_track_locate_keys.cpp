// mapfix-track --config FILE with `locate.*` keys (the --init auto localizer, io::autoStartKeys()),
// --config-keys listing them, and --init auto --db TILES --near N,E[,R] (a tile set around a
// position estimate) on Castle-simu.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../locate/cli_support.hpp"
#include "alloc_counter.hpp"
#include "mapfix/io/auto_start.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/locate_scene.hpp"
#include "mapfix/io/track_inputs.hpp"
#include "mapfix/io/tracker_config_file.hpp"

namespace mapfix {
namespace {

std::string writeConfig(const test::TempDir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir.path + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// The refusal of a file with these lines (mapfix-track's loader), or "accepted".
std::string refusal(const test::TempDir& dir, const std::string& text) {
  TrackerConfig config;
  io::AutoStartOptions locate;
  std::string error;
  return io::loadTrackerConfig(writeConfig(dir, "bad.cfg", text), &config, &locate, &error) ? "accepted"
                                                                                            : error;
}

// Castle-simu's database as 0.5 m tiles in dir (mapfix-db --tile-size 0.5 plus `extra`), and the truth.
std::string castleTiles(const test::TempDir& dir, const std::string& extra,
                        std::vector<io::TrajectoryRow>* truth) {
  const std::string tiles = dir.path + "/castle";
  std::string out, error;
  REQUIRE(test::run(test::exe("mapfix-db") + test::castleModelArgs() +
                        " --size 640x480 --quiet --tile-size 0.5" + extra + " --out " + tiles,
                    &out) == 0);
  REQUIRE(io::readTrajectoryCsv(test::testData("castle_simu/gt.csv"), truth, &error));
  return tiles;
}

}  // namespace

// io::withExactMapChecks: every exact-map key not given takes its value; a key given keeps its own;
// a climb left without the test it is a step of (by the keys given) is left off, as the localizer
// refuses one alone; the switch takes 0 or 1 only.
TEST_CASE("the exact-map checks fill what the configuration left unset, and stay consistent") {
  std::string error;
  const io::AutoStartOptions plain;
  const io::AutoStartOptions all = io::withExactMapChecks(plain);
  for (const io::ExactMapCheck& check : io::exactMapChecks()) {
    CAPTURE(check.key);
    for (const io::AutoStartKey& key : io::autoStartKeys()) {
      if (std::string(key.name) == check.key) CHECK(io::autoStartOption(all, key) == check.value);
    }
  }
  io::AutoStartOptions given;
  REQUIRE(io::setAutoStartOption("min_inliers", 6, &given, &error));
  CHECK(io::withExactMapChecks(given).locate.localizer.min_inliers == 6u);
  CHECK(io::withExactMapChecks(given).locate.localizer.min_pose_edge_share == 0.5);
  io::AutoStartOptions no_tests;  // none of the tests the climb is a step of
  REQUIRE(io::setAutoStartOption("outline_rival_ratio", 0, &no_tests, &error));
  REQUIRE(io::setAutoStartOption("located_climb_max_turn_rad", 0, &no_tests, &error));
  CHECK(io::withExactMapChecks(no_tests).locate.localizer.outline_climb_step_rad == 0.0087);  // the orbits
  REQUIRE(io::setAutoStartOption("orbit_rival_ratio", 0, &no_tests, &error));
  CHECK(io::withExactMapChecks(no_tests).locate.localizer.outline_climb_step_rad == 0.0);
  io::AutoStartOptions no_climb;  // the located climb's turn and the orbits without their climb
  REQUIRE(io::setAutoStartOption("outline_climb_step_rad", 0, &no_climb, &error));
  const LocalizerConfig unclimbed = io::withExactMapChecks(no_climb).locate.localizer;
  CHECK(unclimbed.located_climb_max_turn_rad == 0.0);
  CHECK(unclimbed.orbit_rival_ratio == 0.0);
  CHECK(unclimbed.outline_rival_ratio == 1.0);
  CHECK(io::unpairedKey(unclimbed).key == nullptr);
  io::AutoStartOptions given_orbit;  // a given orbit rival without its climb stays, for init to refuse
  REQUIRE(io::setAutoStartOption("outline_climb_step_rad", 0, &given_orbit, &error));
  REQUIRE(io::setAutoStartOption("orbit_rival_ratio", 0.8, &given_orbit, &error));
  CHECK(std::string(io::unpairedKey(io::withExactMapChecks(given_orbit).locate.localizer).key) ==
        "orbit_rival_ratio");
  io::AutoStartOptions sw;
  CHECK_FALSE(io::setAutoStartOption(io::kExactMapKey, 2, &sw, &error));
  CHECK(error == "exact_map_checks: want 0 or 1");
  REQUIRE(io::setAutoStartOption(io::kExactMapKey, 1, &sw, &error));
  CHECK(sw.exact_map);
  CHECK(sw.given.count(io::kExactMapKey) == 1);
  // A misspelt key's refusal lists every key, the switch among them.
  CHECK_FALSE(io::setAutoStartOption("exact_map_check", 1, &sw, &error));
  CHECK(error.find(std::string(", ") + io::kExactMapKey + ")") != std::string::npos);
}

TEST_CASE("locate.* keys of a mapfix-track --config file set the automatic start's localizer") {
  test::TempDir dir;
  const std::string path =
      writeConfig(dir, "track.cfg",
                  "# the localizer\nlocate.min_inliers = 7\nlocate.verify_radius_m = 2.5\n"
                  "ekf.lost_position_std_m = 0.05\nlocate.time_budget_ms = 40  # ms\n"
                  "locate.covariance_map_sigma_m = 0.03\nlocate.covariance_min_rms_px = 0.1\n");
  TrackerConfig config;
  io::AutoStartOptions locate;
  std::string error;
  REQUIRE_MESSAGE(io::loadTrackerConfig(path, &config, &locate, &error), error);
  CHECK(locate.locate.localizer.min_inliers == 7);
  CHECK(locate.locate.localizer.verify_radius_m == 2.5);
  CHECK(locate.locate.localizer.time_budget_ms == 40.0);
  CHECK(locate.locate.localizer.covariance_map_sigma_m == 0.03);  // the tracker's start covariance
  CHECK(locate.locate.localizer.covariance_min_rms_px == 0.1);
  CHECK(config.ekf.lost_position_std_m == 0.05);
  const io::AutoStartOptions defaults;
  CHECK(locate.locate.localizer.ambiguity_ratio == defaults.locate.localizer.ambiguity_ratio);

  const std::string bad = dir.path + "/bad.cfg:";
  CHECK(refusal(dir, "locate.min_inliers = 2\n") ==
        bad + "1: locate.min_inliers 2: want a whole number in [3, 256]");
  CHECK(refusal(dir, "\nlocate.min_inliers = 5.5\n").find(bad + "2: locate.min_inliers 5.5: want") == 0);
  CHECK(refusal(dir, "locate.verify_radius_m = far\n") ==
        bad + "1: locate.verify_radius_m: bad value 'far', want a number");
  CHECK(refusal(dir, "locate.radius = 1\n")
            .find(bad + "1: locate.radius: not a localizer key (min_inliers, ") == 0);
  CHECK(refusal(dir, "locate.min_inliers = 5\nlocate.min_inliers = 6\n") ==
        bad + "2: 'locate.min_inliers' is given twice");
  CHECK(refusal(dir, "locate.max_rms_px = 1.5\n") == "accepted");
  // The opt-ins' ranges; a flag takes 0 or 1 only.
  const char* const kOutOfRange[][2] = {
      {"cap_adds_best_bases = 2", "cap_adds_best_bases 2: want 0 or 1"},
      {"cap_adds_best_bases = 0.5", "cap_adds_best_bases 0.5: want 0 or 1"},
      {"rival_rms_ratio = -1", "rival_rms_ratio -1: want a number in [0, 100]"},
      {"rival_min_control_points = 3", "rival_min_control_points 3: want a whole number in [4, 4096]"},
      {"max_position_std_m = -0.1", "max_position_std_m -0.1: want a number in [0, 1000]"},
      {"position_map_sigma_m = 101", "position_map_sigma_m 101: want a number in [0, 100]"},
      {"covariance_map_point_sigma_m = -1", "covariance_map_point_sigma_m -1: want a number in [0, 100]"},
      {"edge_check_ratio = -0.5", "edge_check_ratio -0.5: want a number in [0, 100]"},
      {"edge_check_min_share = 1.5", "edge_check_min_share 1.5: want a number in [0, 1]"},
      {"vote_table_dilated = 2", "vote_table_dilated 2: want 0 or 1"},
      {"min_matched_visible_share = 1.5", "min_matched_visible_share 1.5: want a number in [0, 1]"},
      {"refit_tilt_before_ranking = 2", "refit_tilt_before_ranking 2: want 0 or 1"},
      {"refit_tilt_before_ranking = 0.5", "refit_tilt_before_ranking 0.5: want 0 or 1"},
      {"refit_tilt_before_ranking = -1", "refit_tilt_before_ranking -1: want 0 or 1"},
      {"single_leave_line_out_max_turn_rad = 3.2",
       "single_leave_line_out_max_turn_rad 3.2: want a number in [0, 3.14159]"},
      {"single_leave_line_out_max_turn_rad = -0.1",
       "single_leave_line_out_max_turn_rad -0.1: want a number in [0, 3.14159]"},
      {"min_pose_edge_share = 1.1", "min_pose_edge_share 1.1: want a number in [0, 1]"},
      {"outline_rival_ratio = 101", "outline_rival_ratio 101: want a number in [0, 100]"},
      {"outline_climb_step_rad = 0.2", "outline_climb_step_rad 0.2: want a number in [0, 0.1]"},
      {"located_climb_max_turn_rad = 0.3", "located_climb_max_turn_rad 0.3: want a number in [0, 0.2]"}};
  for (const auto& line : kOutOfRange)
    CHECK(refusal(dir, std::string("locate.") + line[0] + "\n") == bad + "1: locate." + line[1]);
  // The tracker-only loader (the node's tracker_config: its localizer keys are pose.locate.*)
  // knows no locate.* key.
  CHECK_FALSE(io::loadTrackerConfig(path, &config, &error));
  CHECK(error.find("unknown key 'locate.min_inliers'") != std::string::npos);
}

TEST_CASE(
    "locate.* keys for the opt-ins: the rival check, the capped vote's best bases, the position test, the "
    "edge "
    "check, the dilated vote, the tilt re-fit, leave one line out, the outline tests and climb") {
  test::TempDir dir;
  const std::string path =
      writeConfig(dir, "opt_in.cfg",
                  "locate.rival_rms_ratio = 1.5\nlocate.rival_min_control_points = 10\n"
                  "locate.cap_adds_best_bases = 1\nlocate.max_position_std_m = 0.25\n"
                  "locate.position_map_sigma_m = 0.02\n"
                  "locate.covariance_map_point_sigma_m = 0.03\n"
                  "locate.edge_check_ratio = 1.5\nlocate.edge_check_min_share = 0.6\n"
                  "locate.vote_table_dilated = 1\nlocate.min_matched_visible_share = 0.5\n"
                  "locate.refit_tilt_before_ranking = 1\n"
                  "locate.single_leave_line_out_max_turn_rad = 0.07\n"
                  "locate.min_pose_edge_share = 0.5\nlocate.outline_rival_ratio = 1\n"
                  "locate.outline_climb_step_rad = 0.0087\n");
  TrackerConfig config;
  io::AutoStartOptions locate;
  std::string error;
  REQUIRE_MESSAGE(io::loadTrackerConfig(path, &config, &locate, &error), error);
  const LocalizerConfig& c = locate.locate.localizer;
  CHECK(c.rival_rms_ratio == 1.5);
  CHECK(c.rival_min_control_points == 10u);
  CHECK(c.cap_adds_best_bases);
  CHECK(c.max_position_std_m == 0.25);
  CHECK(c.position_map_sigma_m == 0.02);
  CHECK(c.covariance_map_point_sigma_m == 0.03);
  CHECK(c.edge_check_ratio == 1.5);
  CHECK(c.edge_check_min_share == 0.6);
  CHECK(c.vote_table_dilated);
  CHECK(c.min_matched_visible_share == 0.5);
  CHECK(c.refit_tilt_before_ranking);
  CHECK_FALSE(c.refit_tilt_counts_lines);  // the refusal test only: the key sets no other field
  CHECK(c.single_leave_line_out_max_turn_rad == 0.07);
  CHECK(c.min_pose_edge_share == 0.5);
  CHECK(c.outline_rival_ratio == 1.0);
  CHECK(c.outline_climb_step_rad == 0.0087);
  CHECK(c.outline_climb_levels == LocalizerConfig().outline_climb_levels);  // no key: the measured 2
  // A flag goes back to false with 0, and reads back as 0 / 1.
  const io::AutoStartOptions defaults;
  CHECK_FALSE(defaults.locate.localizer.cap_adds_best_bases);
  REQUIRE(io::setAutoStartOption("cap_adds_best_bases", 0, &locate, &error));
  CHECK_FALSE(locate.locate.localizer.cap_adds_best_bases);
  for (const io::AutoStartKey& key : io::autoStartKeys()) {
    if (std::string(key.name) != "cap_adds_best_bases") continue;
    CHECK(key.kind == io::AutoStartKind::kFlag);
    CHECK(io::autoStartOption(locate, key) == 0.0);
    REQUIRE(io::setAutoStartOption("cap_adds_best_bases", 1, &locate, &error));
    CHECK(io::autoStartOption(locate, key) == 1.0);
  }
}

TEST_CASE(
    "mapfix-track --config-keys lists the locate.* keys with their defaults, and reads its own list back") {
  REQUIRE_MESSAGE(::access(test::exe("mapfix-track").c_str(), X_OK) == 0, "build mapfix-track first");
  std::string out;
  REQUIRE(test::run(test::exe("mapfix-track") + " --config-keys", &out) == 0);
  const io::AutoStartOptions defaults;
  for (const io::AutoStartKey& key : io::autoStartKeys()) {
    std::ostringstream line;
    line << "\nlocate." << key.name << " = " << io::autoStartOption(defaults, key) << "  # ";
    INFO(line.str());
    CHECK(out.find(line.str()) != std::string::npos);
  }
  // The opt-ins a board may want are among them, at their (off) defaults.
  for (const char* line :
       {"\nlocate.rival_rms_ratio = 0  # ", "\nlocate.rival_min_control_points = 8  # ",
        "\nlocate.cap_adds_best_bases = 0  # ", "\nlocate.max_position_std_m = 0.5  # ",
        "\nlocate.position_map_sigma_m = 0  # ", "\nlocate.covariance_map_point_sigma_m = 0  # ",
        "\nlocate.edge_check_ratio = 0  # ", "\nlocate.edge_check_min_share = 0.5  # ",
        "\nlocate.vote_table_dilated = 0  # ", "\nlocate.min_matched_visible_share = 0  # ",
        "\nlocate.refit_tilt_before_ranking = 0  # ", "\nlocate.single_leave_line_out_max_turn_rad = 0  # ",
        "\nlocate.min_pose_edge_share = 0  # ", "\nlocate.outline_rival_ratio = 0  # ",
        "\nlocate.outline_climb_step_rad = 0  # "})
    CHECK_MESSAGE(out.find(line) != std::string::npos, line);
  CHECK(out.find("cap_adds_best_bases = 0  # with max_bases_per_query_line 1, also vote the best bases the cap "
                 "left out") != std::string::npos);
  CHECK(out.find("; 0 or 1\n") != std::string::npos);
  // The exact-map checks in a comment line (the file read back keeps them to map.sigma_m), each value.
  CHECK(out.find("\n# locate.exact_map_checks = 0 or 1: ") != std::string::npos);
  CHECK(out.find(" min_inliers 4 edge_check_ratio 1.5 min_pose_edge_share 0.5 outline_rival_ratio 1 "
                 "outline_climb_step_rad 0.0087 located_climb_max_turn_rad 0.0175 orbit_rival_ratio 0.8\n") !=
        std::string::npos);
  test::TempDir dir;
  TrackerConfig config;
  io::AutoStartOptions locate;
  locate.locate.localizer.min_inliers = 99;
  std::string error;
  CHECK_MESSAGE(io::loadTrackerConfig(writeConfig(dir, "all.cfg", out), &config, &locate, &error), error);
  CHECK(locate.locate.localizer.min_inliers == defaults.locate.localizer.min_inliers);
}

TEST_CASE(
    "mapfix-track --init auto: locate.* keys reach the localizer; --db TILES --near loads the tiles around") {
  REQUIRE_MESSAGE(::access(test::exe("mapfix-db").c_str(), X_OK) == 0,
                  "build mapfix-db and mapfix-track first");
  test::TempDir dir;
  std::string out, error;
  std::vector<io::TrajectoryRow> truth;
  const std::string tiles = castleTiles(dir, " --tile-margin 0.2", &truth);
  test::writeCastleAhrs(truth, 3, dir.path + "/ahrs.csv");
  const Eigen::Vector3d p = levelRModel(UpAxis::kPosY) * truth[0].camera_T_model.originOfInverse();
  const std::string near = " --near " + std::to_string(p.x()) + "," + std::to_string(p.y()) + ",0.5";
  const std::string track = test::exe("mapfix-track") + test::castleModelArgs() + " --frames " +
                            test::castleDir() +
                            "/Images/Image_%04d.pgm --first 1 --last 3 --init auto --db " + tiles +
                            " --ahrs " + dir.path + "/ahrs.csv --quiet --out " + dir.path + "/track.csv";
  const std::string strict = writeConfig(dir, "strict.cfg", "locate.min_inliers = 256\n");
  out.clear();
  REQUIRE(test::run(track + near, &out) == 0);
  INFO(out);
  CHECK(out.find("--init auto: ") != std::string::npos);
  CHECK(out.find("tiles of 0.5 m loaded") != std::string::npos);
  CHECK(out.find("loaded  " + tiles + "_n") != std::string::npos);
  const std::vector<test::PoseRow> rows = test::readPoseRows(dir.path + "/track.csv");
  REQUIRE(rows.size() == 3);
  // An `init` row has no pose: its identity matrix is 0.61 m from this truth (|t|), which read as a
  // start 0.61 m off (docs/LOCALIZATION.md section 7, "Session 10 (chance pose)"); stop here instead.
  REQUIRE(rows.front().status == "tracked");
  REQUIRE(rows.front().has_pose);
  CHECK(positionError(rows.front().camera_T_model, truth[0].camera_T_model) < 0.02);
  // Without --near, the first GPS fix is the estimate: the same tiles, the same first pose.
  std::ofstream(dir.path + "/gps.csv") << "frame,north_m,east_m,down_m,sigma_h_m,sigma_v_m\n1," << p.x() << ","
                                       << p.y() << "," << p.z() << ",0.05,0.05\n";
  out.clear();
  REQUIRE(test::run(track + " --gps " + dir.path + "/gps.csv", &out) == 0);
  CHECK(out.find("the first GPS fix (frame 1, ") != std::string::npos);
  CHECK(out.find("loaded  " + tiles + "_n") != std::string::npos);
  const std::vector<test::PoseRow> gps_rows = test::readPoseRows(dir.path + "/track.csv");
  REQUIRE(gps_rows.size() == 3);
  REQUIRE(gps_rows.front().status == "tracked");
  REQUIRE(gps_rows.front().has_pose);
  CHECK(positionError(gps_rows.front().camera_T_model, truth[0].camera_T_model) < 0.02);
  // 256 agreeing lines: no frame is located, nothing is tracked.
  out.clear();
  REQUIRE(test::run(track + near + " --config " + strict, &out) == 0);
  CHECK(out.find("3 frames sent to the localizer, 0 located") != std::string::npos);
  const std::vector<test::PoseRow> strict_rows = test::readPoseRows(dir.path + "/track.csv");
  REQUIRE(strict_rows.size() == 3);
  for (const test::PoseRow& r : strict_rows) {
    CHECK(r.status == "init");
    CHECK_FALSE(r.has_pose);  // its identity matrix is no pose
  }
  // The position test's key reaches the localizer: 0.1 mm refuses the frames the default 0.5 m
  // takes (Castle-simu's position std is millimetres).
  out.clear();
  REQUIRE(test::run(track + near + " --config " +
                        writeConfig(dir, "position.cfg", "locate.max_position_std_m = 0.0001\n"),
                    &out) == 0);
  CHECK(out.find("3 frames sent to the localizer, 0 located") != std::string::npos);
  // --near belongs to --init auto; a bad key is refused before any frame.
  out.clear();
  CHECK(test::run(test::exe("mapfix-track") + test::castleModelArgs() + " --frames x --init-pose y" + near +
                      " --out z",
                  &out) == 2);
  CHECK(out.find("--near is the position estimate of --init auto") != std::string::npos);
  out.clear();
  CHECK(test::run(track + " --config " + writeConfig(dir, "typo.cfg", "locate.min_inlier = 5\n"), &out) == 1);
  CHECK(out.find("typo.cfg:1: locate.min_inlier: not a localizer key") != std::string::npos);
}

TEST_CASE(
    "mapfix-track --init auto: locate.heading_window_rad lets a compass settle the castle's turned rival") {
  REQUIRE_MESSAGE(::access(test::exe("mapfix-db").c_str(), X_OK) == 0,
                  "build mapfix-db and mapfix-track first");
  test::TempDir dir;
  std::vector<io::TrajectoryRow> truth;
  const std::string tiles = castleTiles(dir, " --tile-margin 0.2", &truth);
  // The AHRS yaw is the truth's plus 40 degrees: a compass 40 degrees off.
  test::writeCastleAhrs(truth, truth.size(), dir.path + "/ahrs.csv");
  // Frame 18: the tower turned by 180 degrees fits nearly as well (docs/LOCALIZATION.md section 7,
  // "Session 10 (funnel, defaults)"), so without a heading it is refused as ambiguous.
  constexpr int kFirst = 18;
  const Pose& first_truth = truth[kFirst - 1].camera_T_model;
  const Eigen::Vector3d p = levelRModel(UpAxis::kPosY) * first_truth.originOfInverse();
  const std::string track = test::exe("mapfix-track") + test::castleModelArgs() + " --frames " +
                            test::castleDir() + "/Images/Image_%04d.pgm --first " + std::to_string(kFirst) +
                            " --last " + std::to_string(kFirst + 2) + " --init auto --db " + tiles + " --near " +
                            std::to_string(p.x()) + "," + std::to_string(p.y()) + ",0.5 --ahrs " + dir.path +
                            "/ahrs.csv --quiet --out " + dir.path + "/track.csv";
  // The key alone: without the exact-map checks (on by default on an exact map, and they settle
  // this frame by the image's edges; test_track_edge_check.cpp).
  const std::string plain = writeConfig(dir, "plain.cfg", "locate.exact_map_checks = 0\n");
  std::string out;
  REQUIRE(test::run(track + " --config " + plain, &out) == 0);
  INFO(out);
  std::vector<test::PoseRow> rows = test::readPoseRows(dir.path + "/track.csv");
  REQUIRE(rows.size() == 3);
  CHECK(rows.front().status != "tracked");
  // A 60-degree window holds the compass's 40-degree error and leaves the turned tower out.
  const std::string window =
      writeConfig(dir, "window.cfg", "locate.exact_map_checks = 0\nlocate.heading_window_rad = 1.05\n");
  out.clear();
  REQUIRE(test::run(track + " --config " + window, &out) == 0);
  rows = test::readPoseRows(dir.path + "/track.csv");
  REQUIRE(rows.size() == 3);
  REQUIRE(rows.front().status == "tracked");
  REQUIRE(rows.front().has_pose);
  CHECK(positionError(rows.front().camera_T_model, first_truth) < 0.02);
  CHECK(rotationErrorRad(rows.front().camera_T_model, first_truth) < 2 * 0.0174533);
}

}  // namespace mapfix

namespace mapfix {
namespace {

// io::AutoStart::moveTo with these options (the defaults, or the dilated vote table, which the
// spare buffer must hold too and the rebind must build without the heap). The localizer's memory
// sized for the tiles.
std::size_t checkMoveTo(const io::AutoStartOptions& options) {
  REQUIRE_MESSAGE(::access(test::exe("mapfix-db").c_str(), X_OK) == 0, "build mapfix-db first");
  test::TempDir dir;
  std::string error;
  std::vector<io::TrajectoryRow> truth;
  const std::string tiles = castleTiles(dir, "", &truth);
  const Pose& truth1 = truth[0].camera_T_model;
  const Eigen::Vector3d p = levelRModel(UpAxis::kPosY) * truth1.originOfInverse();
  // The tile farthest from frame 1's camera.
  Eigen::Vector2d far = Eigen::Vector2d::Zero();
  for (const auto& entry : std::filesystem::directory_iterator(dir.path)) {
    int n = 0, e = 0;
    if (std::sscanf(entry.path().filename().c_str(), "castle_n%d_e%d.mfxdb", &n, &e) != 2) continue;
    const Eigen::Vector2d centre((n + 0.5) * 0.5, (e + 0.5) * 0.5);
    if ((centre - p.head<2>()).norm() > (far - p.head<2>()).norm()) far = centre;
  }
  REQUIRE((far - p.head<2>()).norm() > 0.5);
  io::LocateDbSource source;
  source.path = tiles;
  source.near_set = true;
  source.north_m = far.x();
  source.east_m = far.y();
  source.radius_m = 0.2;  // around a tile centre: that tile alone
  Intrinsics k;
  REQUIRE(io::parseIntrinsics("700,700,320,240", &k, &error));
  k.width = 640;
  k.height = 480;
  io::GreyImage image;
  REQUIRE(io::readGrey(test::castleDir() + "/Images/Image_0001.pgm", &image, &error));
  const RollPitchYaw ahrs = ahrsFromCameraRModel(truth1.rotation, UpAxis::kPosY);
  io::AutoStart start;
  REQUIRE_MESSAGE(start.init(source, k, options, &error), error);
  REQUIRE(!start.tiles().loaded.empty());
  const std::vector<std::string> far_tiles = start.tiles().loaded;
  CHECK(far_tiles.size() == 1);
  const std::string near_tile =
      io::locateTilePath(tiles, std::int32_t(std::floor(p.x() / 0.5)), std::int32_t(std::floor(p.y() / 0.5)));
  CHECK(std::find(far_tiles.begin(), far_tiles.end(), near_tile) == far_tiles.end());
  Pose pose;
  Matrix6d cov;
  // Lost near frame 1: the tiles around it come in (no heap allocation: the buffers were sized at
  // init), and frame 1 is located with them.
  bool reloaded = false, moved = false;
  std::size_t move_allocations = 1;
  {
    test::AllocationScope scope;
    moved = start.moveTo(p.x(), p.y(), &reloaded, &error);
    move_allocations = scope.count();
  }
  REQUIRE_MESSAGE(moved, error);
  CHECK(reloaded);
  CHECK(move_allocations == 0);
  CHECK(start.tiles().loaded != far_tiles);
  CHECK(std::find(start.tiles().loaded.begin(), start.tiles().loaded.end(), near_tile) !=
        start.tiles().loaded.end());
  std::size_t allocations = 1;
  bool located = false;
  {
    test::AllocationScope scope;
    located = start.locate(image.view(), ahrs, &pose, &cov, &error);
    allocations = scope.count();
  }
  CHECK(allocations == 0);
  REQUIRE_MESSAGE(located, std::string(start.lastReason()));
  CHECK(positionError(pose, truth1) < 0.02);
  // A millimetre away the same tiles are around: nothing is reloaded; off the map the loaded tiles
  // stay in use.
  REQUIRE(start.moveTo(p.x() + 1e-3, p.y(), &reloaded, &error));
  CHECK_FALSE(reloaded);
  CHECK_FALSE(start.moveTo(1000.0, 1000.0, &reloaded, &error));
  CHECK(error.find("no tile within the radius") != std::string::npos);
  CHECK_FALSE(reloaded);
  CHECK(start.locate(image.view(), ahrs, &pose, &cov, &error));
  CHECK(positionError(pose, truth1) < 0.02);
  return start.tileReloader() != nullptr ? start.tileReloader()->localizerBytes() : 0;
}

}  // namespace

TEST_CASE(
    "io::AutoStart::moveTo: a lost tracker's position brings the tiles around it, only when they change") {
  const std::size_t plain = checkMoveTo(io::AutoStartOptions());
  // vote_table_dilated: the same, its larger table sized for the spare set and rebuilt in place.
  io::AutoStartOptions dilated;
  std::string error;
  REQUIRE(io::setAutoStartOption("vote_table_dilated", 1, &dilated, &error));
  const std::size_t with_dilated = checkMoveTo(dilated);
  MESSAGE("localizer memory for the tiles: " << plain << " bytes, " << with_dilated << " dilated");
  CHECK(with_dilated > plain);
}

}  // namespace mapfix
