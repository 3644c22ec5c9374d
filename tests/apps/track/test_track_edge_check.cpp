// locate.edge_check_ratio in the automatic start (io::AutoStart, mapfix-track --init auto): the
// tracker's model goes to the localizer (AutoStart::setScene), so the castle tower's frame the
// localizer refuses as ambiguous starts the tracker at its true pose; a model that is not the
// database's, or none, is refused at start-up, and without the key nothing changes.
#include <fstream>
#include <string>
#include <vector>

#include "../locate/cli_support.hpp"
#include "alloc_counter.hpp"
#include "mapfix/io/auto_start.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/track_inputs.hpp"

namespace mapfix {
namespace {

constexpr double kDeg = 57.29577951308232;
constexpr int kTower = 18;  // the tower, whose 180-degree turn explains all but one of its lines

// Castle-simu's model as mapfix-db took it (test::castleModelArgs); `placed` false leaves the cube
// at its file's origin.
io::SceneData castleScene(bool placed) {
  const std::string& c = test::castleDir();
  io::ModelFile cube{c + "/Models/cube.cao"};
  std::string error;
  Pose placement;
  REQUIRE(io::loadInitPose(test::testData("castle_simu/cube_placement.txt"), &placement, &error));
  if (placed) cube.model_T_file = placement.matrix();
  io::ModelLoadOptions load;
  load.scene.up = upVector(UpAxis::kPosY);
  io::SceneData scene;
  io::LoadError le;
  REQUIRE_MESSAGE(io::loadModel({io::ModelFile{c + "/Models/chateau.cao"}, cube}, load, &scene, &le),
                  le.toString());
  return scene;
}

std::string writeFile(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST_CASE("io::AutoStart with edge_check_ratio: the tracker's model settles the tower's turned rival") {
  REQUIRE_MESSAGE(::access(test::exe("mapfix-db").c_str(), X_OK) == 0, "build mapfix-db first");
  test::TempDir dir;
  std::string out, error;
  test::CastleTower tower;  // the database, the truth
  REQUIRE_MESSAGE(test::castleTower(dir.path, &tower, &out), out);
  const std::string& db = tower.db;
  const Pose& tower_truth = tower.truth[kTower - 1].camera_T_model;
  const Intrinsics k = test::castleIntrinsics();
  io::GreyImage image;
  REQUIRE_MESSAGE(test::readCastleFrame(kTower, &image, &error), error);
  const RollPitchYaw ahrs = ahrsFromCameraRModel(tower_truth.rotation, UpAxis::kPosY);
  const io::SceneData scene = castleScene(true), misplaced = castleScene(false);
  Pose pose;
  Matrix6d cov;

  io::AutoStart plain;  // the default: refused as ambiguous, the model set or not
  plain.setScene(misplaced.view());
  REQUIRE_MESSAGE(plain.init(db, k, &error), error);
  CHECK_FALSE(plain.locate(image.view(), ahrs, &pose, &cov, &error));
  CHECK(std::string(plain.lastReason()).find("ambiguous") != std::string::npos);

  io::AutoStartOptions options;
  REQUIRE(io::setAutoStartOption("edge_check_ratio", 1.5, &options, &error));
  io::AutoStart no_model;
  CHECK_FALSE(no_model.init(db, k, options, &error));
  CHECK(error.find("edge_check_ratio needs the model") != std::string::npos);
  io::AutoStart wrong_model;
  wrong_model.setScene(misplaced.view());
  error.clear();
  CHECK_FALSE(wrong_model.init(db, k, options, &error));
  CHECK(error.find("edge_check_ratio: the model is not the one the database was built from") !=
        std::string::npos);
  // The visibility recheck asks for the model too, and is named in the message.
  io::AutoStartOptions visible;
  REQUIRE(io::setAutoStartOption("min_matched_visible_share", 0.5, &visible, &error));
  io::AutoStart visible_no_model;
  error.clear();
  CHECK_FALSE(visible_no_model.init(db, k, visible, &error));
  CHECK(error.find("min_matched_visible_share needs the model") != std::string::npos);
  // So do the outline tests (session 14), each named.
  for (const char* key : {"min_pose_edge_share", "outline_rival_ratio"}) {
    io::AutoStartOptions outline;
    REQUIRE(io::setAutoStartOption(key, 0.5, &outline, &error));
    io::AutoStart outline_no_model;
    error.clear();
    CHECK_FALSE(outline_no_model.init(db, k, outline, &error));
    CHECK_MESSAGE(error.find(std::string(key) + " needs the model") != std::string::npos, error);
  }
  // The outline climb (session 15) acts inside the outline rival test or the located pose's climb
  // test (session 17), which measures it: either alone is refused by name.
  const struct {
    const char* key;
    double value;
    const char* refusal;
  } kUnpaired[] = {
      {"outline_climb_step_rad", 0.0087, "outline_climb_step_rad needs outline_rival_ratio"},
      {"located_climb_max_turn_rad", 0.0175, "located_climb_max_turn_rad needs outline_climb_step_rad"}};
  for (const auto& u : kUnpaired) {
    io::AutoStartOptions alone;
    REQUIRE(io::setAutoStartOption(u.key, u.value, &alone, &error));
    io::AutoStart climbing;
    climbing.setScene(scene.view());
    error.clear();
    CHECK_FALSE(climbing.init(db, k, alone, &error));
    CHECK_MESSAGE(error.find(u.refusal) != std::string::npos, error);
  }

  io::AutoStart checked;
  checked.setScene(scene.view());
  REQUIRE_MESSAGE(checked.init(db, k, options, &error), error);
  bool located = false;
  std::size_t allocations = 1;
  {
    test::AllocationScope scope;
    located = checked.locate(image.view(), ahrs, &pose, &cov, &error);
    allocations = scope.count();
  }
  REQUIRE_MESSAGE(located, std::string(checked.lastReason()));
  CHECK(allocations == 0);
  CHECK(positionError(pose, tower_truth) < 0.02);
  CHECK(rotationErrorRad(pose, tower_truth) * kDeg < 2.0);
}

TEST_CASE("mapfix-track --init auto: locate.edge_check_ratio starts the tracker on the tower frame") {
  REQUIRE_MESSAGE(::access(test::exe("mapfix-db").c_str(), X_OK) == 0,
                  "build mapfix-db and mapfix-track first");
  test::TempDir dir;
  std::string out;
  test::CastleTower tower;  // the database, the truth, the AHRS file of frames 1-21
  REQUIRE_MESSAGE(test::castleTower(dir.path, &tower, &out), out);
  const std::string rest = " --frames " + test::castleDir() + "/Images/Image_%04d.pgm --first " +
                           std::to_string(kTower) + " --last " + std::to_string(kTower + 2) +
                           " --init auto --db " + tower.db + " --ahrs " + dir.path +
                           "/ahrs.csv --quiet --out " + dir.path + "/track.csv";
  const std::string track = test::exe("mapfix-track") + test::castleModelArgs() + rest;
  // The key alone: the exact-map checks, which the exact map's default turns on, are off.
  const std::string plain =
      " --config " + writeFile(dir.path + "/plain.cfg", "locate.exact_map_checks = 0\n");
  const std::string edge =
      " --config " +
      writeFile(dir.path + "/edge.cfg", "locate.exact_map_checks = 0\nlocate.edge_check_ratio = 1.5\n");
  out.clear();
  REQUIRE(test::run(track + plain, &out) == 0);
  INFO(out);
  std::vector<test::PoseRow> rows = test::readPoseRows(dir.path + "/track.csv");
  REQUIRE(rows.size() == 3);
  CHECK(rows.front().status == "init");  // refused as ambiguous: no start
  const Pose& tower_truth = tower.truth[kTower - 1].camera_T_model;
  // With the key, and with the exact-map checks (map.sigma_m 0, the default), which include it.
  for (const std::string& config : {edge, std::string()}) {
    out.clear();
    REQUIRE(test::run(track + config, &out) == 0);
    rows = test::readPoseRows(dir.path + "/track.csv");
    REQUIRE(rows.size() == 3);
    REQUIRE(rows.front().status == "tracked");
    REQUIRE(rows.front().has_pose);
    CHECK(positionError(rows.front().camera_T_model, tower_truth) < 0.02);
    CHECK(rotationErrorRad(rows.front().camera_T_model, tower_truth) * kDeg < 2.0);
  }
  // The cube without its placement: the tracker's model is not the database's; refused at start-up
  // with the key, taken as before without it; the exact-map checks, not asked for by name, are
  // left off with a note.
  const std::string& c = test::castleDir();
  const std::string unplaced = test::exe("mapfix-track") + " --model " + c + "/Models/chateau.cao --model " +
                               c + "/Models/cube.cao --up +y --intrinsics 700,700,320,240" + rest;
  out.clear();
  CHECK(test::run(unplaced + edge, &out) == 1);
  CHECK(out.find("edge_check_ratio: the model is not the one the database was built from") !=
        std::string::npos);
  out.clear();
  CHECK(test::run(unplaced + plain, &out) == 0);
  CHECK(out.find("exact-map checks") == std::string::npos);
  out.clear();
  CHECK(test::run(unplaced, &out) == 0);
  CHECK(out.find("the exact-map checks are off: the model is not the one the database was built from") !=
        std::string::npos);
}

}  // namespace mapfix
