#include <cmath>
#include <cstdint>
#include <vector>

#include "alloc_counter.hpp"
#include "mapfix/locate/query_builder.hpp"
#include "mapfix/locate/vertical_lines.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

LineSegment segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  LineSegment s;
  s.p0 = a;
  s.p1 = b;
  s.direction = (b - a).normalized();
  s.centroid = 0.5 * (a + b);
  s.support = int((b - a).norm());
  return s;
}

struct Fixture {
  Camera camera;
  std::vector<unsigned char> memory;
  Arena arena;
  VerticalLineExtractor extractor;
  std::vector<QueryLine> storage = std::vector<QueryLine>(64);
  ExternalVector<QueryLine> lines;
  Fixture() {
    Intrinsics k;  // f = 400 px, 640 x 480, as the rooms evaluation
    k.fx = k.fy = 400;
    k.cx = 319.5, k.cy = 239.5;
    k.width = 640, k.height = 480;
    camera = Camera(k);
    VerticalLineConfig config;
    memory.assign(VerticalLineExtractor::arenaBytes(config), 0);
    arena = Arena(memory.data(), memory.size());
    REQUIRE(ok(extractor.init(config, &arena)));
    lines.bind(Span<QueryLine>(storage.data(), storage.size()));
  }
  // The pixel of a level-frame point (north, east, down) for camera_R_level.
  Eigen::Vector2d pixel(const Eigen::Matrix3d& camera_R_level, const Eigen::Vector3d& p_level) const {
    Eigen::Vector2d uv;
    REQUIRE(camera.project(camera_R_level * p_level, &uv));
    return uv;
  }
  std::size_t run(const std::vector<LineSegment>& segments, const Eigen::Matrix3d& camera_R_level,
                  std::size_t scanned_from = SIZE_MAX) {
    lines.clear();
    CHECK(ok(extractor.addFrame(Span<const LineSegment>(segments.data(), segments.size()), camera,
                                camera_R_level, 0, ViewKind::kPanorama, &lines, scanned_from)));
    return lines.size();
  }
};

const Eigen::Matrix3d kLevel = cameraRLevelFromGravity(Eigen::Vector3d(0, 1, 0));

}  // namespace

TEST_CASE("vertical lines: a plumb segment is kept in both classes, a leaning one is refused") {
  Fixture f;
  REQUIRE(f.run({segment({100, 50}, {100, 400})}, kLevel) == 2);
  CHECK(f.lines[0].side != f.lines[1].side);
  CHECK(f.lines[0].top_view.y() < f.lines[0].bottom_view.y());
  CHECK(std::abs(f.lines[0].top_view.x() - f.lines[0].bottom_view.x()) < 1e-9);
  CHECK(f.run({segment({100, 50}, {130, 400})}, kLevel) == 0);  // 4.9 deg off plumb
  CHECK(f.run({segment({100, 400}, {100, 50})}, kLevel) == 2);  // either direction
}

TEST_CASE("vertical lines: collinear pieces are one line, distinct azimuths stay apart") {
  Fixture f;
  REQUIRE(f.run({segment({100, 215}, {100, 400}), segment({100, 50}, {100, 200})}, kLevel) == 2);
  CHECK(f.lines[0].top_px.y() == doctest::Approx(50));
  CHECK(f.lines[0].bottom_px.y() == doctest::Approx(400));
  // 0.3 tan-elevation units apart vertically: two lines (2 classes each).
  CHECK(f.run({segment({100, 300}, {100, 400}), segment({100, 50}, {100, 170})}, kLevel) == 4);
  CHECK(f.run({segment({100, 50}, {100, 400}), segment({130, 50}, {130, 400})}, kLevel) == 4);
}

TEST_CASE("vertical lines: an arm at an end gives the class") {
  Fixture f;
  // Top edge running right from the top end: a face on the right, a Left line.
  REQUIRE(f.run({segment({100, 50}, {100, 400}), segment({101, 51}, {220, 60})}, kLevel) == 1);
  CHECK(f.lines[0].side == VlfSide::kLeft);
  REQUIRE(f.run({segment({100, 50}, {100, 400}), segment({-10, 380}, {99, 399})}, kLevel) == 1);
  CHECK(f.lines[0].side == VlfSide::kRight);
  // Arms on both sides (a fold seen between two faces): both classes.
  CHECK(f.run({segment({100, 50}, {100, 400}), segment({101, 51}, {220, 60}), segment({-10, 40}, {99, 50})},
              kLevel) == 2);
}

