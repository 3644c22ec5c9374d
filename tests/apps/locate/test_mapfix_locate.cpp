// End to end: mapfix-db and mapfix-locate (next to this test in <build>/bin) on Castle-simu and on
// broken inputs.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/locate_db.hpp"

namespace mapfix {

using test::exe;
using test::run;

namespace {

// The position std column (metres) of every located row of mapfix-locate's CSV.
// The CSV read with stdio and split by hand (streams inlined into the test case tripped GCC 12's
// -Wnull-dereference in <streambuf>).
std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  for (std::size_t start = 0, end = 0; end != std::string::npos; start = end + 1) {
    end = text.find(separator, start);
    parts.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
  }
  return parts;
}

std::vector<double> locatedPositionStds(const std::string& csv) {
  std::vector<double> stds;
  std::string text;
  if (std::FILE* f = std::fopen(csv.c_str(), "rb")) {
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, f)) > 0;) text.append(buffer, n);
    std::fclose(f);
  }
  for (const std::string& line : split(text, '\n')) {
    const std::vector<std::string> cells = split(line, ',');
    constexpr std::size_t kPositionStd = 23;  // frame, status, 12 pose, score, reason, 7 counts and times
    if (cells.size() > kPositionStd && cells[1] == "located") stds.push_back(std::atof(cells[kPositionStd].c_str()));
  }
  return stds;
}

// --map-sigma: the same rows located, each one's position std now holds the map's 5 cm per axis;
// a database written with mapfix-db --map-sigma 0.05 (`surveyed`) gives the same stds by itself.
void checkMapSigma(const std::string& locate, const std::string& db, const std::string& surveyed,
                   const std::string& csv) {
  std::string out;
  CHECK(run(locate + " --map-sigma -0.1", &out) == 2);
  CHECK(out.find("--map-sigma wants metres >= 0") != std::string::npos);
  REQUIRE(run(locate + " --verify-radius 1 --min-lines 5", &out) == 0);
  const std::vector<double> own = locatedPositionStds(csv);
  REQUIRE(run(locate + " --verify-radius 1 --min-lines 5 --map-sigma 0.05", &out) == 0);
  const std::vector<double> with_map = locatedPositionStds(csv);
  REQUIRE(!own.empty());
  REQUIRE(with_map.size() == own.size());
  for (std::size_t i = 0; i < own.size(); ++i) {
    CHECK(with_map[i] > std::sqrt(3.0) * 0.05);
    CHECK(with_map[i] > own[i]);
  }
  REQUIRE(run(exe("mapfix-db") + test::castleModelArgs() + " --size 640x480 --quiet --map-sigma 0.05 --out " +
                  surveyed,
              &out) == 0);
  std::string from_db = locate;
  from_db.replace(from_db.find(db), db.size(), surveyed);
  REQUIRE(run(from_db + " --verify-radius 1 --min-lines 5", &out) == 0);
  CHECK(locatedPositionStds(csv) == with_map);
}

}  // namespace

