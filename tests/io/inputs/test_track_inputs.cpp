#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "mapfix/io/track_inputs.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {
std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/mapfix_inputs_" + std::to_string(::getpid()) + "_" + name;
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST_CASE("intrinsics flag: 4, 8 or 9 numbers, positive focals") {
  Intrinsics k;
  std::string e;
  REQUIRE(io::parseIntrinsics("700,700,320,240", &k, &e));
  CHECK(k.fx == 700);
  CHECK(k.cy == 240);
  REQUIRE(io::parseIntrinsics("500,501,320,240,0.1,-0.2,0.001,0.002,0.05", &k, &e));
  CHECK(k.distortion.k1 == doctest::Approx(0.1));
  CHECK(k.distortion.p2 == doctest::Approx(0.002));
  CHECK(k.distortion.k3 == doctest::Approx(0.05));
  CHECK_FALSE(io::parseIntrinsics("700,700,320", &k, &e));
  CHECK(e.find("fx,fy,cx,cy") != std::string::npos);
  CHECK_FALSE(io::parseIntrinsics("700,abc,320,240", &k, &e));
  CHECK_FALSE(io::parseIntrinsics("-700,700,320,240", &k, &e));
  CHECK_FALSE(io::parseIntrinsics("nan,700,320,240", &k, &e));
}

TEST_CASE("camera files: ViSP's xml and a YAML block") {
  Intrinsics k;
  std::string e;
  const std::string cube_xml = test::vispData("mbt/cube.xml");
  if (std::ifstream(cube_xml)) {
    REQUIRE(io::loadCameraFile(cube_xml, &k, &e));
    CHECK(k.fx == doctest::Approx(547.7367575));
    CHECK(k.cy == doctest::Approx(234.5083345));
  }
  const std::string yaml = writeTemp("cam.yaml", "fx: 600\nfy: 601\ncx: 319.5\ncy: 239.5\nk1: -0.1\nwidth: 640\nheight: 480\n");
  REQUIRE(io::loadCameraFile(yaml, &k, &e));
  CHECK(k.fy == 601);
  CHECK(k.distortion.k1 == doctest::Approx(-0.1));
  CHECK(k.width == 640);
  CHECK_FALSE(io::loadCameraFile(writeTemp("bad.yaml", "focal: 3\n"), &k, &e));
  CHECK(e.find("no camera found") != std::string::npos);
  CHECK_FALSE(io::loadCameraFile("/nonexistent/cam.xml", &k, &e));
  CHECK(e.find("cannot open") != std::string::npos);
}

TEST_CASE("initial poses: 4x4 text and ViSP .pos") {
  Pose p;
  std::string e;
  REQUIRE(io::loadInitPose(writeTemp("p.txt", "1 0 0 0.1\n0 1 0 0.2\n0 0 1 0.3\n0 0 0 1\n"), &p, &e));
  CHECK(p.translation.z() == doctest::Approx(0.3));
  REQUIRE(io::loadInitPose(writeTemp("p.pos", "0.1 0.2 0.5 0 0 1.5707963268\n"), &p, &e));
  CHECK(p.rotation(1, 0) == doctest::Approx(1.0));
  CHECK(p.translation.z() == doctest::Approx(0.5));
  CHECK_FALSE(io::loadInitPose(writeTemp("q.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 1 1\n"), &p, &e));
  CHECK_FALSE(io::loadInitPose(writeTemp("r.txt", "2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n"), &p, &e));
  CHECK(e.find("not a rotation") != std::string::npos);
  CHECK_FALSE(io::loadInitPose(writeTemp("s.pos", "1 2 3\n"), &p, &e));
  CHECK_FALSE(io::loadInitPose(writeTemp("t.txt", "1 0 0 x\n"), &p, &e));
}

