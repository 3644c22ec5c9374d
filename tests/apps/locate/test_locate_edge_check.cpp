// mapfix-locate --model --edge-check and --dilated-votes (docs/LOCALIZATION.md section 5): the
// castle tower frames refused as ambiguous are located with the edge check at their true pose; a
// model in another frame than the database's or with a file more or less, or the check without a
// model, is refused by name; the dilated vote table decides exactly as the plain one; --min-visible's
// floor.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace mapfix {
namespace {

using test::exe;
using test::run;
using test::rowsWithoutTimes;

constexpr double kDeg = 57.29577951308232;

}  // namespace

TEST_CASE("mapfix-locate --model --edge-check: the castle tower's refused frames located at their pose") {
  REQUIRE_MESSAGE(::access(exe("mapfix-db").c_str(), X_OK) == 0, "build mapfix-db and mapfix-locate first");
  test::TempDir dir;
  std::string out;
  test::CastleTower tower;
  REQUIRE_MESSAGE(test::castleTower(dir.path, &tower, &out), out);
  // castleModelArgs: the models, the cube's placement, --up +y (and the intrinsics again).
  const std::string model = test::castleModelArgs();

  out.clear();
  REQUIRE_MESSAGE(run(tower.locate, &out) == 0, out);
  const std::vector<test::PoseRow> refused = test::readPoseRows(tower.csv);
  REQUIRE(refused.size() == 4);
  out.clear();
  REQUIRE_MESSAGE(run(tower.locate + model + " --edge-check 1.5", &out) == 0, out);
  const std::vector<test::PoseRow> checked = test::readPoseRows(tower.csv);
  REQUIRE(checked.size() == 4);
  int gained = 0;
  for (std::size_t i = 0; i < checked.size(); ++i) {
    const test::PoseRow& row = checked[i];
    INFO("frame " << row.frame << ": " << refused[i].status << " -> " << row.status);
    CHECK(refused[i].status == "rejected");  // ambiguous without the check (the turned tower)
    CHECK(row.status == "located");
    if (!row.has_pose) continue;
    const Pose& truth = tower.truth[std::size_t(row.frame - 1)].camera_T_model;
    CHECK(positionError(row.camera_T_model, truth) < 0.02);
    CHECK(rotationErrorRad(row.camera_T_model, truth) * kDeg < 2.0);
    gained += refused[i].status == "rejected";
  }
  CHECK(gained == 4);

  // --dilated-votes: every column but the times as without, with the check and without it, over
  // frames 1-21.
  for (const std::string& check : {std::string(), model + " --edge-check 1.5"}) {
    const std::string all = tower.locate + check + " --first 1";
    out.clear();
    REQUIRE_MESSAGE(run(all, &out) == 0, out);
    const std::vector<std::string> plain = rowsWithoutTimes(tower.csv);
    out.clear();
    REQUIRE_MESSAGE(run(all + " --dilated-votes", &out) == 0, out);
    CHECK(plain.size() == 22);
    CHECK(rowsWithoutTimes(tower.csv) == plain);
  }
}

// --min-visible S: Castle's right poses see 0.66-0.83 of their matched lines' length (docs/LOCALIZATION.md
// section 7, session 12 visibility recheck): 0.5 keeps every row, a floor above what any pose sees
// refuses every located frame by its reason; without --model it is refused by name.
TEST_CASE("mapfix-locate --min-visible: the matched lines' visibility recheck at the located pose") {
  REQUIRE_MESSAGE(::access(exe("mapfix-db").c_str(), X_OK) == 0, "build mapfix-db and mapfix-locate first");
  test::TempDir dir;
  std::string out;
  test::CastleTower tower;
  REQUIRE_MESSAGE(test::castleTower(dir.path, &tower, &out), out);
  const std::string all = tower.locate + test::castleModelArgs() + " --first 1";
  REQUIRE_MESSAGE(run(all, &out) == 0, out);
  const std::vector<std::string> plain = rowsWithoutTimes(tower.csv);
  const std::vector<test::PoseRow> plain_rows = test::readPoseRows(tower.csv);
  out.clear();
  REQUIRE_MESSAGE(run(all + " --min-visible 0.5", &out) == 0, out);
  CHECK(rowsWithoutTimes(tower.csv) == plain);
  out.clear();
  REQUIRE_MESSAGE(run(all + " --min-visible 0.99", &out) == 0, out);
  const std::vector<test::PoseRow> strict = test::readPoseRows(tower.csv);
  REQUIRE(strict.size() == plain_rows.size());
  int located_before = 0;
  for (std::size_t i = 0; i < strict.size(); ++i) {
    INFO("frame " << strict[i].frame << ": " << plain_rows[i].status << " -> " << strict[i].status);
    located_before += plain_rows[i].status == "located";
    CHECK(strict[i].status == "rejected");
  }
  CHECK(located_before >= 10);
  std::ifstream csv(tower.csv);
  std::stringstream text;
  text << csv.rdbuf();
  CHECK(text.str().find("the pose hides its own matched lines") != std::string::npos);

  out.clear();
  CHECK(run(tower.locate + " --min-visible 0.5", &out) == 2);
  CHECK(out.find("--min-visible needs --model FILE") != std::string::npos);
  out.clear();
  CHECK(run(all + " --min-visible 2", &out) == 2);
  CHECK(out.find("--min-visible wants a number in [0, 1], not '2'") != std::string::npos);
}

