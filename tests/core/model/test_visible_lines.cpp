#include <cmath>
#include <vector>

#include "alloc_counter.hpp"
#include "mapfix/model/visible_lines.hpp"
#include "mapfix_test.hpp"
#include "scene_fixture.hpp"

namespace {

using mapfix::VisibleSegment;
using Vec3 = Eigen::Vector3d;

const Vec3 kUp(0, -1, 0);  // camera y points down; the tests' model frame is the camera frame

mapfix::Camera testCamera() { return mapfix::test::vgaCamera(); }

struct Fixture : mapfix::test::LinesFixture<256> {
  explicit Fixture(mapfix::VisibleLinesConfig config = {}) : LinesFixture(config, kUp) {}
  void run(const mapfix::test::TestScene& scene, const mapfix::Pose& pose = mapfix::Pose::identity()) {
    REQUIRE(lines.compute(scene.view(), pose, &out) == mapfix::Status::kOk);
  }
};

// Every output end point is the image of its 3D point, in front of the camera, inside the image.
void checkConsistent(const Fixture& f, const mapfix::Pose& pose = mapfix::Pose::identity()) {
  const mapfix::Camera camera = testCamera();
  for (const VisibleSegment& s : f.out) {
    for (int i = 0; i < 2; ++i) {
      const Vec3 p = pose.apply(s.p_model[i]);
      CHECK(p.z() >= 0.01 - 1e-12);
      Eigen::Vector2d uv;
      REQUIRE(camera.project(p, &uv));
      CHECK((uv - s.uv[i]).norm() < 1e-6);
      CHECK(s.uv[i].x() >= -0.5 - 1e-6);
      CHECK(s.uv[i].x() <= 639.5 + 1e-6);
      CHECK(s.uv[i].y() >= -0.5 - 1e-6);
      CHECK(s.uv[i].y() <= 479.5 + 1e-6);
    }
  }
}

mapfix::test::TestScene wall(double z) {
  mapfix::test::TestScene s;
  // Facing the camera (normal -z): counter-clockwise seen from z < wall.
  const auto a = s.vertex(Vec3(-2, -1.5, z)), b = s.vertex(Vec3(-2, 1.5, z));
  const auto c = s.vertex(Vec3(2, 1.5, z)), d = s.vertex(Vec3(2, -1.5, z));
  s.quad(a, b, c, d);
  return s;
}

}  // namespace

TEST_CASE("visible lines: an edge wholly behind the camera produces nothing") {
  mapfix::test::TestScene s;
  s.freeSegment(Vec3(-1, 0.2, -5), Vec3(1, 0.2, -1));
  Fixture f;
  f.run(s);
  CHECK(f.out.size() == 0);
}

TEST_CASE("visible lines: an edge crossing the camera plane is clipped in 3D before projection") {
  mapfix::test::TestScene s;
  // Projecting the end behind the camera (z = -5) naively would put it at u = 420, mirrored
  // (seed 5.6.2); clipped, the visible part ends where the line leaves the image.
  s.freeSegment(Vec3(-1, 0.5, -5), Vec3(1, 0.5, 5));
  Fixture f;
  f.run(s);
  REQUIRE(f.out.size() == 1);
  checkConsistent(f);
  const VisibleSegment& seg = f.out[0];
  CHECK(seg.uv[1].x() == doctest::Approx(420).epsilon(1e-9));  // the far end (1, 0.5, 5)
  CHECK(seg.uv[1].y() == doctest::Approx(290).epsilon(1e-9));
  // The near end is on the image border, not at the mirrored image of the end behind.
  CHECK((std::abs(seg.uv[0].x() - 639.5) < 1e-6 || std::abs(seg.uv[0].y() - 479.5) < 1e-6));
}

TEST_CASE("visible lines: an edge leaving the frustum ends exactly on the image border") {
  mapfix::test::TestScene s;
  s.freeSegment(Vec3(-10, 0, 5), Vec3(10, 0, 5));
  Fixture f;
  f.run(s);
  REQUIRE(f.out.size() == 1);
  checkConsistent(f);
  CHECK(f.out[0].uv[0].x() == doctest::Approx(-0.5));
  CHECK(f.out[0].uv[1].x() == doctest::Approx(639.5));
  // Exact 3D end points: x = (u - cx) z / f on the model line.
  CHECK(f.out[0].p_model[0].x() == doctest::Approx(-320.5 * 5 / 500.0));
  CHECK(f.out[0].p_model[1].x() == doctest::Approx(319.5 * 5 / 500.0));
}

TEST_CASE("visible lines: an edge hidden by a face in front is split into its visible pieces") {
  mapfix::test::TestScene s = wall(5);
  s.box(Vec3(-0.5, 0.5, 3), Vec3(0.5, 2.0, 3.5));  // covers the middle of the wall's bottom edge
  s.deriveEdges(kUp);
  Fixture f;
  f.run(s);
  checkConsistent(f);
  // The wall's bottom edge (y = 1.5, v = 390) from u = 120 to 520 loses u in [236.7, 403.3],
  // the box's front face (x = +-0.5 at z = 3).
  std::vector<std::pair<double, double>> bottom;
  for (const VisibleSegment& seg : f.out) {
    if (std::abs(seg.p_model[0].z() - 5) < 1e-9 && std::abs(seg.p_model[0].y() - 1.5) < 1e-9 &&
        std::abs(seg.p_model[1].y() - 1.5) < 1e-9) {
      bottom.emplace_back(std::min(seg.uv[0].x(), seg.uv[1].x()), std::max(seg.uv[0].x(), seg.uv[1].x()));
    }
  }
  REQUIRE(bottom.size() == 2);
  std::sort(bottom.begin(), bottom.end());
  CHECK(bottom[0].first == doctest::Approx(120).epsilon(1e-6));
  CHECK(std::abs(bottom[0].second - 236.67) < 3.0);  // within a depth-buffer pixel (scale 0.5)
  CHECK(std::abs(bottom[1].first - 403.33) < 3.0);
  CHECK(bottom[1].second == doctest::Approx(520).epsilon(1e-6));
  // The wall's top edge is not occluded at all: one piece, full length.
  int top_pieces = 0;
  for (const VisibleSegment& seg : f.out) {
    if (std::abs(seg.p_model[0].y() + 1.5) < 1e-9 && std::abs(seg.p_model[1].y() + 1.5) < 1e-9) {
      ++top_pieces;
      CHECK(std::abs(seg.uv[1].x() - seg.uv[0].x()) == doctest::Approx(400));
    }
  }
  CHECK(top_pieces == 1);
}

