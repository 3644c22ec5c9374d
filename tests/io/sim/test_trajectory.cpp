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

TEST_CASE("campus flight: oblique, rolling, 45-52 m to its aim point, never inside a building's reach") {
  const std::vector<TrajectoryRow> f = campusFlight(60);
  REQUIRE(f.size() == 60);
  const SimScene s = buildCampusScene(1);
  double min_roll = 1e9, max_roll = -1e9, min_building = 1e9;
  for (const TrajectoryRow& r : f) {
    const RollPitchYaw a = ahrsFromCameraRModel(r.camera_T_model.rotation, UpAxis::kPosZ);
    min_roll = std::min(min_roll, a.roll_rad);
    max_roll = std::max(max_roll, a.roll_rad);
    CHECK(a.pitch_rad < -25 * kDeg);  // looking down
    CHECK(a.pitch_rad > -55 * kDeg);
    const Eigen::Vector3d c = r.camera_T_model.originOfInverse();
    for (const Eigen::Vector3d& v : s.tracker_model.vertices) min_building = std::min(min_building, (v - c).norm());
  }
  CHECK(max_roll - min_roll > 10 * kDeg);
  CHECK(min_building > 20.0);
  CHECK(min_building < 60.0);
}

TEST_CASE("corridor walk stays inside the corridor at eye height") {
  const std::vector<TrajectoryRow> f = corridorWalk(40);
  for (const TrajectoryRow& r : f) {
    const Eigen::Vector3d c = r.camera_T_model.originOfInverse();
    CHECK(c.x() > 1.0);
    CHECK(c.x() < 29.0);
    CHECK(std::abs(c.y()) < 0.5);
    CHECK(c.z() == doctest::Approx(1.6).epsilon(0.05));
  }
  CHECK(builtInFlight("corridor", 3).size() == 3);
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
  std::vector<TrajectoryRow> rows;
  CHECK_FALSE(parseTrajectoryCsv("frame,r11\n0,1,0,0,0,0,1,0,0,0,0,1\n", "a.csv", &rows, &error));
  CHECK(error == "a.csv:2: expected 13 fields (frame,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz), got 12");
  rows.clear();
  CHECK_FALSE(parseTrajectoryCsv("# c\n\n0,1,0,0,0,0,1,0,0,0,0,1,nan\n", "b.csv", &rows, &error));
  CHECK(error == "b.csv:3: field 13 is not a finite number: 'nan'");
  rows.clear();
  CHECK_FALSE(parseTrajectoryCsv("0,2,0,0,0,0,1,0,0,0,0,1,0\n", "c.csv", &rows, &error));
  CHECK(error == "c.csv:1: the rotation is not orthonormal with determinant +1 (within 1e-6)");
  rows.clear();
  CHECK(parseTrajectoryCsv("7,1,0,0,1,0,1,0,2,0,0,1,3\r\n", "d.csv", &rows, &error));
  REQUIRE(rows.size() == 1);
  CHECK(rows[0].frame == 7);
  CHECK(rows[0].camera_T_model.translation == Eigen::Vector3d(1, 2, 3));
  CHECK_FALSE(readTrajectoryCsv("/nonexistent/gt.csv", &rows, &error));
  CHECK(error == "/nonexistent/gt.csv: cannot open");
}

}  // namespace
}  // namespace mapfix::io