TEST_CASE("mapfix-locate --edge-check without --model, or a model in another frame, is refused by name") {
  REQUIRE_MESSAGE(::access(exe("mapfix-db").c_str(), X_OK) == 0, "build mapfix-db and mapfix-locate first");
  test::TempDir dir;
  std::string out;
  test::CastleTower tower;
  REQUIRE_MESSAGE(test::castleTower(dir.path, &tower, &out), out);
  const std::string& c = test::castleDir();
  const std::string chateau = " --model " + c + "/Models/chateau.cao",
                    cube = " --model " + c + "/Models/cube.cao";
  const std::string place = " --place " + test::testData("castle_simu/cube_placement.txt");

  out.clear();
  CHECK(run(tower.locate + " --edge-check 1.5", &out) == 2);
  CHECK(out.find("--edge-check needs --model FILE") != std::string::npos);
  out.clear();
  CHECK(run(tower.locate + chateau + cube + place + " --edge-check 1.5 --edge-check-min-share 2", &out) == 2);
  CHECK(out.find("--edge-check-min-share wants a number in [0, 1]") != std::string::npos);
  out.clear();
  CHECK(run(tower.locate + chateau + cube + place + " --edge-check x", &out) == 2);
  CHECK(out.find("--edge-check wants a number in [0, 100], not 'x'") != std::string::npos);
  out.clear();  // the evaluation's `--edge-check 1` is ratio 1.5: a 1 here is said to be unmeasured
  CHECK(run(tower.locate + chateau + cube + place + " --edge-check 1", &out) == 0);
  CHECK(out.find("warning: --edge-check 1 is below 1.5, the ratio measured on Castle-simu") !=
        std::string::npos);
  out.clear();
  CHECK(run(tower.locate + chateau + cube + place + " --up +z --edge-check 1.5", &out) == 1);
  CHECK(out.find("--up +z: the database was built with --up +y") != std::string::npos);
  // The cube without its placement: its edges are elsewhere.
  out.clear();
  CHECK(run(tower.locate + chateau + cube + " --edge-check 1.5", &out) == 1);
  CHECK(out.find("the model is not the one the database was built from") != std::string::npos);
  CHECK(out.find(" off the model's edge ") != std::string::npos);
  // The files in the other order: other edge indices.
  out.clear();
  CHECK(run(tower.locate + cube + place + chateau + " --edge-check 1.5", &out) == 1);
  CHECK(out.find("the model is not the one the database was built from") != std::string::npos);
  // The chateau alone, in the database's frame, but without the cube's lines.
  std::filesystem::remove(tower.csv);  // written by the --edge-check 1 run
  out.clear();
  CHECK(run(tower.locate + chateau + " --edge-check 1.5", &out) == 1);
  CHECK(out.find("the model is not the one the database was built from") != std::string::npos);
  CHECK(out.find("(a file added or missing)") != std::string::npos);
  CHECK(!std::filesystem::exists(tower.csv));  // refused before any frame
  // Every file of the database's model, then a second cube where the file puts it: each database line
  // still fits its edge (edges 0-28 unchanged), but the extra outline and occluders would change every
  // pose's score.
  out.clear();
  CHECK(run(tower.locate + chateau + cube + place + cube + " --edge-check 1.5", &out) == 1);
  CHECK(out.find("the model is not the one the database was built from") != std::string::npos);
  CHECK(out.find("(a file added or missing)") != std::string::npos);
  CHECK(!std::filesystem::exists(tower.csv));
}

}  // namespace mapfix
