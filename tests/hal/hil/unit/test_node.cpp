// mapfix-node's logic without the program: configuration, pose output, ring, latency histogram.
#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/Geometry>

#include "alloc_counter.hpp"
#include "frame_ring.hpp"
#include "json.hpp"
#include "latency.hpp"
#include "mapfix_test.hpp"
#include "node_config.hpp"
#include "pose_output.hpp"
#include "temp_file.hpp"

using namespace mapfix;
using namespace mapfix::node;

namespace {
std::string writeTemp(const std::string& text) { return test::writeTempFile(text); }
}  // namespace

TEST_CASE("the documented example configuration loads, and every value lands") {
  NodeConfig cfg;
  std::string error;
  REQUIRE_MESSAGE(loadConfigFile(MAPFIX_DOCS_DIR "/node.example.json", &cfg, &error), error);
  CHECK(cfg.camera == "v4l2:/dev/video0");
  CHECK(cfg.capture.format == hal::PixelFormat::kGrey);
  CHECK(cfg.fx == 700.0);
  CHECK(cfg.mount_rpy_deg[1] == -30.0);
  CHECK(cfg.lever_arm_m[0] == doctest::Approx(0.10));
  CHECK(cfg.origin_lat_deg == doctest::Approx(47.397742));
  CHECK(cfg.output == OutputMessage::kOdometry);
  CHECK(cfg.odometry_frame == 1);
  CHECK(cfg.uart == "/dev/ttyAMA0");
  CHECK(cfg.baud == 921600u);
  CHECK(cfg.compid == 197);
  CHECK(cfg.gpio_chip == "gpiochip0");
  CHECK(cfg.strobe_line == 27);
  CHECK(cfg.ring_slots == 4);
  CHECK(cfg.pose_source == "tracker");
  CHECK(cfg.init_pose_file == "/opt/mapfix/site/start.pos");
  CHECK(cfg.tracker_config_file == "/opt/mapfix/site/tracker.cfg");
  CHECK(cfg.pose_init == "auto");
  CHECK(cfg.database_file == "/opt/mapfix/site/building.mfxdb");
  CHECK(cfg.near_set);
  CHECK(cfg.near_radius_m == 50.0);
  CHECK(cfg.locate.locate.localizer.min_inliers == 5u);
  CHECK(cfg.locate.locate.localizer.verify_radius_m == 1.0);
  CHECK(cfg.locate.locate.localizer.time_budget_ms == doctest::Approx(16.7));
  CHECK(cfg.locate_budget_given);
  CHECK(cfg.locate.locate.localizer.max_query_lines == 256u);
  CHECK(cfg.sim.scene == "corridor");
  CHECK(cfg.sim.frames == 300);
  CHECK(cfg.sim.blur_sigma_px == 0.5);
  CHECK(cfg.threads == 2);
  CHECK(cfg.drop_when_full);
  CHECK(!cfg.capture.preload);
  CHECK(cfg.nominal_fps == 30.0);
}

TEST_CASE("configuration errors name the problem") {
  NodeConfig cfg;
  std::string error;
  auto p = writeTemp("{ \"camera\": { \"fsp\": 30 } }");
  CHECK(!loadConfigFile(p, &cfg, &error));
  CHECK(error.find("camera.fsp") != std::string::npos);
  p = writeTemp("{ \"output\": { \"message\": \"POSE\" } }");
  CHECK(!loadConfigFile(p, &cfg, &error));
  CHECK(error.find("output.message") != std::string::npos);
  p = writeTemp("{\n \"camera\": {\n \"fps\": 30,,\n } }");
  CHECK(!loadConfigFile(p, &cfg, &error));
  CHECK(error.find("line 3") != std::string::npos);
  CHECK(!loadConfigFile("/nonexistent/mapfix.json", &cfg, &error));
  p = writeTemp("{ \"output\": { \"message\": \"VISION_POSITION_ESTIMATE\", \"frame\": \"LOCAL_FRD\" } }");
  REQUIRE(loadConfigFile(p, &cfg, &error));
  CHECK(cfg.output == OutputMessage::kVisionPositionEstimate);
  CHECK(cfg.odometry_frame == 20);
}

