// End to end: runs the built mapfix-track-floor (next to this test in <build>/bin) on the campus
// tracker model written as OBJ by the library, a short campus flight as gt.csv, and maps whose
// error is known: none, a rigid shift, the simulator's perturbation; then on inputs it must refuse.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "mapfix/io/obj_writer.hpp"
#include "mapfix/io/sim_scene.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix_test.hpp"

namespace mapfix {
namespace {

std::string floorExe() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  const std::string self(buf, std::size_t(n > 0 ? n : 0));
  return self.substr(0, self.rfind('/')) + "/mapfix-track-floor";
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A 320x240 camera (56 degrees across, as the simulator's default 640x480 one) over three frames of
// the campus flight, and the campus tracker model: written once, removed when the program ends.
constexpr int kFrames = 3;
const char kCamera[] = " --intrinsics 300,300,159.5,119.5 --size 320x240 --up +z";

struct Scene {
  std::string dir;
  io::SimMesh model;
  std::vector<io::TrajectoryRow> truth = io::campusFlight(kFrames, 30.0, 5);

  Scene() {
    char pattern[] = "/tmp/mapfix_floor_test_XXXXXX";
    dir = ::mkdtemp(pattern) != nullptr ? pattern : "";
    model = io::buildCampusScene(5).tracker_model;
    std::ofstream(dir + "/gt.csv") << io::formatTrajectoryCsv(truth);
    write("model.obj", model);
  }
  ~Scene() {
    std::error_code ec;
    if (!dir.empty()) std::filesystem::remove_all(dir, ec);
  }
  std::string path(const std::string& name) const { return dir + "/" + name; }
  void write(const std::string& name, const io::SimMesh& mesh) const {
    std::string error;
    REQUIRE_MESSAGE(io::writeObj(path(name), mesh, "mapfix-track-floor test", &error), error);
  }
  // A blank PGM per frame number in [0, count): the tracker at the truth needs images to read.
  void writeFrames(int count) const {
    for (int i = 0; i < count; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "/frame_%04d.pgm", i);
      std::ofstream(dir + name, std::ios::binary) << "P5\n320 240\n255\n" << std::string(320 * 240, '\x60');
    }
  }
  // The arguments every run shares but the two maps.
  std::string common() const { return " --truth " + path("gt.csv") + kCamera; }
};

Scene& scene() {
  static Scene s;
  return s;
}

struct Run {
  int exit_code = -1;  // -1 when the program did not exit normally (a signal)
  std::string err;
  std::vector<std::map<std::string, std::string>> rows;  // stdout's CSV, by column name

  double at(std::size_t row, const std::string& column) const {
    const auto it = rows.at(row).find(column);
    REQUIRE_MESSAGE(it != rows.at(row).end(), "no column " << column);
    return std::strtod(it->second.c_str(), nullptr);
  }
};

std::vector<std::map<std::string, std::string>> parseCsv(const std::string& text) {
  std::stringstream in(text);
  std::string line, cell;
  std::vector<std::string> header;
  std::getline(in, line);
  for (std::stringstream ss(line); std::getline(ss, cell, ',');) header.push_back(cell);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::map<std::string, std::string> row;
    std::stringstream ss(line);
    for (std::size_t c = 0; c < header.size() && std::getline(ss, cell, ','); ++c) row[header[c]] = cell;
    rows.push_back(row);
  }
  return rows;
}

Run runFloor(const std::string& args) {
  REQUIRE_MESSAGE(::access(floorExe().c_str(), X_OK) == 0,
                  "build the mapfix-track-floor target first: " << floorExe());
  const std::string out = scene().path("stdout.csv"), err = scene().path("stderr.txt");
  const int status = std::system((floorExe() + " " + args + " >" + out + " 2>" + err).c_str());
  Run r;
  // The shell reports a child killed by a signal as 128 + the signal: that is a crash too.
  r.exit_code = WIFEXITED(status) && WEXITSTATUS(status) < 128 ? WEXITSTATUS(status) : -1;
  r.err = slurp(err);
  r.rows = parseCsv(slurp(out));
  return r;
}

Run runMaps(const std::string& exact, const std::string& perturbed, const std::string& extra = "") {
  return runFloor("--exact " + scene().path(exact) + " --perturbed " + scene().path(perturbed) +
                  scene().common() + extra);
}

constexpr double kPrinted = 1.5e-4;  // the floor columns have 4 decimals (and the OBJ 9 digits)

TEST_CASE("mapfix-track-floor: the exact map given as the perturbed one has no floor") {
  const Run r = runMaps("model.obj", "model.obj");
  REQUIRE_MESSAGE(r.exit_code == 0, r.err);
  REQUIRE(r.rows.size() == std::size_t(kFrames));
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    CAPTURE(i);
    CHECK(r.at(i, "frame") == double(scene().truth[i].frame));
    CHECK(r.at(i, "visible_lines") >= 12);  // several buildings in view, or the check below is empty
    CHECK(r.at(i, "blocks") >= 2);
    // exact_lines_m is printed with 2 significant digits: the fit on the exact lines returns the truth.
    CHECK(r.at(i, "exact_lines_m") < 1e-9);
    CHECK(r.at(i, "floor_weighted_m") < kPrinted);
    CHECK(r.at(i, "floor_plain_m") < kPrinted);
    CHECK(r.at(i, "floor_weighted_deg") < kPrinted);
    // Without --frames the tracker's columns are empty (nan), not zero.
    CHECK(std::isnan(r.at(i, "tracker_at_truth_m")));
  }
  CHECK(r.err.find("3 frames: rms floor") != std::string::npos);
}

