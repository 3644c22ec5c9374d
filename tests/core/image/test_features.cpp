// Segments, corners and Vertical/Horizontal Line Features on hand-made images.
#include <cmath>
#include <vector>

#include "image_test_support.hpp"
#include "mapfix/image/line_features.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;
using mapfix::test::ExtractorFixture;
using mapfix::test::GreyImage;
using mapfix::test::Polygon;

namespace {

constexpr double kPi = 3.14159265358979323846;

// The segment whose both ends lie within tol of a and b (either order), or nullptr.
const LineSegment* findSegment(Span<const LineSegment> segments, Eigen::Vector2d a, Eigen::Vector2d b, double tol) {
  for (const LineSegment& s : segments)
    if (((s.p0 - a).norm() < tol && (s.p1 - b).norm() < tol) || ((s.p0 - b).norm() < tol && (s.p1 - a).norm() < tol))
      return &s;
  return nullptr;
}

int countCorners(Span<const Corner> corners, CornerType type, Eigen::Vector2d at, double tol) {
  int n = 0;
  for (const Corner& c : corners) n += c.type == type && (c.point - at).norm() < tol;
  return n;
}

const LineFeature* findFeature(Span<const LineFeature> features, LineFeatureKind kind, Eigen::Vector2d p0,
                               Eigen::Vector2d p1, double tol) {
  for (const LineFeature& f : features)
    if (f.kind == kind && (f.p0 - p0).norm() < tol && (f.p1 - p1).norm() < tol) return &f;
  return nullptr;
}

GreyImage rectangleImage(mapfix::test::RenderOptions o = {}) {
  return mapfix::test::renderPolygons(100, 80, {mapfix::test::rectangle(20.5, 15.5, 80.5, 65.5, 200)}, o);
}

}  // namespace

TEST_CASE("rectangle: four segments, four classified corners, two vertical and two horizontal features") {
  const GreyImage img = rectangleImage();
  ExtractorFixture fx(img.width, img.height);
  REQUIRE(fx.init_status == Status::kOk);
  REQUIRE(fx.extractor.extract(img.view()) == Status::kOk);
  const Eigen::Vector2d tl(20.5, 15.5), tr(80.5, 15.5), bl(20.5, 65.5), br(80.5, 65.5);
  CHECK(fx.extractor.segments().size() == 4);
  for (auto [a, b] : {std::pair{tl, tr}, std::pair{tr, br}, std::pair{br, bl}, std::pair{bl, tl}}) {
    const LineSegment* s = findSegment(fx.extractor.segments(), a, b, 1.0);
    REQUIRE(s != nullptr);
    CHECK(s->sigma_px < 0.2);
    CHECK(std::abs(std::abs(s->direction.dot((b - a).normalized())) - 1.0) < 1e-4);
  }
  CHECK(fx.extractor.corners().size() == 4);
  CHECK(countCorners(fx.extractor.corners(), CornerType::kTopLeft, tl, 1.0) == 1);
  CHECK(countCorners(fx.extractor.corners(), CornerType::kTopRight, tr, 1.0) == 1);
  CHECK(countCorners(fx.extractor.corners(), CornerType::kBottomLeft, bl, 1.0) == 1);
  CHECK(countCorners(fx.extractor.corners(), CornerType::kBottomRight, br, 1.0) == 1);
  CHECK(fx.extractor.features().size() == 4);
  CHECK(findFeature(fx.extractor.features(), LineFeatureKind::kLeftVertical, tl, bl, 1.0) != nullptr);
  CHECK(findFeature(fx.extractor.features(), LineFeatureKind::kRightVertical, tr, br, 1.0) != nullptr);
  CHECK(findFeature(fx.extractor.features(), LineFeatureKind::kTopHorizontal, tl, tr, 1.0) != nullptr);
  CHECK(findFeature(fx.extractor.features(), LineFeatureKind::kBottomHorizontal, bl, br, 1.0) != nullptr);
}