TEST_CASE("command line: config first, options override it, bad values refused") {
  const auto p = writeTemp("{ \"mavlink\": { \"uart\": \"/dev/ttyS9\", \"baud\": 57600 } }");
  std::string a0 = "mapfix-node", a1 = "--baud", a2 = "115200", a3 = "--config", a4 = p, a5 = "--frames", a6 = "300";
  char* argv[] = {&a0[0], &a1[0], &a2[0], &a3[0], &a4[0], &a5[0], &a6[0]};
  NodeConfig cfg;
  std::string error;
  bool help = false;
  REQUIRE_MESSAGE(parseCommandLine(7, argv, &cfg, &error, &help), error);
  CHECK(cfg.uart == "/dev/ttyS9");
  CHECK(cfg.baud == 115200u);
  CHECK(cfg.frames == 300u);
  CHECK(cfg.camera == "sim");  // built-in default
  std::string b1 = "--frames", b2 = "-3";
  char* bad[] = {&a0[0], &b1[0], &b2[0]};
  CHECK(!parseCommandLine(3, bad, &cfg, &error, &help));
  std::string c1 = "--uart";
  char* missing[] = {&a0[0], &c1[0]};
  CHECK(!parseCommandLine(2, missing, &cfg, &error, &help));
  CHECK(error.find("missing value") != std::string::npos);
  std::string d1 = "--uart", d2 = "none", d3 = "--threads", d4 = "1", d5 = "--pose-source", d6 = "none";
  char* bench[] = {&a0[0], &d1[0], &d2[0], &d3[0], &d4[0], &d5[0], &d6[0]};
  NodeConfig b;
  REQUIRE_MESSAGE(parseCommandLine(7, bench, &b, &error, &help), error);
  CHECK(b.uart.empty());
  CHECK(b.threads == 1);
  CHECK(b.pose_source == "none");
  std::string e1 = "--threads", e2 = "3";
  char* three[] = {&a0[0], &e1[0], &e2[0]};
  CHECK(!parseCommandLine(3, three, &b, &error, &help));
  std::string f1 = "--pose-source", f2 = "magic";
  char* magic[] = {&a0[0], &f1[0], &f2[0]};
  CHECK(!parseCommandLine(3, magic, &b, &error, &help));
}