TEST_CASE("mapfix-db builds a Castle-simu database that mapfix-locate uses; broken files are refused") {
  REQUIRE_MESSAGE(::access(exe("mapfix-db").c_str(), X_OK) == 0, "build mapfix-db and mapfix-locate first");
  test::TempDir dir;
  const std::string db = dir.path + "/castle.mfxdb";
  std::string out;
  const int built =
      run(exe("mapfix-db") + test::castleModelArgs() + " --size 640x480 --quiet --out " + db, &out);
  INFO(out);
  REQUIRE(built == 0);
  io::LoadedLocateDb loaded;
  std::string error;
  REQUIRE(io::loadLocateDb(db, &loaded, &error));
  CHECK(loaded.db.views.size() > 4);
  CHECK(loaded.db.up == UpAxis::kPosY);

  // AHRS of the first three frames from the truth (exact roll and pitch, yaw off by 40 degrees).
  std::vector<io::TrajectoryRow> truth;
  REQUIRE(io::readTrajectoryCsv(test::testData("castle_simu/gt.csv"), &truth, &error));
  test::writeCastleAhrs(truth, 3, dir.path + "/ahrs.csv");
  const std::string csv = dir.path + "/located.csv";
  const std::string locate =
      exe("mapfix-locate") + " --db " + db + " --intrinsics 700,700,320,240 --frames " + test::castleDir() +
      "/Images/Image_%04d.pgm --first 1 --last 3 --ahrs " + dir.path + "/ahrs.csv --out " + csv;
  out.clear();
  REQUIRE(run(locate + " --verify-radius 1 --min-lines 5", &out) == 0);
  {
    std::ifstream in(csv);
    std::string header;
    std::getline(in, header);
    CHECK(header.rfind("frame,status,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz,score", 0) == 0);
  }
  const std::vector<test::PoseRow> rows = test::readPoseRows(csv);
  int located = 0;
  for (const test::PoseRow& row : rows) {
    if (row.status != "located") continue;
    ++located;
    REQUIRE(row.has_pose);
    CHECK(positionError(row.camera_T_model, truth[std::size_t(row.frame - 1)].camera_T_model) <
          0.02);  // never wrong
  }
  CHECK(rows.size() == 3);
  CHECK(located >= 1);
  // The query-line sources: segments where no corner feature lies run; an unknown one is refused.
  out.clear();
  CHECK(run(locate + " --verify-radius 1 --min-lines 5 --lines both --classify 0", &out) == 0);
  CHECK(test::readPoseRows(csv).size() == 3);
  out.clear();
  CHECK(run(locate + " --lines edges", &out) == 2);
  CHECK(out.find("--lines wants corners, segments or both") != std::string::npos);
  out.clear();
  CHECK(run(locate + " --map-accuracy -0.1", &out) == 2);
  CHECK(out.find("--map-accuracy wants metres >= 0") != std::string::npos);
  checkMapSigma(locate, db, dir.path + "/surveyed.mfxdb", csv);

  // A corrupted database is refused with the reason.
  std::vector<char> bytes;
  {
    std::ifstream f(db, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  bytes[bytes.size() / 2] = char(bytes[bytes.size() / 2] ^ 0x55);
  {
    std::ofstream f(db, std::ios::binary);
    f.write(bytes.data(), std::streamsize(bytes.size()));
  }
  out.clear();
  CHECK(run(locate, &out) == 1);
  CHECK(out.find("checksum mismatch") != std::string::npos);
  out.clear();
  CHECK(run(exe("mapfix-locate") + " --db " + db, &out) == 2);
  CHECK(out.find("usage") != std::string::npos);
}

TEST_CASE(
    "mapfix-db --facade-bins on-axes turns the castle's facade views onto its walls; other words refused") {
  REQUIRE_MESSAGE(::access(exe("mapfix-db").c_str(), X_OK) == 0, "build mapfix-db first");
  test::TempDir dir;
  const std::string build = exe("mapfix-db") + test::castleModelArgs() + " --size 640x480 --quiet";
  std::string out;
  CHECK(run(build + " --facade-bins centred --out " + dir.path + "/x.mfxdb", &out) == 2);
  CHECK(out.find("--facade-bins wants from-zero or on-axes") != std::string::npos);
  io::LoadedLocateDb plain, on_axes;
  std::string error;
  REQUIRE(run(build + " --out " + dir.path + "/plain.mfxdb", &out) == 0);
  REQUIRE(run(build + " --facade-bins on-axes --out " + dir.path + "/axes.mfxdb", &out) == 0);
  REQUIRE(io::loadLocateDb(dir.path + "/plain.mfxdb", &plain, &error));
  REQUIRE(io::loadLocateDb(dir.path + "/axes.mfxdb", &on_axes, &error));
  REQUIRE(!on_axes.db.views.empty());
  // The castle's walls face the model's axes (to 0.2 deg): the default views look 5 deg beside them.
  const auto heading = [](const DbView& v) {  // of the optical axis, in the level frame (the model is y-up)
    const Eigen::Vector3d axis =
        levelRModel(UpAxis::kPosY) *
        Eigen::Vector3d(v.camera_T_model[8], v.camera_T_model[9], v.camera_T_model[10]);
    return std::atan2(axis.y(), axis.x()) * 180.0 / 3.14159265358979;
  };
  CHECK(std::abs(std::remainder(heading(plain.db.views[0]), 30.0)) == doctest::Approx(5.0).epsilon(1e-3));
  // on-axes: at its walls' mean direction, which the castle's slightly turned faces put 0.17 deg off.
  CHECK(std::abs(std::remainder(heading(on_axes.db.views[0]), 30.0)) < 0.5);
}

}  // namespace mapfix

namespace mapfix {

TEST_CASE(
    "mapfix-db --tile-size --tile-margin writes tiles; mapfix-locate --db PREFIX [--near] merges them") {
  REQUIRE_MESSAGE(::access(exe("mapfix-db").c_str(), X_OK) == 0, "build mapfix-db and mapfix-locate first");
  test::TempDir dir;
  const std::string whole = dir.path + "/castle.mfxdb", tiles = dir.path + "/castle";
  std::string out;
  REQUIRE(run(exe("mapfix-db") + test::castleModelArgs() + " --size 640x480 --quiet --out " + whole, &out) ==
          0);
  out.clear();
  // Castle-simu is about a metre across: 0.5 m tiles, 0.2 m margins.
  const int built = run(exe("mapfix-db") + test::castleModelArgs() +
                            " --size 640x480 --quiet --tile-size 0.5 --tile-margin 0.2 --out " + tiles,
                        &out);
  INFO(out);
  REQUIRE(built == 0);
  std::size_t files = 0;
  for (std::size_t at = out.find("castle_n"); at != std::string::npos; at = out.find("castle_n", at + 1))
    ++files;
  CHECK(files >= 4);
  CHECK(run(exe("mapfix-db") + test::castleModelArgs() + " --tile-size 0.5 --tile-margin -1 --out " + tiles,
            &out) == 2);

  std::vector<io::TrajectoryRow> truth;
  std::string error;
  REQUIRE(io::readTrajectoryCsv(test::testData("castle_simu/gt.csv"), &truth, &error));
  test::writeCastleAhrs(truth, 3, dir.path + "/ahrs.csv");
  const std::string rest =
      " --intrinsics 700,700,320,240 --frames " + test::castleDir() +
      "/Images/Image_%04d.pgm --first 1 --last 3 --verify-radius 1 --min-lines 5 --ahrs " + dir.path +
      "/ahrs.csv --out ";
  out.clear();
  REQUIRE(run(exe("mapfix-locate") + " --db " + whole + rest + dir.path + "/whole.csv", &out) == 0);
  out.clear();
  REQUIRE(run(exe("mapfix-locate") + " --db " + tiles + rest + dir.path + "/tiles.csv", &out) == 0);
  CHECK(out.find("tiles of 0.5 m loaded") != std::string::npos);
  const std::vector<test::PoseRow> a = test::readPoseRows(dir.path + "/whole.csv"),
                                   b = test::readPoseRows(dir.path + "/tiles.csv");
  REQUIRE(a.size() == 3);
  REQUIRE(b.size() == 3);
  int located = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].status == b[i].status);  // every tile merged = the whole database
    if (b[i].status != "located") continue;
    ++located;
    REQUIRE(b[i].has_pose);
    CHECK(positionError(b[i].camera_T_model, truth[i].camera_T_model) < 0.02);
  }
  CHECK(located >= 1);
  // Around frame 1's position (level frame), 0.3 m: a few tiles; far away: none, an error.
  const Eigen::Vector3d p = levelRModel(UpAxis::kPosY) * truth[0].camera_T_model.originOfInverse();
  out.clear();
  CHECK(run(exe("mapfix-locate") + " --db " + tiles + " --near " + std::to_string(p.x()) + "," +
                std::to_string(p.y()) + " --radius 0.3" + rest + dir.path + "/near.csv",
            &out) == 0);
  CHECK(out.find("loaded  " + tiles + "_n") != std::string::npos);
  out.clear();
  CHECK(run(exe("mapfix-locate") + " --db " + tiles + " --near 1000,1000" + rest + dir.path + "/far.csv",
            &out) == 1);
  CHECK(out.find("no tile within the radius") != std::string::npos);
  out.clear();
  CHECK(run(exe("mapfix-locate") + " --db " + tiles + " --near 1,x" + rest + dir.path + "/far.csv", &out) ==
        2);
  CHECK(out.find("--near wants") != std::string::npos);
}

