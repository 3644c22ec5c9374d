// End to end: runs the built mapfix-sim (it sits next to this test in <build>/bin) on a few small
// frames and checks every output file against the library that defines it.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix_test.hpp"

namespace mapfix {
namespace {

std::string simExe() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "mapfix-sim";
  std::string self(buf, std::size_t(n));
  return self.substr(0, self.rfind('/')) + "/mapfix-sim";
}

// Every directory made here is removed when the test program ends.
struct TempDirs {
  std::vector<std::string> made;
  ~TempDirs() {
    std::error_code ec;
    for (const std::string& d : made) std::filesystem::remove_all(d, ec);
  }
};
TempDirs g_temp_dirs;

std::string tempDir() {
  char tmpl[] = "/tmp/mapfix_sim_test_XXXXXX";
  const char* d = ::mkdtemp(tmpl);
  REQUIRE(d != nullptr);
  g_temp_dirs.made.push_back(d);
  return d;
}

// Exit status of the program with `args`, stderr captured into *err.
int runSim(const std::string& args, std::string* err) {
  const std::string log = tempDir() + "/stderr.txt";
  const int rc = std::system((simExe() + " " + args + " 2>" + log).c_str());
  std::ifstream f(log);
  std::stringstream ss;
  ss << f.rdbuf();
  *err = ss.str();
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::vector<std::vector<double>> readCsv(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(f, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) row.push_back(std::atof(field.c_str()));
    rows.push_back(row);
  }
  return rows;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST_CASE("mapfix-sim writes frames, truth, AHRS, GPS and both models") {
  REQUIRE_MESSAGE(::access(simExe().c_str(), X_OK) == 0, "build the mapfix-sim target first: " << simExe());
  const std::string dir = tempDir() + "/out";
  std::string err;
  REQUIRE(runSim("--scene campus --frames 4 --size 160x120 --supersample 1 --seed 5 --quiet --out " + dir, &err) == 0);
  std::vector<io::TrajectoryRow> truth;
  std::string error;
  REQUIRE(io::readTrajectoryCsv(dir + "/gt.csv", &truth, &error));
  REQUIRE(truth.size() == 4);
  const std::vector<io::TrajectoryRow> flight = io::campusFlight(4, 30.0, 5);  // --seed 5, default --fps
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK(positionError(truth[i].camera_T_model, flight[i].camera_T_model) < 1e-8);
    io::GreyImage frame;
    char name[32];
    std::snprintf(name, sizeof name, "/frame_%04zu.pgm", i);
    REQUIRE(io::readGrey(dir + name, &frame, &error));
    CHECK(frame.width == 160);
    CHECK(frame.height == 120);
  }
  const auto ahrs = readCsv(dir + "/ahrs.csv");
  REQUIRE(ahrs.size() == 4);
  for (std::size_t i = 0; i < 4; ++i) {
    const RollPitchYaw a = ahrsFromCameraRModel(truth[i].camera_T_model.rotation, UpAxis::kPosZ);
    const double deg = 180.0 / 3.14159265358979323846;
    CHECK(std::abs(ahrs[i][1] - a.roll_rad * deg) < 6.0);  // 1 degree noise, 6 sigma
    CHECK(std::abs(ahrs[i][2] - a.pitch_rad * deg) < 6.0);
    double dyaw = ahrs[i][3] - a.yaw_rad * deg - 3.0;  // the default yaw offset
    dyaw = std::remainder(dyaw, 360.0);
    CHECK(std::abs(dyaw) < 6.0);
    // The error is a slow bias plus 0.1 degree of jitter: from one frame to the next it changes
    // by far less than the 1 degree sigma.
    if (i > 0) {
      const RollPitchYaw b = ahrsFromCameraRModel(truth[i - 1].camera_T_model.rotation, UpAxis::kPosZ);
      CHECK(std::abs((ahrs[i][1] - a.roll_rad * deg) - (ahrs[i - 1][1] - b.roll_rad * deg)) < 0.6);
      CHECK(std::abs((ahrs[i][2] - a.pitch_rad * deg) - (ahrs[i - 1][2] - b.pitch_rad * deg)) < 0.6);
    }
  }
  const auto gps = readCsv(dir + "/gps.csv");
  REQUIRE(gps.size() == 4);
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector3d p = levelRModel(UpAxis::kPosZ) * truth[i].camera_T_model.originOfInverse();
    CHECK(std::abs(gps[i][1] - p.x()) < 6 * 1.5);
    CHECK(std::abs(gps[i][3] - p.z()) < 6 * 2.55);
  }
  const std::string model = slurp(dir + "/model.obj"), perturbed = slurp(dir + "/model_perturbed.obj");
  CHECK(model.find("\ng tower\n") != std::string::npos);
  CHECK(model.find("tree") == std::string::npos);  // clutter is not in the tracker's model
  CHECK(perturbed.size() > 1000);
  CHECK(perturbed != model);
  // Same arguments and seed, same bytes; another seed, other noise.
  const std::string again = tempDir() + "/out", other = tempDir() + "/out";
  REQUIRE(runSim("--scene campus --frames 4 --size 160x120 --supersample 1 --seed 5 --quiet --out " + again, &err) == 0);
  REQUIRE(runSim("--scene campus --frames 4 --size 160x120 --supersample 1 --seed 6 --quiet --out " + other, &err) == 0);
  const bool same = slurp(again + "/frame_0001.pgm") == slurp(dir + "/frame_0001.pgm");
  const bool differs = slurp(other + "/frame_0001.pgm") != slurp(dir + "/frame_0001.pgm");
  CHECK(same);
  CHECK(differs);
}