TEST_CASE("rotated rectangle: sub-pixel segments; features only within the slope tolerance") {
  for (double deg : {5.0, 20.0}) {
    CAPTURE(deg);
    const double a = deg * kPi / 180.0;
    const Polygon poly = mapfix::test::rotatedRectangle({64.0, 50.0}, 35.0, 25.0, a, 190);
    const GreyImage img = mapfix::test::renderPolygons(128, 100, {poly}, {});
    ExtractorFixture fx(img.width, img.height);
    REQUIRE(fx.extractor.extract(img.view()) == Status::kOk);
    CHECK(fx.extractor.segments().size() == 4);
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d p = poly.vertices[std::size_t(i)], q = poly.vertices[std::size_t((i + 1) % 4)];
      const LineSegment* s = findSegment(fx.extractor.segments(), p, q, 1.5);
      REQUIRE(s != nullptr);
      const double err_deg = std::acos(std::min(1.0, std::abs(s->direction.dot((q - p).normalized())))) * 180.0 / kPi;
      CHECK(err_deg < 0.3);
    }
    CHECK(fx.extractor.corners().size() == 4);
    // 5 deg is inside the 10 deg tolerance: all four features; 20 deg is outside: none.
    CHECK(fx.extractor.features().size() == (deg < 10.0 ? 4u : 0u));
  }
}

TEST_CASE("T-junction: the stem's end makes two corners on the bar") {
  // A bright bar across the top, a bright stem hanging from it: the lower edge of the bar is cut by
  // the stem; the stem's sides end on it.
  GreyImage img = mapfix::test::renderPolygons(
      120, 100, {mapfix::test::rectangle(10.5, 10.5, 110.5, 40.5, 200), mapfix::test::rectangle(50.5, 40.5, 80.5, 90.5, 200)},
      {});
  ExtractorFixture fx(img.width, img.height);
  REQUIRE(fx.extractor.extract(img.view()) == Status::kOk);
  // The concave corners where the stem meets the bar's lower edge: at (50.5, 40.5) the arms run
  // left (bar) and down (stem): it opens down-left = Top Right; at (80.5, 40.5) Top Left.
  CHECK(countCorners(fx.extractor.corners(), CornerType::kTopRight, {50.5, 40.5}, 1.5) == 1);
  CHECK(countCorners(fx.extractor.corners(), CornerType::kTopLeft, {80.5, 40.5}, 1.5) == 1);
  // The bar's outer sides are features. The stem's sides are not: their top corners are concave
  // (Top Right over a Bottom Left on the stem's left side), which no seed combination joins, and the
  // bar's lower edge is cut by the stem, so no Bottom Horizontal Line spans it.
  CHECK(findFeature(fx.extractor.features(), LineFeatureKind::kLeftVertical, {10.5, 10.5}, {10.5, 40.5}, 1.5) != nullptr);
  CHECK(findFeature(fx.extractor.features(), LineFeatureKind::kRightVertical, {110.5, 10.5}, {110.5, 40.5}, 1.5) != nullptr);
  CHECK(findFeature(fx.extractor.features(), LineFeatureKind::kTopHorizontal, {10.5, 10.5}, {110.5, 10.5}, 1.5) != nullptr);
  CHECK(findFeature(fx.extractor.features(), LineFeatureKind::kBottomHorizontal, {50.5, 90.5}, {80.5, 90.5}, 1.5) != nullptr);
  CHECK(fx.extractor.features().size() == 4);
  CHECK(findSegment(fx.extractor.segments(), {10.5, 10.5}, {110.5, 10.5}, 1.5) != nullptr);
}

TEST_CASE("degenerate frames: nothing found, nothing written out of bounds") {
  for (std::uint8_t v : {std::uint8_t(0), std::uint8_t(255)}) {
    GreyImage img(64, 48, v);
    ExtractorFixture fx(64, 48);
    REQUIRE(fx.extractor.extract(img.view()) == Status::kOk);
    CHECK(fx.extractor.segments().empty());
    CHECK(fx.extractor.corners().empty());
    CHECK(fx.extractor.features().empty());
  }
  GreyImage one(1, 1, 7);
  ExtractorFixture fx1(1, 1);
  REQUIRE(fx1.init_status == Status::kOk);
  CHECK(fx1.extractor.extract(one.view()) == Status::kOk);
  CHECK(fx1.extractor.segments().empty());
  mapfix::test::RenderOptions noise;
  noise.background = 128;
  noise.noise_sigma = 25.0;
  const GreyImage noisy = mapfix::test::renderPolygons(96, 64, {}, noise);
  ExtractorFixture fxn(96, 64);
  REQUIRE(fxn.extractor.extract(noisy.view()) == Status::kOk);
  CHECK(fxn.extractor.edges().edgeCount() > 1000);  // the noise does make edges ...
  CHECK(fxn.extractor.features().empty());          // ... but no features
  for (const LineSegment& s : fxn.extractor.segments()) CHECK(s.length() < 30.0);  // only short chance alignments
}