TEST_CASE("mapfix-track-floor: a map shifted rigidly by d puts the floor's camera centre at +d") {
  // Every point at p + d: the pose that images the shifted map as the truth images the exact one is
  // R' = R, t' = t - R d, so its centre is c + d, and the error in the true camera frame is R d.
  const Eigen::Vector3d d_model(0.30, -0.20, 0.15);
  io::SimMesh shifted = scene().model;
  for (Eigen::Vector3d& v : shifted.vertices) v += d_model;
  scene().write("shifted.obj", shifted);
  const Run r = runMaps("model.obj", "shifted.obj");
  REQUIRE_MESSAGE(r.exit_code == 0, r.err);
  REQUIRE(r.rows.size() == std::size_t(kFrames));
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    CAPTURE(i);
    const Eigen::Vector3d d_camera = scene().truth[i].camera_T_model.rotation * d_model;
    CHECK(std::abs(r.at(i, "floor_weighted_m") - d_model.norm()) < kPrinted);
    CHECK(std::abs(r.at(i, "floor_plain_m") - d_model.norm()) < kPrinted);
    CHECK(std::abs(r.at(i, "floor_x_m") - d_camera.x()) < kPrinted);
    CHECK(std::abs(r.at(i, "floor_y_m") - d_camera.y()) < kPrinted);
    CHECK(std::abs(r.at(i, "floor_z_m") - d_camera.z()) < kPrinted);
    CHECK(r.at(i, "floor_weighted_deg") < kPrinted);  // a shift turns nothing
    CHECK(r.at(i, "exact_lines_m") < 1e-9);           // and the exact lines still give the truth
  }
}

TEST_CASE("mapfix-track-floor: the simulator's perturbed map has a floor; --frames adds the tracker") {
  scene().write("perturbed.obj", io::perturbMesh(scene().model, 0.25, 0.05, 7));
  const Run plain = runMaps("model.obj", "perturbed.obj", " --map-sigma 0.25");
  REQUIRE_MESSAGE(plain.exit_code == 0, plain.err);
  REQUIRE(plain.rows.size() == std::size_t(kFrames));
  scene().writeFrames(kFrames);
  const Run with_frames =
      runMaps("model.obj", "perturbed.obj", " --map-sigma 0.25 --frames " + scene().path("frame_%04d.pgm"));
  REQUIRE_MESSAGE(with_frames.exit_code == 0, with_frames.err);
  REQUIRE(with_frames.rows.size() == std::size_t(kFrames));
  for (std::size_t i = 0; i < plain.rows.size(); ++i) {
    CAPTURE(i);
    // 25 cm per building moves the best pose by centimetres at least, and the exact lines do not.
    CHECK(plain.at(i, "floor_weighted_m") > 0.01);
    CHECK(plain.at(i, "floor_plain_m") > 0.01);
    CHECK(plain.at(i, "exact_lines_m") < 1e-9);
    // The floor does not depend on the images: --frames only adds the tracker's columns.
    for (const char* column : {"floor_weighted_m", "floor_x_m", "floor_y_m", "floor_z_m", "floor_plain_m"})
      CHECK(with_frames.rows[i].at(column) == plain.rows[i].at(column));
    CHECK(!with_frames.rows[i].at("tracker_status").empty());
  }
  CHECK(with_frames.err.find("the tracker's matches:") != std::string::npos);
}

