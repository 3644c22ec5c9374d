// locate.refit_tilt_before_ranking in the automatic start (io::AutoStart, mapfix-track --init auto):
// under the AHRS log of an unseen draw (tests/data/castle_simu/ahrs_seed5.csv) the default start
// takes Castle-simu's frame 29 with the tower turned, 0.73 m off, and would start the tracker
// there; with the key the frame is refused as ambiguous and the tracker does not start on it. The
// key needs no model; the refusing locate does not allocate.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "../locate/cli_support.hpp"
#include "alloc_counter.hpp"
#include "mapfix/io/auto_start.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/track_inputs.hpp"

namespace mapfix {
namespace {

constexpr int kTurnedFrame = 29;

std::string seed5Ahrs() { return test::testData("castle_simu/ahrs_seed5.csv"); }

// Frame kTurnedFrame's attitude in the draw-5 log.
RollPitchYaw turnedFrameAhrs() {
  std::vector<io::AhrsSample> samples;
  std::string error;
  REQUIRE_MESSAGE(io::loadAhrsCsv(seed5Ahrs(), &samples, &error), error);
  for (const io::AhrsSample& s : samples)
    if (s.frame == kTurnedFrame) return s.rpy_rad;
  FAIL("no AHRS row of frame " << kTurnedFrame);
  return {};
}

}  // namespace

TEST_CASE(
    "io::AutoStart with refit_tilt_before_ranking: draw 5's turned-tower frame refused, not started on") {
  REQUIRE_MESSAGE(::access(test::exe("mapfix-db").c_str(), X_OK) == 0, "build mapfix-db first");
  test::TempDir dir;
  std::string out, error;
  test::CastleTower tower;  // the database, the truth
  REQUIRE_MESSAGE(test::castleTower(dir.path, &tower, &out), out);
  const Pose& truth = tower.truth[kTurnedFrame - 1].camera_T_model;
  const Intrinsics k = test::castleIntrinsics();
  io::GreyImage image;
  REQUIRE_MESSAGE(test::readCastleFrame(kTurnedFrame, &image, &error), error);
  const RollPitchYaw ahrs = turnedFrameAhrs();
  Pose pose;
  Matrix6d cov;

  io::AutoStart plain;  // the premise: a confident wrong start
  REQUIRE_MESSAGE(plain.init(tower.db, k, &error), error);
  REQUIRE_MESSAGE(plain.locate(image.view(), ahrs, &pose, &cov, &error), std::string(plain.lastReason()));
  CHECK(positionError(pose, truth) > 0.5);

  io::AutoStartOptions options;
  REQUIRE(io::setAutoStartOption("refit_tilt_before_ranking", 1, &options, &error));
  io::AutoStart refit;  // no model set: the key needs none
  REQUIRE_MESSAGE(refit.init(tower.db, k, options, &error), error);
  CHECK(refit.options().locate.localizer.refit_tilt_before_ranking);
  bool located = true;
  std::size_t allocations = 1;
  {
    test::AllocationScope scope;
    located = refit.locate(image.view(), ahrs, &pose, &cov, &error);
    allocations = scope.count();
  }
  CHECK_FALSE(located);
  CHECK(std::string(refit.lastReason()).rfind("ambiguous", 0) == 0);
  CHECK(allocations == 0);
}

TEST_CASE(
    "mapfix-track --init auto: locate.refit_tilt_before_ranking keeps the tracker off the turned tower") {
  REQUIRE_MESSAGE(::access(test::exe("mapfix-db").c_str(), X_OK) == 0,
                  "build mapfix-db and mapfix-track first");
  test::TempDir dir;
  std::string out;
  test::CastleTower tower;
  REQUIRE_MESSAGE(test::castleTower(dir.path, &tower, &out), out);
  const std::string csv = dir.path + "/track.csv";
  const std::string track = test::exe("mapfix-track") + test::castleModelArgs() + " --frames " +
                            test::castleDir() + "/Images/Image_%04d.pgm --first " +
                            std::to_string(kTurnedFrame) + " --last " + std::to_string(kTurnedFrame) +
                            " --init auto --db " + tower.db + " --ahrs " + seed5Ahrs() + " --quiet --out " +
                            csv;
  // The key alone: the exact-map checks (on by default on an exact map) are off in both runs.
  const std::string plain = dir.path + "/plain.cfg";
  std::ofstream(plain) << "locate.exact_map_checks = 0\n";
  const std::string cfg = dir.path + "/refit.cfg";
  std::ofstream(cfg) << "locate.exact_map_checks = 0\nlocate.refit_tilt_before_ranking = 1\n";
  out.clear();
  REQUIRE_MESSAGE(test::run(track + " --config " + plain, &out) == 0, out);
  std::vector<test::PoseRow> rows = test::readPoseRows(csv);
  REQUIRE(rows.size() == 1);
  REQUIRE(rows.front().status == "tracked");  // the premise: started on the turned tower
  REQUIRE(rows.front().has_pose);
  CHECK(positionError(rows.front().camera_T_model, tower.truth[kTurnedFrame - 1].camera_T_model) > 0.5);
  // The exact-map checks by themselves do not start there either.
  out.clear();
  REQUIRE_MESSAGE(test::run(track, &out) == 0, out);
  rows = test::readPoseRows(csv);
  REQUIRE(rows.size() == 1);
  CHECK(rows.front().status == "init");
  out.clear();
  REQUIRE_MESSAGE(test::run(track + " --config " + cfg, &out) == 0, out);
  rows = test::readPoseRows(csv);
  REQUIRE(rows.size() == 1);
  CHECK(rows.front().status == "init");  // refused: no start
  // A value that is not 0 or 1 is refused at start-up, by name.
  std::ofstream(cfg) << "locate.exact_map_checks = 0\nlocate.refit_tilt_before_ranking = 2\n";
  out.clear();
  CHECK(test::run(track + " --config " + cfg, &out) != 0);
  CHECK(out.find("locate.refit_tilt_before_ranking 2: want 0 or 1") != std::string::npos);
}

}  // namespace mapfix
