// mapfix-track --gps input: mapfix-sim's gps.csv, and the errors of rows it must refuse.
#include <unistd.h>

#include <fstream>
#include <string>

#include "mapfix/io/track_inputs.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {
std::string writeGps(const std::string& name, const std::string& rows) {
  const std::string path = "/tmp/mapfix_gps_" + std::to_string(::getpid()) + "_" + name;
  std::ofstream(path) << "frame,north_m,east_m,down_m,sigma_h_m,sigma_v_m\n" << rows;
  return path;
}

// The message of a refused file, or "accepted".
std::string refusal(const std::string& name, const std::string& rows) {
  std::vector<io::GpsSample> g;
  std::string e;
  return io::loadGpsCsv(writeGps(name, rows), &g, &e) ? "accepted" : e;
}
}  // namespace

TEST_CASE("GPS CSV: the simulator's rows, level-frame metres and sigmas") {
  std::vector<io::GpsSample> g;
  std::string e;
  REQUIRE(io::loadGpsCsv(
      writeGps("ok.csv", "0,10.5,-3.25,-40.000,1.50,2.55\n1,10.6,-3.2,-40.1,1.50,2.55\r\n"), &g, &e));
  REQUIRE(g.size() == 2);
  CHECK(g[0].frame == 0);
  CHECK(g[1].frame == 1);
  CHECK(g[0].p_level.x() == doctest::Approx(10.5));
  CHECK(g[0].p_level.y() == doctest::Approx(-3.25));
  CHECK(g[0].p_level.z() == doctest::Approx(-40.0));
  CHECK(g[0].sigma_h_m == doctest::Approx(1.5));
  CHECK(g[0].sigma_v_m == doctest::Approx(2.55));
}

TEST_CASE("GPS CSV: bad rows are refused with file:line and what is wrong") {
  CHECK(refusal("short.csv", "0,1,2,3,1.5\n").find(":2: want frame,north_m") != std::string::npos);
  CHECK(refusal("word.csv", "0,1,2,3,1.5,2.5\n1,1,x,3,1.5,2.5\n").find(":3: want frame,north_m") !=
        std::string::npos);
  CHECK(refusal("nan.csv", "0,nan,2,3,1.5,2.5\n").find(":2:") != std::string::npos);
  CHECK(refusal("sigma.csv", "0,1,2,3,0,2.5\n").find("must be positive") != std::string::npos);
  CHECK(refusal("frac.csv", "0.5,1,2,3,1.5,2.5\n").find("whole number") != std::string::npos);
  CHECK(refusal("order.csv", "3,1,2,3,1.5,2.5\n3,1,2,3,1.5,2.5\n").find("frames must increase") !=
        std::string::npos);
  CHECK(refusal("empty.csv", "") == "accepted");  // a header alone: no fixes, no error
  std::vector<io::GpsSample> g;
  std::string e;
  CHECK_FALSE(io::loadGpsCsv("/nonexistent/gps.csv", &g, &e));
  CHECK(e.find("cannot open") != std::string::npos);
}