TEST_CASE("vertical lines: an end a plumb-scan segment sets has no arms") {
  Fixture f;
  const LineSegment arm = segment({101, 51}, {220, 60});  // runs right from (100, 50)
  // The vertical as an image segment: its top end with the arm is a corner, one class.
  REQUIRE(f.run({segment({100, 50}, {100, 400}), arm}, kLevel) == 1);
  CHECK(f.lines[0].corner_ends == kTopCorner);
  // The same vertical from the scan (index 1 >= scanned_from 1): the end is where a step faded,
  // so the arm there gives neither a class nor a corner.
  REQUIRE(f.run({arm, segment({100, 50}, {100, 400})}, kLevel, 1) == 2);
  CHECK(f.lines[0].corner_ends == 0);
  // A scan segment extending an image segment downward: the top end stays the image's (a corner),
  // the bottom end is the scan's.
  REQUIRE(f.run({segment({100, 50}, {100, 200}), arm, segment({100, 190}, {100, 400}),
                 segment({-10, 380}, {99, 399})},
                kLevel, 2) == 1);
  CHECK(f.lines[0].corner_ends == kTopCorner);
  CHECK(f.lines[0].bottom_px.y() == doctest::Approx(400));
}

TEST_CASE("vertical lines: with continued_end_px an arm where the edge goes on is not counted") {
  Fixture f;
  VerticalLineConfig config;
  config.continued_end_px = 10;
  std::vector<unsigned char> memory(VerticalLineExtractor::arenaBytes(config));
  Arena arena(memory.data(), memory.size());
  VerticalLineExtractor extractor;
  REQUIRE(ok(extractor.init(config, &arena)));
  // A silhouette at x = 100 (face on the left, grey 100) whose top segment ends at y = 50 where a
  // background line runs right from it; above, the silhouette goes on against a background of 110.
  std::vector<std::uint8_t> pixels(640 * 480);
  const auto paint = [&](int continued) {
    for (int y = 0; y < 480; ++y)
      for (int x = 0; x < 640; ++x)
        pixels[std::size_t(y * 640 + x)] = std::uint8_t(x < 100 ? 100 : y < 50 ? continued : 160);
  };
  const std::vector<LineSegment> segments = {segment({100, 50}, {100, 400}), segment({101, 51}, {220, 60})};
  const auto run = [&](ConstImageU8 image) {
    f.lines.clear();
    REQUIRE(ok(extractor.addFrame(Span<const LineSegment>(segments.data(), segments.size()), f.camera, kLevel, 0,
                                  ViewKind::kPanorama, &f.lines, SIZE_MAX, image)));
    return f.lines.size();
  };
  const ConstImageU8 image(pixels.data(), 640, 480);
  paint(110);
  REQUIRE(run(ConstImageU8()) == 1);  // without the image: the arm classes it (the wrong face)
  CHECK(f.lines[0].side == VlfSide::kLeft);
  std::size_t count = 0, allocations = 0;
  {
    test::AllocationScope scope;
    count = run(image);
    allocations = scope.count();
  }
  CHECK(allocations == 0);
  REQUIRE(count == 2);  // the edge goes on above: a T-junction, both classes, no corner
  CHECK(f.lines[0].corner_ends == 0);
  paint(100);  // above the end the left face's grey: nothing goes on, the arm is a corner's
  REQUIRE(run(image) == 1);
  CHECK(f.lines[0].corner_ends == kTopCorner);
}

