// The facade views' wall directions (LocateDbBuildOptions::facade_bins_on_axes): with the bins
// centred on the axes, a map turned by a nanoradian keeps its views; with the default bins, whose
// edges the axis-aligned walls sit on, it need not.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "block_query.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

// The test block turned about the vertical by `rad`: a map off by nothing a survey could see.
io::SceneData turnedBlock(double rad) {
  io::SimMesh mesh = test::blockMesh();
  const Eigen::AngleAxisd turn(rad, Eigen::Vector3d::UnitZ());
  for (Eigen::Vector3d& v : mesh.vertices) v = turn * v;
  return test::sceneOf(mesh);
}

std::vector<Eigen::Matrix3d> facadeViewRotations(const io::SceneData& scene, bool on_axes) {
  io::LocateDbBuildOptions o;
  o.up = UpAxis::kPosZ;
  o.intrinsics = test::blockCamera();
  o.facade_bins_on_axes = on_axes;
  io::LocateDbData data;
  std::string error;
  REQUIRE(io::buildLocateDb(scene, o, &data, &error));
  std::vector<Eigen::Matrix3d> rotations;
  for (const DbView& v : data.views) {
    Eigen::Matrix3d r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r(i, j) = v.camera_T_model[4 * i + j];
    rotations.push_back(r);
  }
  return rotations;
}

// The largest angle between corresponding views (infinite when the view sets differ in size).
double largestTurn(const std::vector<Eigen::Matrix3d>& a, const std::vector<Eigen::Matrix3d>& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  double largest = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    largest = std::max(largest, Eigen::AngleAxisd(a[i] * b[i].transpose()).angle());
  return largest;
}

// The heading of a view's optical axis in degrees, modulo 30 (the facade azimuth offsets' step),
// folded into [0, 15]: 0 when the view looks along a wall normal or 30 deg off it.
double headingOffAxesDeg(const Eigen::Matrix3d& camera_R_model) {
  const Eigen::Vector3d axis = camera_R_model.transpose() * Eigen::Vector3d::UnitZ();
  const double deg = std::atan2(axis.y(), axis.x()) * 180.0 / 3.14159265358979;
  const double m = std::fmod(deg + 360.0, 30.0);
  return std::min(m, 30.0 - m);
}

}  // namespace

TEST_CASE(
    "facade_bins_on_axes: a map turned by a nanoradian keeps its facade views; the default bins' turn") {
  const double kTiny = 1e-9;
  const std::vector<Eigen::Matrix3d> exact = facadeViewRotations(turnedBlock(0), true);
  REQUIRE(exact.size() >= 4);
  for (double rad : {kTiny, -kTiny}) {
    CAPTURE(rad);
    CHECK(largestTurn(exact, facadeViewRotations(turnedBlock(rad), true)) < 1e-6);
  }
  // The views face the walls (and the -30 / +30 deg offsets), not a bin's middle 5 deg beside them.
  for (const Eigen::Matrix3d& r : exact) CHECK(headingOffAxesDeg(r) < 1e-6);

  // The default: the walls sit on the bins' edges, so one side of the turn moves every wall of a
  // direction into the next bin and its views by 10 deg, and the views are 5 deg off the walls.
  const std::vector<Eigen::Matrix3d> plain = facadeViewRotations(turnedBlock(0), false);
  const double turned = std::max(largestTurn(plain, facadeViewRotations(turnedBlock(kTiny), false)),
                                 largestTurn(plain, facadeViewRotations(turnedBlock(-kTiny), false)));
  CHECK(turned > 0.1);
  for (const Eigen::Matrix3d& r : plain) CHECK(headingOffAxesDeg(r) == doctest::Approx(5.0).epsilon(1e-6));
}