TEST_CASE("mapfix-locate refuses unknown words for its two-word sweep flags, naming them") {
  std::string out;
  CHECK(run(exe("mapfix-locate") + " --unfixed-frames skip", &out) == 2);
  CHECK(out.find("--unfixed-frames wants refuse or unposed") != std::string::npos);
  out.clear();
  CHECK(run(exe("mapfix-locate") + " --sweep-vp yes", &out) == 2);
  CHECK(out.find("--sweep-vp wants 0 or 1") != std::string::npos);
  out.clear();
  CHECK(run(exe("mapfix-locate") + " --sweep-resection some", &out) == 2);
  CHECK(out.find("--sweep-resection wants one or all") != std::string::npos);
  out.clear();
  CHECK(run(exe("mapfix-locate") + " --bases-per-line 2", &out) == 2);
  CHECK(out.find("--bases-per-line wants 0 (no cap, the default) or 1") != std::string::npos);
  out.clear();
  CHECK(run(exe("mapfix-locate") + " --heading-window 200", &out) == 2);
  CHECK(out.find("--heading-window wants degrees in [0, 180] (0: no compass)") != std::string::npos);
}

// Castle-simu frames 18-21 see the tower from a side whose turn by 180 degrees explains all but one
// of their lines: refused as ambiguous without a heading; the AHRS yaw (40 degrees off) as a
// compass good to 60 degrees leaves the turned tower out and they are located, each within 2 cm
// (docs/LOCALIZATION.md section 7, "Castle-simu", session 10).
TEST_CASE("mapfix-locate --heading-window: the AHRS yaw as a compass tells the castle tower's sides apart") {
  REQUIRE_MESSAGE(::access(exe("mapfix-db").c_str(), X_OK) == 0, "build mapfix-db and mapfix-locate first");
  test::TempDir dir;
  std::string out;
  test::CastleTower tower;
  REQUIRE_MESSAGE(test::castleTower(dir.path, &tower, &out), out);
  const std::vector<io::TrajectoryRow>& truth = tower.truth;
  const std::string& csv = tower.csv;
  const std::string& locate = tower.locate;
  for (const char* window : {"0", "60"}) {
    out.clear();
    REQUIRE(run(locate + " --heading-window " + window, &out) == 0);
    const std::vector<test::PoseRow> rows = test::readPoseRows(csv);
    REQUIRE(rows.size() == 4);
    const bool compass = std::string(window) != "0";
    for (const test::PoseRow& row : rows) {
      INFO("window " << window << ", frame " << row.frame << ": " << row.status);
      CHECK((row.status == "located") == compass);
      CHECK(row.has_pose == compass);
      if (row.has_pose)
        CHECK(positionError(row.camera_T_model, truth[std::size_t(row.frame - 1)].camera_T_model) < 0.02);
    }
  }
}