TEST_CASE("visible lines: a box seen face-on shows its four front edges, classified in the image") {
  mapfix::test::TestScene s;
  s.box(Vec3(-1, -1, 4), Vec3(1, 1, 6));
  s.deriveEdges(kUp);
  REQUIRE(s.edges.size() == 12);
  Fixture f;
  f.run(s);
  checkConsistent(f);
  REQUIRE(f.out.size() == 4);  // the back face's edges and the receding ones are hidden
  int left = 0, right = 0, top = 0, bottom = 0;
  for (const VisibleSegment& seg : f.out) {
    CHECK(seg.p_model[0].z() == doctest::Approx(4));
    if (seg.direction == mapfix::EdgeDirection::kVertical) {
      CHECK(seg.p_model[0].y() == doctest::Approx(-1));  // top end first
      if (seg.side == mapfix::LineSide::kLeft) {
        ++left;
        CHECK(seg.uv[0].x() < 320);
      }
      if (seg.side == mapfix::LineSide::kRight) {
        ++right;
        CHECK(seg.uv[0].x() > 320);
      }
    } else {
      REQUIRE(seg.direction == mapfix::EdgeDirection::kHorizontal);
      if (seg.side == mapfix::LineSide::kTop) {
        ++top;
        CHECK(seg.uv[0].y() < 240);
      }
      if (seg.side == mapfix::LineSide::kBottom) {
        ++bottom;
        CHECK(seg.uv[0].y() > 240);
      }
    }
  }
  CHECK(left == 1);
  CHECK(right == 1);
  CHECK(top == 1);
  CHECK(bottom == 1);
}

TEST_CASE("visible lines: the camera inside a box sees the walls around it, nothing mirrored") {
  mapfix::test::TestScene s;
  s.box(Vec3(-3, -2, -3), Vec3(3, 2, 10));  // a corridor-like room around the camera
  s.deriveEdges(kUp);
  mapfix::VisibleLinesConfig config;
  config.require_front_face = false;  // seen from inside, every face turns its back
  Fixture f(config);
  f.run(s);
  checkConsistent(f);
  // Looking along +z: the far wall's 4 edges and the 4 receding edges towards it.
  CHECK(f.out.size() == 8);
  for (const VisibleSegment& seg : f.out) {
    CHECK(seg.p_model[0].z() > 0);
    CHECK(seg.p_model[1].z() > 0);
  }
}

TEST_CASE("visible lines: compute() allocates nothing") {
  mapfix::test::TestScene s = wall(5);
  s.box(Vec3(-0.5, 0.5, 3), Vec3(0.5, 2.0, 3.5));
  s.box(Vec3(-1, -1, 8), Vec3(1, 1, 9));
  s.deriveEdges(kUp);
  Fixture f;
  const mapfix::SceneView view = s.view();
  const mapfix::Pose pose(Eigen::Matrix3d::Identity(), Vec3(0.1, 0, 0.5));
  std::size_t allocations = 0;
  mapfix::Status status;
  {
    mapfix::test::AllocationScope scope;
    status = f.lines.compute(view, pose, &f.out);
    status = f.lines.compute(view, pose, &f.out);
    allocations = scope.count();
  }
  CHECK(status == mapfix::Status::kOk);
  CHECK(allocations == 0);
  CHECK(f.out.size() > 8);
}

TEST_CASE("visible lines: a full output reports kCapacityExceeded and keeps what fits") {
  mapfix::test::TestScene s;
  s.box(Vec3(-1, -1, 4), Vec3(1, 1, 6));
  s.deriveEdges(kUp);
  Fixture f;
  mapfix::FixedVector<VisibleSegment, 2> small;
  CHECK(f.lines.compute(s.view(), mapfix::Pose::identity(), &small) == mapfix::Status::kCapacityExceeded);
  CHECK(small.size() == 2);
}

TEST_CASE("visible lines: init refuses bad configurations") {
  mapfix::VisibleLinesConfig config;
  config.depth_scale = 0;
  std::vector<unsigned char> memory(1 << 20);
  mapfix::Arena arena(memory.data(), memory.size());
  mapfix::VisibleLines lines;
  CHECK(lines.init(testCamera(), config, &arena) == mapfix::Status::kInvalidArgument);
  config.depth_scale = 1;
  mapfix::Arena tiny(memory.data(), 100);
  CHECK(lines.init(testCamera(), config, &tiny) == mapfix::Status::kCapacityExceeded);
  mapfix::FixedVector<VisibleSegment, 4> out;
  mapfix::test::TestScene s;
  CHECK(lines.compute(s.view(), mapfix::Pose::identity(), &out) == mapfix::Status::kInvalidArgument);
}