TEST_CASE("AHRS CSV in degrees, with file:line errors") {
  std::vector<io::AhrsSample> a;
  std::string e;
  REQUIRE(io::loadAhrsCsv(writeTemp("a.csv", "frame,roll_deg,pitch_deg,yaw_deg\n1,1.5,-2,90\n2,0,0,0\n"), &a, &e));
  REQUIRE(a.size() == 2);
  CHECK(a[0].frame == 1);
  CHECK(a[0].rpy_rad.yaw_rad == doctest::Approx(3.14159265358979 / 2));
  CHECK_FALSE(io::loadAhrsCsv(writeTemp("b.csv", "frame,roll_deg,pitch_deg,yaw_deg\n1,2,3\n"), &a, &e));
  CHECK(e.find(":2:") != std::string::npos);
}

TEST_CASE("frame lists from a pattern or a directory") {
  std::vector<io::FrameRef> f;
  std::string e;
  const std::string pattern = test::vispData("mbt-depth/Castle-simu/Images/Image_%04d.pgm");
  if (std::ifstream(test::vispData("mbt-depth/Castle-simu/Images/Image_0001.pgm"))) {
    REQUIRE(io::listFrames(pattern, 1, -1, &f, &e));
    CHECK(f.size() == 40);
    CHECK(f.back().number == 40);
    REQUIRE(io::listFrames(pattern, 3, 5, &f, &e));
    CHECK(f.size() == 3);
    CHECK_FALSE(io::listFrames(pattern, 39, 41, &f, &e));
    CHECK(e.find("missing frame") != std::string::npos);
    REQUIRE(io::listFrames(test::vispData("mbt-depth/Castle-simu/Images"), 0, -1, &f, &e));
    CHECK(f.size() == 40);
  }
  CHECK_FALSE(io::listFrames("/tmp/frames_%d_%d.pgm", 0, -1, &f, &e));
  CHECK(e.find("one integer conversion") != std::string::npos);
  CHECK_FALSE(io::listFrames("/nonexistent/Image_%04d.pgm", 0, -1, &f, &e));
}

namespace {
// A camera panning at a constant 0.5 degree per frame, level, with white noise of `noise_deg` on
// each angle (uniform, so the same on every standard library; sigma noise_deg).
std::vector<io::AhrsSample> panningAhrs(int frames, double noise_deg) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  std::uint64_t state = 12345;
  auto noise = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    const double u = double(state >> 11) / double(1ULL << 53);  // [0, 1)
    return (2.0 * u - 1.0) * std::sqrt(3.0) * noise_deg * kDeg;
  };
  std::vector<io::AhrsSample> out;
  for (int i = 1; i <= frames; ++i) {
    const double roll = noise(), pitch = noise(), yaw = noise();
    out.push_back(io::AhrsSample{i, RollPitchYaw{roll, pitch, 0.5 * i * kDeg + yaw}});
  }
  return out;
}
}  // namespace

TEST_CASE("AHRS increment scatter: a smooth pan scatters by nothing, white noise by sqrt(2) sigma") {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const IncrementScatter smooth = io::ahrsIncrementScatter(panningAhrs(40, 0.0), 1, 40);
  CHECK(smooth.samples() == 38);  // three consecutive frames a sample
  CHECK(smooth.stdRad() < 1e-9);
  // 1 degree of white noise (the localizer eval's Castle-simu AHRS): increments of sqrt(2) degree.
  const IncrementScatter noisy = io::ahrsIncrementScatter(panningAhrs(400, 1.0), 1, 400);
  CHECK(noisy.stdRad() / kDeg > 0.85 * std::sqrt(2.0));
  CHECK(noisy.stdRad() / kDeg < 1.15 * std::sqrt(2.0));
  // Only the frames tracked count, and a gap in the frame numbers breaks the chain.
  std::vector<io::AhrsSample> gappy = panningAhrs(10, 1.0);
  CHECK(io::ahrsIncrementScatter(gappy, 3, 7).samples() == 3);       // (3,4,5) (4,5,6) (5,6,7)
  gappy.erase(gappy.begin() + 4);                                    // frame 5 missing
  CHECK(io::ahrsIncrementScatter(gappy, 1, 10).samples() == 2 + 3);  // 1-4 and 6-10
  CHECK(io::ahrsIncrementScatter(gappy, 3, 7).samples() == 0);
  CHECK(io::ahrsIncrementScatter({}, 1, 10).stdRad() == 0.0);
}