TEST_CASE("pose output: the body pose in NED from camera_T_model through the mounting") {
  const double rpy[3] = {0, 0, 0}, lever[3] = {0.2, 0, 0};
  OutputFrames frames = makeOutputFrames(rpy, lever, UpAxis::kNegZ);
  // Body at (1, 2, -3) in a NED-like model, heading east (yaw 90 deg).
  const Eigen::Matrix3d model_R_body = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Pose model_T_body(model_R_body, Eigen::Vector3d(1, 2, -3));
  PoseEstimate e;
  e.camera_T_model = (model_T_body * frames.body_T_camera).inverse();
  e.quality = 80;
  e.covariance[0] = 0.01f;
  const mav::Odometry od = toOdometry(e, frames, 123, mav::kMavFrameLocalNed, 4);
  CHECK(od.x == doctest::Approx(1.0));
  CHECK(od.y == doctest::Approx(2.0));
  CHECK(od.z == doctest::Approx(-3.0));
  CHECK(od.q[0] == doctest::Approx(std::cos(M_PI / 4)));
  CHECK(od.q[3] == doctest::Approx(std::sin(M_PI / 4)));
  CHECK(od.child_frame_id == mav::kMavFrameBodyFrd);
  CHECK(od.reset_counter == 4);
  CHECK(od.quality == 80);
  CHECK(od.pose_covariance[0] == 0.01f);
  CHECK(std::isnan(od.vx));
  const mav::VisionPositionEstimate vpe = toVisionPosition(e, frames, 123, 4);
  CHECK(vpe.yaw == doctest::Approx(M_PI / 2));
  CHECK(vpe.roll == doctest::Approx(0.0).epsilon(1e-6));
  // The camera looks along body x: the optical axis (camera z) is the body's forward axis.
  const Eigen::Vector3d forward = frames.body_T_camera.rotation * Eigen::Vector3d::UnitZ();
  CHECK(forward.x() == doctest::Approx(1.0));
  // z-up model: its level frame (geometry/level_frame.hpp) has north = +x, east = -y.
  frames = makeOutputFrames(rpy, lever, UpAxis::kPosZ);
  CHECK((frames.ned_R_model * Eigen::Vector3d::UnitX()).x() == doctest::Approx(1.0));
  CHECK((frames.ned_R_model * Eigen::Vector3d::UnitY()).y() == doctest::Approx(-1.0));
  CHECK((frames.ned_R_model * Eigen::Vector3d::UnitZ()).z() == doctest::Approx(-1.0));
  // A positive pitch raises the nose (ZYX), so a -30 degree mount points the camera 30 degrees
  // below the body's horizon (FRD: +z is down).
  const double tilt[3] = {0, -30, 0};
  const Eigen::Vector3d axis = makeOutputFrames(tilt, lever, UpAxis::kNegZ).body_T_camera.rotation * Eigen::Vector3d::UnitZ();
  CHECK(axis.x() == doctest::Approx(std::cos(M_PI / 6)));
  CHECK(axis.z() == doctest::Approx(std::sin(M_PI / 6)));
}

TEST_CASE("frame ring: FIFO, full at capacity, no allocation after init") {
  FrameRing ring;
  ring.init(3, 16, 8);
  std::size_t allocs = 0;
  int order_ok = 0;
  FrameSlot* overflow = nullptr;
  {
    test::AllocationScope scope;
    for (std::uint64_t i = 0; i < 3; ++i) {
      if (FrameSlot* s = ring.beginWrite()) {
        s->sequence = i;
        ring.commitWrite();
      }
    }
    overflow = ring.beginWrite();
    for (std::uint64_t i = 0; i < 3; ++i) {
      FrameSlot* s = ring.beginRead();
      order_ok += s != nullptr && s->sequence == i;
      ring.commitRead();
    }
    allocs = scope.count();
  }
  CHECK(overflow == nullptr);
  CHECK(order_ok == 3);
  CHECK(ring.beginRead() == nullptr);
  CHECK(allocs == 0);
}

TEST_CASE("latency histogram quantiles") {
  LatencyHistogram h;
  for (int i = 1; i <= 100; ++i) h.add(std::int64_t(i) * 1000000);  // 1..100 ms
  CHECK(h.count() == 100);
  CHECK(h.quantileMs(0.5) == doctest::Approx(50.01).epsilon(0.001));
  CHECK(h.quantileMs(0.99) == doctest::Approx(99.01).epsilon(0.001));
  CHECK(h.maxMs() == doctest::Approx(100.0));
  CHECK(LatencyHistogram().quantileMs(0.5) == 0.0);
}

TEST_CASE("json reader") {
  Json j;
  std::string error;
  REQUIRE(parseJson("{\"a\": [1, -2.5e1, true, null, \"x\\\"y\"], \"b\": {}}", &j, &error));
  const Json* a = j.find("a");
  REQUIRE(a != nullptr);
  REQUIRE(a->array.size() == 5);
  CHECK(a->array[1].number == -25.0);
  CHECK(a->array[2].boolean);
  CHECK(a->array[4].string == "x\"y");
  CHECK(!parseJson("{\"a\": 1} x", &j, &error));
  CHECK(!parseJson("[1, 2", &j, &error));
  CHECK(!parseJson("\"open", &j, &error));
}
