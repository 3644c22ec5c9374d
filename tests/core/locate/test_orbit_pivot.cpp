// symmetryPivot (locate/orbit_pivot.hpp): the orbit rival turns a located pose about the centre of
// a repeating scene, found from the matched lines and the model's lines around them, not the
// matched lines' mean, which misses it when only some of the scene's corners are matched
// (Castle-simu's on-axes views, frame 33: three of the tower's four corners, one of them twice).
#include <Eigen/Geometry>
#include <vector>

#include "alloc_counter.hpp"
#include "mapfix/locate/orbit_pivot.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

constexpr double kQuarter = 1.5707963267948966;
const Eigen::Vector3d kUp = Eigen::Vector3d::UnitY();  // Castle-simu's up axis
const Eigen::Vector3d kOffset(1.5, -0.2, -3.0);        // the tower anywhere in the model

// The tower's corners at about +-4 cm (model frame, +y up), not quite square (the model's own
// 3-4 mm), as frame 33's matched line middles are.
std::vector<Eigen::Vector3d> towerCorners() {
  return {Eigen::Vector3d(0.040, 0.130, -0.043) + kOffset, Eigen::Vector3d(-0.0415, 0.130, -0.043) + kOffset,
          Eigen::Vector3d(-0.039, 0.130, 0.039) + kOffset, Eigen::Vector3d(0.041, 0.130, 0.039) + kOffset};
}

// Frame 33's matched lines: the first three corners, the second twice.
std::vector<Eigen::Vector3d> threeMatched() {
  const std::vector<Eigen::Vector3d> c = towerCorners();
  return {c[0], c[1], c[1], c[2]};
}

// The model's lines around them: the four corners and, off to one side, a wall's two ends.
std::vector<Eigen::Vector3d> modelAround() {
  std::vector<Eigen::Vector3d> lines = towerCorners();
  lines.push_back(Eigen::Vector3d(-0.150, 0.120, -0.100) + kOffset);
  lines.push_back(Eigen::Vector3d(-0.150, 0.120, 0.060) + kOffset);
  return lines;
}

double horizontalDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = a - b;
  return (d - d.dot(kUp) * kUp).norm();
}

}  // namespace

TEST_CASE("symmetryPivot: three corners of a square turn about its centre, not about their mean") {
  const std::vector<Eigen::Vector3d> matched = threeMatched(), model = modelAround();
  const Eigen::Vector3d centre = kOffset + Eigen::Vector3d(0, 0.130, 0);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& c : matched) mean += c / double(matched.size());
  REQUIRE(horizontalDistance(mean, centre) > 0.02);  // what the orbits turned about before
  for (int quarter = 1; quarter <= 3; ++quarter) {
    CAPTURE(quarter);
    Eigen::Vector3d pivot;
    REQUIRE(symmetryPivot(Span<const Eigen::Vector3d>(matched), Span<const Eigen::Vector3d>(model), kUp,
                          quarter * kQuarter, &pivot));
    CHECK(horizontalDistance(pivot, centre) < 0.004);
    CHECK(pivot.dot(kUp) == doctest::Approx(centre.dot(kUp)).epsilon(1e-9));
  }
}

TEST_CASE("symmetryPivot: the model's lines choose the centre where the matched ones alone cannot") {
  // Under 180 deg the three matched corners also turn onto each other about a side's middle
  // (two of them swap); only about the centre does the third land on the fourth corner.
  const std::vector<Eigen::Vector3d> matched = threeMatched(), model = modelAround();
  Eigen::Vector3d pivot;
  REQUIRE(symmetryPivot(Span<const Eigen::Vector3d>(matched), Span<const Eigen::Vector3d>(model), kUp,
                        2 * kQuarter, &pivot));
  CHECK(horizontalDistance(pivot, kOffset) < 0.004);
}

TEST_CASE("symmetryPivot: no pivot when no turn lands a second line on a model line") {
  const std::vector<Eigen::Vector3d> two = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0)};
  Eigen::Vector3d pivot(7, 7, 7);
  // A quarter turn of two lines lands only the one each proposal turned.
  CHECK_FALSE(symmetryPivot(Span<const Eigen::Vector3d>(two), Span<const Eigen::Vector3d>(two), kUp, kQuarter,
                            &pivot));
  CHECK(pivot == Eigen::Vector3d(7, 7, 7));
  // They swap under 180 deg, about their middle.
  REQUIRE(symmetryPivot(Span<const Eigen::Vector3d>(two), Span<const Eigen::Vector3d>(two), kUp, 2 * kQuarter,
                        &pivot));
  CHECK(horizontalDistance(pivot, Eigen::Vector3d(0.5, 0, 0)) < 1e-9);
  const std::vector<Eigen::Vector3d> matched = threeMatched(), model = modelAround();
  CHECK_FALSE(symmetryPivot(Span<const Eigen::Vector3d>(), Span<const Eigen::Vector3d>(model), kUp, kQuarter,
                            &pivot));
  CHECK_FALSE(symmetryPivot(Span<const Eigen::Vector3d>(matched), Span<const Eigen::Vector3d>(), kUp,
                            kQuarter, &pivot));
  CHECK_FALSE(symmetryPivot(Span<const Eigen::Vector3d>(matched), Span<const Eigen::Vector3d>(model), kUp,
                            4 * kQuarter, &pivot));  // a full turn has no centre
}

TEST_CASE("symmetryPivot: allocates nothing") {
  const std::vector<Eigen::Vector3d> matched = threeMatched(), model = modelAround();
  Eigen::Vector3d pivot;
  bool found = false;
  std::size_t allocations = 0;
  {
    test::AllocationScope scope;
    found = symmetryPivot(Span<const Eigen::Vector3d>(matched), Span<const Eigen::Vector3d>(model), kUp,
                          kQuarter, &pivot);
    allocations = scope.count();
  }
  CHECK(found);
  CHECK(allocations == 0);
}
