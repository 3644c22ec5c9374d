#include <cmath>

#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/sim_scene.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix_test.hpp"

namespace mapfix::io {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST_CASE("lookAt: the target is on the optical axis, image up is model up, roll turns about it") {
  const Eigen::Vector3d eye(10, -20, 30), target(0, 5, 2);
  const Pose p = lookAt(eye, target, Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d t = p.apply(target);
  CHECK(std::abs(t.x()) < 1e-12);
  CHECK(std::abs(t.y()) < 1e-12);
  CHECK(t.z() == doctest::Approx((target - eye).norm()));
  CHECK(p.apply(eye + Eigen::Vector3d::UnitZ()).y() < 0);  // up in the model is up (-y) in the image
  CHECK((p.originOfInverse() - eye).norm() < 1e-9);
  const Pose rolled = lookAt(eye, target, Eigen::Vector3d::UnitZ(), 10 * kDeg);
  CHECK(rotationErrorRad(p, rolled) == doctest::Approx(10 * kDeg));
  const RollPitchYaw a = ahrsFromCameraRModel(p.rotation, UpAxis::kPosZ);
  const RollPitchYaw b = ahrsFromCameraRModel(rolled.rotation, UpAxis::kPosZ);
  CHECK(b.roll_rad - a.roll_rad == doctest::Approx(10 * kDeg));  // positive roll = right side down
}

// Per-frame motion of a flight: camera-centre step (m) and rotation step (rad) between frames.
struct MotionRange {
  double min_step_m = 1e9, max_step_m = 0, max_turn_rad = 0;
};

MotionRange motionOf(const std::vector<TrajectoryRow>& f) {
  MotionRange m;
  for (std::size_t i = 1; i < f.size(); ++i) {
    const double step = positionError(f[i].camera_T_model, f[i - 1].camera_T_model);
    m.min_step_m = std::min(m.min_step_m, step);
    m.max_step_m = std::max(m.max_step_m, step);
    m.max_turn_rad = std::max(m.max_turn_rad, rotationErrorRad(f[i].camera_T_model, f[i - 1].camera_T_model));
  }
  return m;
}

// Points on every model triangle at most 1 m apart along its edges: the distance to the nearest
// one is within 1 m above the distance to the model's surface.
std::vector<Eigen::Vector3d> surfaceSamples(const SimMesh& model) {
  std::vector<Eigen::Vector3d> out;
  for (const Triangle& t : model.triangles) {
    const Eigen::Vector3d& a = model.vertices[t.v[0]];
    const Eigen::Vector3d& b = model.vertices[t.v[1]];
    const Eigen::Vector3d& c = model.vertices[t.v[2]];
    const int n = 1 + int(std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()}));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j)
        out.push_back(a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n));
    }
  }
  return out;
}

double sampledDistance(const std::vector<Eigen::Vector3d>& samples, const Eigen::Vector3d& p) {
  double d2 = 1e18;
  for (const Eigen::Vector3d& q : samples) d2 = std::min(d2, (q - p).squaredNorm());
  return std::sqrt(d2);
}

TEST_CASE(
    "campus flight: 30-60 m from the buildings, oblique, rolling, 3-8 m/s and < 1 deg per frame at 30 fps") {
  const SimScene s = buildCampusScene(1);
  const std::vector<Eigen::Vector3d> samples = surfaceSamples(s.tracker_model);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    INFO("seed " << seed);
    const std::vector<TrajectoryRow> f = campusFlight(600, 30.0, seed);  // 20 s
    REQUIRE(f.size() == 600);
    double min_roll = 1e9, max_roll = -1e9;
    for (std::size_t i = 0; i < f.size(); ++i) {
      const RollPitchYaw a = ahrsFromCameraRModel(f[i].camera_T_model.rotation, UpAxis::kPosZ);
      min_roll = std::min(min_roll, a.roll_rad);
      max_roll = std::max(max_roll, a.roll_rad);
      CHECK(a.pitch_rad < -15 * kDeg);  // looking down, obliquely
      CHECK(a.pitch_rad > -40 * kDeg);
      const Eigen::Vector3d c = f[i].camera_T_model.originOfInverse();
      if (i % 5 != 0) continue;
      const double nearest_m = sampledDistance(samples, c);
      CHECK(nearest_m >= 31.0);
      CHECK(nearest_m <= 60.0);
    }
    CHECK(max_roll - min_roll > 4 * kDeg);  // unstabilized: a few degrees each way
    CHECK(max_roll - min_roll < 12 * kDeg);
    const MotionRange m = motionOf(f);
    CHECK(m.min_step_m >= 3.0 / 30);
    CHECK(m.max_step_m <= 8.0 / 30);
    CHECK(m.max_turn_rad < 1.0 * kDeg);
  }
  // Deterministic by seed; the seed changes the flight.
  CHECK(positionError(campusFlight(9, 30.0, 4)[8].camera_T_model,
                      campusFlight(9, 30.0, 4)[8].camera_T_model) == 0.0);
  CHECK(positionError(campusFlight(9, 30.0, 4)[8].camera_T_model,
                      campusFlight(9, 30.0, 5)[8].camera_T_model) > 0.1);
  // The frame rate is the flight's clock: frame 2 at 60 fps is frame 1 at 30 fps.
  CHECK(positionError(campusFlight(3, 60.0)[2].camera_T_model, campusFlight(2, 30.0)[1].camera_T_model) <
        1e-9);
}

