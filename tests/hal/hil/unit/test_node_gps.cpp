// The node's GPS: GPS_RAW_INT over a pseudo-terminal into the autopilot state (3D fixes only),
// the fix in the model frame through model.origin, and the tracker pose source fusing each fix once.
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cmath>
#include <memory>
#include <vector>

#include "link.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix_test.hpp"
#include "node_setup.hpp"
#include "tracker_source.hpp"

using namespace mapfix;
using namespace mapfix::node;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
const Geodetic kOrigin{47.3769 * kDeg, 8.5417 * kDeg, 450.0};

// The autopilot state a receiver at p_level (NED metres from the origin) would give.
AutopilotState fixAt(const Eigen::Vector3d& p_level, std::uint32_t h_acc_mm, std::int64_t t_ns) {
  const Geodetic g = LocalNed(kOrigin).geodeticFromNed(p_level);
  AutopilotState a;
  a.has_gps = true;
  a.lat_e7 = std::int32_t(std::lround(g.lat_rad / kDeg * 1e7));
  a.lon_e7 = std::int32_t(std::lround(g.lon_rad / kDeg * 1e7));
  a.alt_mm = std::int32_t(std::lround(g.height_m * 1e3));
  a.h_acc_mm = h_acc_mm, a.v_acc_mm = 2 * h_acc_mm;
  a.eph = 120, a.epv = 200;
  a.t_gps_ns = t_ns;
  return a;
}

}  // namespace

TEST_CASE("GPS_RAW_INT to the model frame: level NED at model.origin, sigmas from h_acc or HDOP") {
  const Eigen::Matrix3d level_R_model = levelRModel(UpAxis::kPosY);  // Castle-simu's up
  const Eigen::Vector3d p_level(120.0, -35.0, -20.0);
  GpsFix fix;
  AutopilotState a = fixAt(p_level, 1500, 1);
  REQUIRE(gpsFixFromAutopilot(a, LocalNed(kOrigin), level_R_model, 3.0, &fix));
  // 1e-7 degrees is 1.1 cm, the millimetre altitude 0.5 mm.
  CHECK((level_R_model * fix.p_model - p_level).norm() < 0.02);
  CHECK(fix.p_model.y() == doctest::Approx(20.0).epsilon(1e-3));  // up is +y: 20 m above the origin
  CHECK(fix.covariance(0, 0) == doctest::Approx(2.25));           // north = model x: h_acc 1.5 m
  CHECK(fix.covariance(1, 1) == doctest::Approx(9.0));            // vertical: v_acc 3 m
  a.h_acc_mm = a.v_acc_mm = 0;  // no accuracies sent: HDOP 1.2 and VDOP 2.0 times the 3 m UERE
  REQUIRE(gpsFixFromAutopilot(a, LocalNed(kOrigin), level_R_model, 3.0, &fix));
  CHECK(fix.covariance(0, 0) == doctest::Approx(3.6 * 3.6));
  CHECK(fix.covariance(1, 1) == doctest::Approx(6.0 * 6.0));
  a.eph = 0xFFFF;  // and no HDOP either: no sigma, no fix
  CHECK_FALSE(gpsFixFromAutopilot(a, LocalNed(kOrigin), level_R_model, 3.0, &fix));
  a = fixAt(p_level, 1500, 1);
  a.has_gps = false;
  CHECK_FALSE(gpsFixFromAutopilot(a, LocalNed(kOrigin), level_R_model, 3.0, &fix));
}