TEST_CASE("capacities: overflow is reported and the results stay within them") {
  LineFeatureConfig c;
  c.segments.max_segments = 2;
  c.corners.max_corners = 1;
  const GreyImage img = rectangleImage();
  ExtractorFixture fx(img.width, img.height, c);
  REQUIRE(fx.init_status == Status::kOk);
  CHECK(fx.extractor.extract(img.view()) == Status::kCapacityExceeded);
  CHECK(fx.extractor.segments().size() == 2);
  CHECK(fx.extractor.corners().size() <= 1);
  GreyImage other(99, 80, 0);
  CHECK(fx.extractor.extract(other.view()) == Status::kInvalidArgument);
}

// The corner grid's item capacity: segments whose cells do not fit are left out of the grid (reported),
// the rest still meet; never an item past the capacity.
TEST_CASE("capacities: a corner grid too small for every segment's cells") {
  const GreyImage img = rectangleImage();
  ExtractorFixture full(img.width, img.height);
  REQUIRE(full.extractor.extract(img.view()) == Status::kOk);
  REQUIRE(full.extractor.corners().size() == 4);
  LineFeatureConfig c;
  c.corners.max_grid_items = 12;  // a side of the rectangle crosses about 5 cells of 16 px
  ExtractorFixture small(img.width, img.height, c);
  REQUIRE(small.init_status == Status::kOk);
  CHECK(small.extractor.extract(img.view()) == Status::kCapacityExceeded);
  CHECK(small.extractor.segments().size() == 4);
  CHECK(small.extractor.corners().size() > 0);
  CHECK(small.extractor.corners().size() < 4);
}

TEST_CASE("gravity: a rolled camera's verticals are found through the vertical vanishing point") {
  // The rectangle rotated by 20 deg is what a camera rolled by -20 deg sees of an upright one.
  const double roll = 20.0 * kPi / 180.0;
  const Polygon poly = mapfix::test::rotatedRectangle({64.0, 50.0}, 25.0, 35.0, roll, 190);
  const GreyImage img = mapfix::test::renderPolygons(128, 100, {poly}, {});
  ExtractorFixture fx(img.width, img.height);
  REQUIRE(fx.extractor.extract(img.view()) == Status::kOk);
  CHECK(fx.extractor.features().empty());  // image-axis vertical: 20 deg is out of tolerance
  Intrinsics k;
  k.fx = k.fy = 100.0;
  k.cx = 64.0;
  k.cy = 50.0;
  k.width = 128;
  k.height = 100;
  // Gravity in the camera frame: image "down" turned by the roll (y down, so +roll turns x into y).
  const Eigen::Vector3d g(-std::sin(roll), std::cos(roll), 0.0);
  const VerticalReference vertical = VerticalReference::fromGravity(g, k);
  CHECK((vertical.down({10.0, 10.0}) - Eigen::Vector2d(-std::sin(roll), std::cos(roll))).norm() < 1e-12);
  REQUIRE(fx.extractor.extract(img.view(), vertical) == Status::kOk);
  int left = 0, right = 0, top = 0, bottom = 0;
  for (const LineFeature& f : fx.extractor.features()) {
    left += f.kind == LineFeatureKind::kLeftVertical;
    right += f.kind == LineFeatureKind::kRightVertical;
    top += f.kind == LineFeatureKind::kTopHorizontal;
    bottom += f.kind == LineFeatureKind::kBottomHorizontal;
    if (isVertical(f.kind)) CHECK(std::abs(f.direction.dot(vertical.down(0.5 * (f.p0 + f.p1)))) > 0.999);
  }
  CHECK(left == 1);
  CHECK(right == 1);
  CHECK(top == 1);
  CHECK(bottom == 1);
}

TEST_CASE("gravity: a pitched camera's local vertical converges to the nadir") {
  Intrinsics k;
  k.fx = k.fy = 500.0;
  k.cx = 320.0;
  k.cy = 240.0;
  const double pitch = 30.0 * kPi / 180.0;  // looking down: gravity gains a +z (forward) component
  const VerticalReference v = VerticalReference::fromGravity({0.0, std::cos(pitch), std::sin(pitch)}, k);
  const Eigen::Vector2d nadir(320.0, 240.0 + 500.0 / std::tan(pitch));
  for (Eigen::Vector2d p : {Eigen::Vector2d(0, 0), Eigen::Vector2d(640, 100), Eigen::Vector2d(320, 400)}) {
    CHECK((v.down(p) - (nadir - p).normalized()).norm() < 1e-9);
  }
  CHECK((VerticalReference().down({5, 5}) - Eigen::Vector2d(0, 1)).norm() == 0.0);
}
