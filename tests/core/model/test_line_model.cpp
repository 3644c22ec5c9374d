#include "mapfix/model/line_model.hpp"
#include "mapfix_test.hpp"
#include "scene_fixture.hpp"

namespace {
using Vec3 = Eigen::Vector3d;
const Vec3 kUpZ(0, 0, 1);
}  // namespace

TEST_CASE("line model: direction classes against the caller's up axis") {
  const mapfix::LineClassConfig c;
  CHECK(mapfix::classifyDirection(Vec3(0, 0, 0), Vec3(0.02, 0, 1), kUpZ, c) == mapfix::EdgeDirection::kVertical);
  CHECK(mapfix::classifyDirection(Vec3(0, 0, 0), Vec3(1, 1, 0.03), kUpZ, c) == mapfix::EdgeDirection::kHorizontal);
  CHECK(mapfix::classifyDirection(Vec3(0, 0, 0), Vec3(1, 0, 1), kUpZ, c) == mapfix::EdgeDirection::kOblique);
  // The same edge is horizontal for a y-up model.
  CHECK(mapfix::classifyDirection(Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(0, 1, 0), c) ==
        mapfix::EdgeDirection::kHorizontal);
  CHECK(mapfix::classifyDirection(Vec3(1, 1, 1), Vec3(1, 1, 1), kUpZ, c) == mapfix::EdgeDirection::kOblique);
}

TEST_CASE("line model: a building's vertical corners are Left/Right lines with Top/Bottom corners") {
  // A z-up box building; its south facade (y = 0, normal -y) seen from the south: x runs right.
  mapfix::test::TestScene s;
  s.box(Vec3(0, 0, 0), Vec3(10, 6, 20));
  s.deriveEdges(kUpZ);
  REQUIRE(s.edges.size() == 12);
  int vertical = 0, horizontal = 0;
  for (const mapfix::ModelEdge& e : s.edges) {
    if (e.direction == mapfix::EdgeDirection::kVertical) {
      ++vertical;
      CHECK(e.p_model[0].z() == doctest::Approx(20));  // top first
      // A convex corner borders one facade on its left and the other on its right.
      CHECK(e.side == mapfix::LineSide::kMixed);
      // Per face: the south facade's west edge (x = 0) is its Left line.
      for (int i = 0; i < 2; ++i) {
        if (e.normal[i].y() < -0.5) {
          const mapfix::LineSide side = mapfix::faceSide(e.direction, e.inward[i], e.normal[i], kUpZ);
          CHECK(side == (e.p_model[0].x() < 5 ? mapfix::LineSide::kLeft : mapfix::LineSide::kRight));
        }
      }
    } else {
      ++horizontal;
      CHECK(e.direction == mapfix::EdgeDirection::kHorizontal);
      // The wall below a roof edge makes it a Top line (the roof is level: it has no say).
      CHECK(e.side == (e.p_model[0].z() > 10 ? mapfix::LineSide::kTop : mapfix::LineSide::kBottom));
    }
  }
  CHECK(vertical == 4);
  CHECK(horizontal == 8);
}

TEST_CASE("line model: a single facade's outline gets Left/Right lines and corners") {
  mapfix::test::TestScene s;
  // One wall in the plane y = 0, facing -y, counter-clockwise seen from y < 0.
  const auto a = s.vertex(Vec3(0, 0, 0)), b = s.vertex(Vec3(4, 0, 0));
  const auto c = s.vertex(Vec3(4, 0, 3)), d = s.vertex(Vec3(0, 0, 3));
  s.quad(a, b, c, d);
  s.deriveEdges(kUpZ);
  REQUIRE(s.edges.size() == 4);
  for (const mapfix::ModelEdge& e : s.edges) {
    if (e.direction == mapfix::EdgeDirection::kVertical) {
      const bool west = e.p_model[0].x() < 2;
      CHECK(e.side == (west ? mapfix::LineSide::kLeft : mapfix::LineSide::kRight));
      CHECK(e.corner[0] == (west ? mapfix::ModelCorner::kTopLeft : mapfix::ModelCorner::kTopRight));
      CHECK(e.corner[1] == (west ? mapfix::ModelCorner::kBottomLeft : mapfix::ModelCorner::kBottomRight));
    } else {
      const bool top = e.p_model[0].z() > 1;
      CHECK(e.side == (top ? mapfix::LineSide::kTop : mapfix::LineSide::kBottom));
      CHECK(e.corner[0] == mapfix::ModelCorner::kNone);
    }
  }
}

TEST_CASE("line model: side merging") {
  using mapfix::LineSide;
  CHECK(mapfix::mergeSides(LineSide::kNone, LineSide::kLeft) == LineSide::kLeft);
  CHECK(mapfix::mergeSides(LineSide::kLeft, LineSide::kLeft) == LineSide::kLeft);
  CHECK(mapfix::mergeSides(LineSide::kLeft, LineSide::kRight) == LineSide::kMixed);
  CHECK(mapfix::mergeSides(LineSide::kTop, LineSide::kNone) == LineSide::kTop);
}