TEST_CASE("GPS_RAW_INT over a pseudo-terminal: a 3D fix lands in the autopilot state, a 2D fix clears it") {
  int master = -1, slave = -1;
  char name[128] = {};
  REQUIRE(::openpty(&master, &slave, name, nullptr, nullptr) == 0);
  termios t{};
  ::tcgetattr(master, &t);
  ::cfmakeraw(&t);
  ::tcsetattr(master, TCSANOW, &t);
  Link link(1, 191);
  REQUIRE(link.open(name, 115200) == 0);
  const auto sendGps = [&](std::uint8_t fix_type, std::int32_t alt_ellipsoid) {
    mav::GpsRawInt g;
    g.fix_type = fix_type;
    g.lat = 473769000, g.lon = 85417000, g.alt = 451000, g.alt_ellipsoid = alt_ellipsoid;
    g.eph = 90, g.epv = 150, g.h_acc = 1200, g.v_acc = 2500;
    std::uint8_t buf[mav::kMaxFrame];
    const std::size_t n = mav::encode(g, mav::Header{0, 1, 1}, Span<std::uint8_t>(buf, sizeof buf));
    REQUIRE(::write(master, buf, n) == ssize_t(n));
  };
  AutopilotState state;
  sendGps(3, 498000);
  for (int i = 0; i < 20 && !state.has_gps; ++i) REQUIRE(link.service(50, -1, 777, &state) == 0);
  CHECK(state.has_gps);
  CHECK(state.lat_e7 == 473769000);
  CHECK(state.lon_e7 == 85417000);
  CHECK(state.alt_mm == 498000);  // the ellipsoid height when sent
  CHECK(state.h_acc_mm == 1200);
  CHECK(state.eph == 90);
  CHECK(state.t_gps_ns == 777);
  sendGps(3, 0);  // no alt_ellipsoid: the MSL altitude
  state.alt_mm = 0;
  for (int i = 0; i < 20 && state.alt_mm == 0; ++i) REQUIRE(link.service(50, -1, 778, &state) == 0);
  CHECK(state.alt_mm == 451000);
  sendGps(2, 0);  // a 2D fix is no position for the tracker
  for (int i = 0; i < 20 && state.has_gps; ++i) REQUIRE(link.service(50, -1, 779, &state) == 0);
  CHECK_FALSE(state.has_gps);
  link.close();
  ::close(master);
  ::close(slave);
}

TEST_CASE("tracker pose source: each GPS fix is fused once, a far-off one refused, tracking unharmed") {
  const std::string castle = test::vispData("mbt-depth/Castle-simu/Models/chateau.cao");
  if (::access(castle.c_str(), R_OK) != 0) {
    MESSAGE("skipped: no ViSP data (scripts/deps.sh data)");
    return;
  }
  NodeConfig cfg;
  cfg.model_up = "+y";
  cfg.sim.model_files = {castle};
  cfg.sim.trajectory_file = MAPFIX_CASTLE_GT;
  cfg.sim.frames = 300;
  cfg.has_origin = true;
  cfg.origin_lat_deg = kOrigin.lat_rad / kDeg, cfg.origin_lon_deg = kOrigin.lon_rad / kDeg;
  cfg.origin_alt_m = kOrigin.height_m;
  NodeParts parts;
  std::string error;
  REQUIRE_MESSAGE(makeNodeParts(cfg, &parts, &error), error);
  auto* source = dynamic_cast<TrackerPoseSource*>(parts.poses.get());
  REQUIRE(source != nullptr);
  std::vector<std::uint8_t> pixels(std::size_t(cfg.capture.width) * std::size_t(cfg.capture.height), 0);
  FrameSlot slot;
  slot.luma = ImageU8(pixels.data(), cfg.capture.width, cfg.capture.height);
  const Eigen::Matrix3d level_R_model = levelRModel(UpAxis::kPosY);
  const int n = 30, far_frame = 18;
  int poses = 0, fused = 0;
  bool far_refused = false;
  AutopilotState ap;
  for (int k = 0; k < n; ++k) {
    slot.sequence = std::uint64_t(k);
    slot.t_capture_ns = slot.t_frame_ns = 1000000000 + std::int64_t(k) * 33333333;
    REQUIRE(parts.renderer->render(std::uint64_t(k), k / 30.0, slot.luma, &slot.camera_T_model_truth) == 0);
    if (k % 6 == 0) {  // a 5 Hz receiver with 1 cm accuracy (the castle is a metre across)
      Eigen::Vector3d p_level = level_R_model * slot.camera_T_model_truth.originOfInverse();
      if (k == far_frame) p_level.x() += 10.0;
      ap = fixAt(p_level, 10, slot.t_capture_ns - 20000000);
    }
    PoseEstimate est;
    poses += source->process(slot, ap, &est) == 1;
    fused += source->last().gps_fused ? 1 : 0;
    if (k == far_frame) far_refused = source->last().gps_rejected;
  }
  CHECK(source->gpsFixesUsed() == std::uint64_t(n / 6));  // once each, not on the 5 frames after it
  CHECK(fused == n / 6 - 1);
  CHECK(far_refused);
  CHECK(poses >= n * 9 / 10);
}