// The floor over the tracker's matched lines is only a floor when those lines fix the pose: with
// too few of them (here none: blank frames) the frame is left out and counted, not fitted (the
// corridor's frame 23 had been 57 m "off").
TEST_CASE("mapfix-track-floor: frames whose matched lines do not fix the pose are left out and counted") {
  scene().write("perturbed.obj", io::perturbMesh(scene().model, 0.25, 0.05, 7));
  scene().writeFrames(kFrames);
  const Run r =
      runMaps("model.obj", "perturbed.obj", " --map-sigma 0.25 --frames " + scene().path("frame_%04d.pgm"));
  REQUIRE_MESSAGE(r.exit_code == 0, r.err);
  REQUIRE(r.rows.size() == std::size_t(kFrames));
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    CAPTURE(i);
    CHECK(std::isnan(r.at(i, "floor_matched_lines_m")));
    CHECK(r.at(i, "floor_weighted_m") > 0.01);  // the all-lines floor is still there
  }
  CHECK_MESSAGE(r.err.find("(" + std::to_string(kFrames) +
                           " frames left out: too few lines or not determined)") != std::string::npos,
                r.err);
}

// A refused input: exit 1 or 2 (not a crash, not success), a message naming what is wrong, no CSV.
void checkRefused(const std::string& args, const std::string& message) {
  CAPTURE(args);
  const Run r = runFloor(args);
  CHECK((r.exit_code == 1 || r.exit_code == 2));
  CHECK_MESSAGE(r.err.find(message) != std::string::npos, "stderr: " << r.err);
  CHECK(r.err.find("mapfix-track-floor: ") == 0);
}

TEST_CASE("mapfix-track-floor: bad inputs give a clear error and a non-zero exit") {
  const Scene& s = scene();
  const std::string maps = "--exact " + s.path("model.obj") + " --perturbed " + s.path("model.obj");
  const std::string camera = " --up +z --truth " + s.path("gt.csv");
  SUBCASE("missing or unreadable files") {
    checkRefused("--exact " + s.path("none.obj") + " --perturbed " + s.path("model.obj") + s.common(),
                 s.path("none.obj"));
    checkRefused("--exact " + s.path("model.obj") + " --perturbed " + s.path("none.obj") + s.common(),
                 s.path("none.obj"));
    checkRefused(maps + " --truth " + s.path("none.csv") + kCamera, s.path("none.csv"));
    std::ofstream(s.path("bad_gt.csv")) << "frame,r11\n0,zebra\n";
    checkRefused(maps + " --truth " + s.path("bad_gt.csv") + kCamera, s.path("bad_gt.csv"));
    std::ofstream(s.path("empty_gt.csv")) << io::formatTrajectoryCsv({});
    checkRefused(maps + " --truth " + s.path("empty_gt.csv") + kCamera, "no frames");
    checkRefused(
        maps + s.common() + " --config " + s.path("none.cfg") + " --frames " + s.path("frame_%04d.pgm"),
        s.path("none.cfg"));
  }
  SUBCASE("bad camera") {
    checkRefused(maps + camera + " --intrinsics 300,300 --size 320x240", "--intrinsics");
    checkRefused(maps + camera + " --intrinsics 0,300,159.5,119.5 --size 320x240", "positive");
    checkRefused(maps + camera + " --intrinsics 300,300,a,b --size 320x240", "--intrinsics");
    for (const char* size : {"320", "0x240", "-320x240", "320x240x", "320x0", "100000x100000"})
      checkRefused(maps + camera + " --intrinsics 300,300,159.5,119.5 --size " + size, "--size");
  }
  SUBCASE("the truth and the frames disagree") {
    s.writeFrames(kFrames - 1);  // frames 0 and 1; the truth has 0, 1 and 2
    std::filesystem::remove(s.path("frame_0002.pgm"));
    checkRefused(maps + s.common() + " --frames " + s.path("frame_%04d.pgm"), "frame 2");
    checkRefused(maps + s.common() + " --frames " + s.path("nothing_%04d.pgm"), "nothing_0000.pgm");
  }
  SUBCASE("a perturbed map that is not a copy of the exact one") {
    io::SimScene corridor;
    REQUIRE(io::buildSceneByName("corridor", 1, &corridor));
    s.write("corridor.obj", corridor.tracker_model);
    checkRefused("--exact " + s.path("model.obj") + " --perturbed " + s.path("corridor.obj") + s.common(),
                 "not a perturbed copy");
  }
  SUBCASE("bad options") {
    checkRefused(maps + camera + " --size 320x240", "required");
    checkRefused(maps + s.common() + " --bogus 1", "unknown option --bogus");
    checkRefused(maps + s.common() + " --map-sigma", "lacks its value");
    checkRefused(maps + s.common() + " --up sideways", "--up");
    for (const char* sigma : {"abc", "-0.1", "0", "nan"})
      checkRefused(maps + s.common() + " --map-sigma " + sigma, "--map-sigma");
  }
}

TEST_CASE("mapfix-track-floor --help prints the usage and succeeds") {
  const Run r = runFloor("--help");
  CHECK(r.exit_code == 0);
  CHECK(slurp(scene().path("stdout.csv")).find("usage: mapfix-track-floor") != std::string::npos);
}

}  // namespace
}  // namespace mapfix