TEST_CASE("test::readPoseRows: only a status that carries a pose has one, not an init row's identity") {
  test::TempDir dir;
  const std::string csv = dir.path + "/rows.csv";
  const std::string identity = ",1,0,0,0,0,1,0,0,0,0,1,0";
  const std::string moved = ",1,0,0,0.1,0,1,0,0.2,0,0,1,0.3";
  std::ofstream(csv) << "frame,status,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz,score\n"
                     << "1,init" << identity << ",0\n2,tracked" << moved << ",0\n3,predicted" << moved
                     << ",0\n4,lost" << moved << ",0\n5,located" << moved << ",0\n6,rejected" << identity
                     << ",0\n7,tracked,1,0,0\n";
  const std::vector<test::PoseRow> rows = test::readPoseRows(csv);
  REQUIRE(rows.size() == 7);
  const bool posed[] = {false, true, true, true, true, false, false};  // 7: a cut row
  for (std::size_t i = 0; i < rows.size(); ++i) {
    INFO("frame " << rows[i].frame << ": " << rows[i].status);
    CHECK(rows[i].frame == int(i) + 1);
    CHECK(rows[i].has_pose == posed[i]);
    if (rows[i].has_pose) CHECK(rows[i].camera_T_model.translation.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  }
}

}  // namespace mapfix
