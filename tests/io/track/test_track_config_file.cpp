// mapfix-track --config end to end: runs the built program (next to this test in <build>/bin)
// and checks that a bad file is refused with its line number, before any frame is read.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "mapfix_test.hpp"

namespace {

std::string trackExe() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "mapfix-track";
  const std::string self(buf, std::size_t(n));
  return self.substr(0, self.rfind('/')) + "/mapfix-track";
}

struct Run {
  int rc = -1;
  std::string err;
};

// The program on Castle-simu's first frame with `config_text` as --config.
Run runWithConfig(const std::string& config_text) {
  char dir_template[] = "/tmp/mapfix_track_cfg_XXXXXX";
  const char* dir = ::mkdtemp(dir_template);
  REQUIRE(dir != nullptr);
  const std::string d = dir, cfg = d + "/t.cfg", log = d + "/err.txt";
  std::ofstream(cfg) << config_text;
  const std::string castle = mapfix::test::vispData("mbt-depth/Castle-simu");
  const std::string cmd = trackExe() + " --model " + castle + "/Models/chateau.cao --intrinsics 700,700,320,240" +
                          " --frames " + castle + "/Images/Image_%04d.pgm --first 1 --last 2 --init-pose " + castle +
                          "/CameraPose/Camera_001.txt --up +y --quiet --config " + cfg + " --out " + d + "/o.csv 2>" +
                          log + " >/dev/null";
  Run r;
  const int status = std::system(cmd.c_str());
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream f(log);
  std::stringstream ss;
  ss << f.rdbuf();
  r.err = ss.str();
  std::remove(cfg.c_str());
  std::remove(log.c_str());
  std::remove((d + "/o.csv").c_str());
  ::rmdir(dir);
  return r;
}

}  // namespace

TEST_CASE("mapfix-track --config applies a good file and refuses bad ones with the line number") {
  if (!std::ifstream(mapfix::test::vispData("mbt-depth/Castle-simu/Images/Image_0001.pgm")).good()) {
    MESSAGE("visp-images-data not installed; skipping");
    return;
  }
  const Run good = runWithConfig("# comment\n\ncanny.low_threshold = 25   # trailing comment\nhypothesis.enabled = false\n"
                                 "resection.loss = huber\nmatch.max_angle_deg = 8\n");
  CHECK(good.rc == 0);
  CHECK(good.err.empty());
  const Run unknown = runWithConfig("canny.low_threshold = 25\n\nno.such = 1\n");
  CHECK(unknown.rc != 0);
  CHECK(unknown.err.find("t.cfg:3: unknown key 'no.such'") != std::string::npos);
  const Run range = runWithConfig("ekf.gate_probability = 2\n");
  CHECK(range.err.find("t.cfg:1: ekf.gate_probability: bad value '2'") != std::string::npos);
  const Run word = runWithConfig("\np2p.enabled = maybe\n");
  CHECK(word.err.find("t.cfg:2:") != std::string::npos);
  const Run integer = runWithConfig("canny.high_threshold = 4.5\n");
  CHECK(integer.err.find("a whole number") != std::string::npos);
  const Run syntax = runWithConfig("canny.low_threshold 25\n");
  CHECK(syntax.err.find("t.cfg:1: want `key = value`") != std::string::npos);
  const Run twice = runWithConfig("pass.third_px = 1\npass.third_px = 1.5\n");
  CHECK(twice.err.find("t.cfg:2: 'pass.third_px' is given twice") != std::string::npos);
  const Run inconsistent = runWithConfig("canny.low_threshold = 90\ncanny.high_threshold = 50\n");
  CHECK(inconsistent.rc != 0);
  CHECK(inconsistent.err.find("canny.high_threshold is inconsistent") != std::string::npos);
}