TEST_CASE("vertical lines: only ends with an arm are corners (cut ends are no control points)") {
  Fixture f;
  REQUIRE(f.run({segment({100, 50}, {100, 400})}, kLevel) == 2);  // no arms: both ends cut
  CHECK(f.lines[0].corner_ends == 0);
  CHECK(f.lines[1].corner_ends == 0);
  REQUIRE(f.run({segment({100, 50}, {100, 400}), segment({101, 51}, {220, 60})}, kLevel) == 1);
  CHECK(f.lines[0].corner_ends == kTopCorner);
  REQUIRE(f.run({segment({100, 50}, {100, 400}), segment({-10, 380}, {99, 399})}, kLevel) == 1);
  CHECK(f.lines[0].corner_ends == kBottomCorner);
  // Without classification the ends are still told apart (the class is not, both are emitted).
  Fixture g;
  VerticalLineConfig config;
  config.classify = false;
  g.memory.assign(VerticalLineExtractor::arenaBytes(config), 0);
  g.arena = Arena(g.memory.data(), g.memory.size());
  REQUIRE(ok(g.extractor.init(config, &g.arena)));
  REQUIRE(
      g.run({segment({100, 50}, {100, 400}), segment({101, 51}, {220, 60}), segment({-10, 380}, {99, 399})},
            kLevel) == 2);
  CHECK(g.lines[0].corner_ends == (kTopCorner | kBottomCorner));
  CHECK(g.lines[1].corner_ends == (kTopCorner | kBottomCorner));
  // Corner-paired features keep the default: both ends are corners.
  CHECK(QueryLine().corner_ends == (kTopCorner | kBottomCorner));
}

TEST_CASE("vertical lines: with the camera rolled and pitched, plumb lines follow the vanishing point") {
  Fixture f;
  const Eigen::Vector3d gravity_camera =
      (Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()) *
       Eigen::Vector3d(0, 1, 0));
  const Eigen::Matrix3d camera_R_level = cameraRLevelFromGravity(gravity_camera);
  // A world-vertical line 6 m north, 1 m east, from 1 m above to 1.5 m below the camera.
  const Eigen::Vector2d top = f.pixel(camera_R_level, {6, 1, -1}),
                        bottom = f.pixel(camera_R_level, {6, 1, 1.5});
  REQUIRE(f.run({segment(top, bottom)}, camera_R_level) == 2);
  CHECK(std::abs(f.lines[0].top_view.x() - f.lines[0].bottom_view.x()) < 1e-6);
  // The same pixels' image column is not plumb for this camera (the 10-degree image test would pass it).
  CHECK(f.run({segment(top, Eigen::Vector2d(top.x(), bottom.y()))}, camera_R_level) == 0);
  // A floor line 0.5 m to the side of the point below the camera, running away from it.
  const Eigen::Vector2d near = f.pixel(camera_R_level, {2, 0.5, 1.5}),
                        far = f.pixel(camera_R_level, {6, 0.5, 1.5});
  CHECK(f.run({segment(near, far)}, camera_R_level) == 0);
}

TEST_CASE("vertical lines: border_px drops lines the frame cuts") {
  Fixture f;
  CHECK(f.run({segment({100, 0.5}, {100, 300})}, kLevel) == 2);  // kept by default
  VerticalLineConfig config;
  config.border_px = 3.0;
  Arena arena(f.memory.data(), f.memory.size());
  REQUIRE(ok(f.extractor.init(config, &arena)));
  CHECK(f.run({segment({100, 0.5}, {100, 300})}, kLevel) == 0);
  CHECK(f.run({segment({100, 200}, {100, 478})}, kLevel) == 0);
  CHECK(f.run({segment({100, 10}, {100, 300})}, kLevel) == 2);
}

TEST_CASE("vertical lines: no allocation per frame") {
  Fixture f;
  std::vector<LineSegment> segments;
  for (int i = 0; i < 30; ++i) segments.push_back(segment({10.0 + 20 * i, 30}, {10.0 + 20 * i, 450}));
  (void)f.run(segments, kLevel);
  mapfix::test::AllocationScope scope;
  f.lines.clear();
  const Status st = f.extractor.addFrame(Span<const LineSegment>(segments.data(), segments.size()), f.camera,
                                         kLevel, 0, ViewKind::kPanorama, &f.lines);
  const std::size_t allocations = scope.count();
  CHECK(allocations == 0);
  CHECK(ok(st));
  CHECK(f.lines.size() == 60);  // 30 lines x 2 classes
}