TEST_CASE("mapfix-sim replays a trajectory file with a distorted lens indoors") {
  const std::string dir = tempDir();
  std::ofstream(dir + "/traj.csv") << io::formatTrajectoryCsv(io::corridorWalk(3));
  std::string err;
  REQUIRE(runSim("--scene corridor --trajectory " + dir + "/traj.csv --size 120x90 --intrinsics "
                 "100,100,59.5,44.5,-0.2,0.05,0,0,0 --noise 0 --blur 0 --exposure-jitter 0 --quiet --out " + dir + "/o",
                 &err) == 0);
  io::GreyImage frame;
  std::string error;
  REQUIRE(io::readGrey(dir + "/o/frame_0002.pgm", &frame, &error));
  CHECK(frame.width == 120);
  CHECK(slurp(dir + "/o/camera.txt").find("intrinsics 100.000000,100.000000,59.500000,44.500000,-0.2") !=
        std::string::npos);
}

TEST_CASE("mapfix-sim --overlay draws the visible model lines where the rendered edges are") {
  const std::string dir = tempDir();
  std::string err, error;
  REQUIRE(runSim("--scene campus --frames 3 --size 320x240 --noise 0 --blur 0 --exposure-jitter 0 --overlay --quiet "
                 "--out " + dir, &err) == 0);
  io::Image overlay;
  io::GreyImage frame;
  REQUIRE(io::readImage(dir + "/overlay_0001.png", &overlay, &error));
  REQUIRE(io::readGrey(dir + "/frame_0001.pgm", &frame, &error));
  REQUIRE(overlay.channels == 3);
  // Red pixels should sit on edges of the rendered frame: a grey step of > 12 levels within 2
  // pixels (line pixels are rounded, anti-aliased edges span two). Not all of them can: where two
  // facades of the same shade meet, or a roof meets ground of its grey, the frame has no edge.
  int red = 0, on_edge = 0;
  for (int y = 2; y + 2 < frame.height; ++y) {
    for (int x = 2; x + 2 < frame.width; ++x) {
      if (!(overlay.at(x, y, 0) == 255 && overlay.at(x, y, 1) == 40)) continue;
      ++red;
      int lo = 255, hi = 0;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const int v = frame.pixels[std::size_t((y + dy) * frame.width + x + dx)];
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
      on_edge += hi - lo > 12;
    }
  }
  MESSAGE("overlay pixels on a frame edge: " << on_edge << " of " << red);
  CHECK(red > 300);
  CHECK(on_edge > 0.9 * red);
  // --overlay-map perturbed draws model_perturbed.obj's lines: the same frame, other red pixels.
  REQUIRE(runSim("--scene campus --frames 3 --size 320x240 --noise 0 --blur 0 --exposure-jitter 0 --overlay "
                 "--overlay-map perturbed --quiet --out " + dir + "/p", &err) == 0);
  CHECK(slurp(dir + "/p/frame_0001.pgm") == slurp(dir + "/frame_0001.pgm"));
  CHECK(slurp(dir + "/p/overlay_0001.png") != slurp(dir + "/overlay_0001.png"));
}

TEST_CASE("mapfix-sim refuses bad arguments with a message") {
  std::string err;
  CHECK(runSim("--scene moon --out /tmp/x", &err) == 2);
  CHECK(err.find("bad value for --scene: 'moon'") != std::string::npos);
  CHECK(runSim("--frames 3", &err) == 2);
  CHECK(err.find("--out DIR is required") != std::string::npos);
  CHECK(runSim("--size 640by480 --out /tmp/x", &err) == 2);
  CHECK(err.find("bad value for --size") != std::string::npos);
  CHECK(runSim("--intrinsics 1,2,3 --out /tmp/x", &err) == 2);
  CHECK(runSim("--noise", &err) == 2);
  CHECK(err.find("--noise needs a value") != std::string::npos);
  CHECK(runSim("--bogus 1", &err) == 2);
  CHECK(err.find("unknown option '--bogus'") != std::string::npos);
  CHECK(runSim("--overlay-map wrong --out /tmp/x", &err) == 2);
  CHECK(runSim("--fps 0 --out /tmp/x", &err) == 2);
  CHECK(runSim("--scene corridor --frames 100000 --quiet --out " + tempDir(), &err) == 1);
  CHECK(err.find("the built-in corridor flight has room for 661 frames at this --fps, not 100000") != std::string::npos);
  CHECK(runSim("--trajectory /nonexistent.csv --out /tmp/x", &err) == 1);
  CHECK(err.find("/nonexistent.csv: cannot open") != std::string::npos);
}

}  // namespace
}  // namespace mapfix