TEST_CASE("corridor walk: inside the corridor at eye height, 0.5-1.5 m/s and < 1 deg per frame at 30 fps") {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    INFO("seed " << seed);
    const int frames = builtInFlightMaxFrames("corridor", 30.0);
    const std::vector<TrajectoryRow> f = corridorWalk(frames, 30.0, seed);
    for (const TrajectoryRow& r : f) {
      const Eigen::Vector3d c = r.camera_T_model.originOfInverse();
      CHECK(c.x() > 1.0);
      CHECK(c.x() < 29.0);
      CHECK(std::abs(c.y()) < 0.5);
      CHECK(c.z() == doctest::Approx(1.55).epsilon(0.03));
    }
    const MotionRange m = motionOf(f);
    CHECK(m.min_step_m >= 0.5 / 30);
    CHECK(m.max_step_m <= 1.5 / 30);
    CHECK(m.max_turn_rad < 1.0 * kDeg);
  }
  CHECK(builtInFlight("corridor", 3).size() == 3);
  CHECK(builtInFlight("corridor", builtInFlightMaxFrames("corridor", 30.0) + 1).empty());  // past the end
  CHECK(builtInFlight("corridor", 3, 0.0).empty());
  CHECK(builtInFlight("moon", 3).empty());
}

TEST_CASE("gt.csv: written rows read back; bad rows name file and line") {
  const std::vector<TrajectoryRow> f = campusFlight(5);
  const std::string text = formatTrajectoryCsv(f);
  CHECK(text.rfind("frame,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz\n", 0) == 0);
  std::vector<TrajectoryRow> back;
  std::string error;
  REQUIRE(parseTrajectoryCsv(text, "gt.csv", &back, &error));
  REQUIRE(back.size() == 5);
  for (std::size_t i = 0; i < 5; ++i) {
    CHECK(back[i].frame == f[i].frame);
    CHECK(positionError(back[i].camera_T_model, f[i].camera_T_model) < 1e-9);
    CHECK(rotationErrorRad(back[i].camera_T_model, f[i].camera_T_model) < 1e-9);
  }
  // The reader is mapfix-eval's: header required, columns by name, messages with file and line.
  const std::string header = "frame,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz\n";
  std::vector<TrajectoryRow> rows;
  CHECK_FALSE(parseTrajectoryCsv("frame,r11\n0,1\n", "a.csv", &rows, &error));
  CHECK(error.rfind("a.csv:1: header has no column 'r12'", 0) == 0);
  CHECK_FALSE(
      parseTrajectoryCsv("# c\n\n" + header + "0,1,0,0,0,0,1,0,0,0,0,1,nan\n", "b.csv", &rows, &error));
  CHECK(error == "b.csv:4: ground truth pose is empty or not finite");
  CHECK_FALSE(parseTrajectoryCsv(header + "0,2,0,0,0,0,1,0,0,0,0,1,0\n", "c.csv", &rows, &error));
  CHECK(error.rfind("c.csv:2: r11..r33 is not a rotation", 0) == 0);
  CHECK_FALSE(parseTrajectoryCsv(header, "e.csv", &rows, &error));
  CHECK(error == "e.csv: no poses");
  CHECK(parseTrajectoryCsv(header + "7,1,0,0,1,0,1,0,2,0,0,1,3\r\n", "d.csv", &rows, &error));
  REQUIRE(rows.size() == 1);
  CHECK(rows[0].frame == 7);
  CHECK(rows[0].camera_T_model.translation == Eigen::Vector3d(1, 2, 3));
  CHECK_FALSE(readTrajectoryCsv("/nonexistent/gt.csv", &rows, &error));
  CHECK(error.rfind("/nonexistent/gt.csv: cannot open", 0) == 0);
}

}  // namespace
}  // namespace mapfix::io
