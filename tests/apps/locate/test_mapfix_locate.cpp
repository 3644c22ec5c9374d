// End to end: mapfix-db and mapfix-locate (next to this test in <build>/bin) on Castle-simu and on
// broken inputs.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix_test.hpp"

namespace mapfix {
namespace {

std::string exe(const std::string& name) {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  std::string self(buf, std::size_t(n > 0 ? n : 0));
  return self.substr(0, self.rfind('/')) + "/" + name;
}

struct TempDir {
  std::string path;
  TempDir() {
    char pattern[] = "/tmp/mapfix_locate_XXXXXX";
    path = ::mkdtemp(pattern) != nullptr ? pattern : "/tmp";
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

int run(const std::string& command, std::string* output) {
  std::FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) return -1;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) *output += buf;
  const int status = ::pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const std::string kCastle = test::vispData("mbt-depth/Castle-simu");

}  // namespace

TEST_CASE("mapfix-db builds a Castle-simu database that mapfix-locate uses; broken files are refused") {
  REQUIRE_MESSAGE(::access(exe("mapfix-db").c_str(), X_OK) == 0, "build mapfix-db and mapfix-locate first");
  TempDir dir;
  const std::string db = dir.path + "/castle.mfxdb";
  std::string out;
  const int built = run(exe("mapfix-db") + " --model " + kCastle + "/Models/chateau.cao --model " + kCastle +
                            "/Models/cube.cao --place " + test::testData("castle_simu/cube_placement.txt") +
                            " --up +y --intrinsics 700,700,320,240 --size 640x480 --quiet --out " + db,
                        &out);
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
  {
    std::ofstream ahrs(dir.path + "/ahrs.csv");
    ahrs << "frame,roll_deg,pitch_deg,yaw_deg\n";
    for (int i = 0; i < 3; ++i) {
      const RollPitchYaw a = ahrsFromCameraRModel(truth[std::size_t(i)].camera_T_model.rotation, UpAxis::kPosY);
      ahrs << truth[std::size_t(i)].frame << "," << a.roll_rad * 57.29577951308232 << "," << a.pitch_rad * 57.29577951308232
           << "," << a.yaw_rad * 57.29577951308232 + 40.0 << "\n";
    }
  }
  const std::string csv = dir.path + "/located.csv";
  const std::string locate = exe("mapfix-locate") + " --db " + db + " --intrinsics 700,700,320,240 --frames " + kCastle +
                             "/Images/Image_%04d.pgm --first 1 --last 3 --ahrs " + dir.path + "/ahrs.csv --out " + csv;
  out.clear();
  REQUIRE(run(locate + " --verify-radius 1 --min-lines 5", &out) == 0);
  std::ifstream in(csv);
  std::string header, row;
  std::getline(in, header);
  CHECK(header.rfind("frame,status,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz,score", 0) == 0);
  int rows = 0, located = 0;
  while (std::getline(in, row)) {
    ++rows;
    if (row.find(",located,") == std::string::npos) continue;
    ++located;
    std::stringstream ss(row);
    std::string cell;
    std::vector<double> v;
    std::getline(ss, cell, ',');
    const int frame = std::atoi(cell.c_str());
    std::getline(ss, cell, ',');
    for (int i = 0; i < 12 && std::getline(ss, cell, ','); ++i) v.push_back(std::atof(cell.c_str()));
    REQUIRE(v.size() == 12);
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 12; ++i) m(i / 4, i % 4) = v[std::size_t(i)];
    const Pose got = Pose::fromMatrix(m);
    CHECK(positionError(got, truth[std::size_t(frame - 1)].camera_T_model) < 0.02);  // never a wrong pose
  }
  CHECK(rows == 3);
  CHECK(located >= 1);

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

}  // namespace mapfix
