// Clutter beside a model edge, on rendered images: the nearest-edge filter (keepNearestEdges) and
// edge polarity (edge_polarity.hpp, MatchPolarity).
#include <algorithm>
#include <cmath>

#include "../image/image_test_support.hpp"
#include "mapfix/track/edge_polarity.hpp"
#include "mapfix/track/line_matcher.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;
using mapfix::test::GreyImage;

namespace {

// A door frame's edge at x = 100.5 (dark wall left, bright frame right) broken by a gap at rows
// 50-62, and 4 px right of it a door leaf's edge at x = 104.5 (bright frame left, dark leaf
// right): a parallel clutter edge of the opposite contrast, as in the corridor flight.
GreyImage doorFrameImage() {
  using mapfix::test::rectangle;
  mapfix::test::RenderOptions o;
  o.background = 60.0;
  return mapfix::test::renderPolygons(
      200, 120,
      {rectangle(104.5, 10.5, 160.5, 110.5, 25), rectangle(100.5, 10.5, 104.5, 50.5, 200),
       rectangle(100.5, 62.5, 104.5, 110.5, 200)},
      o);
}

const Segment2 kModel{{100.5, 10.5}, {100.5, 110.5}};  // the frame's edge, top to bottom

struct Extracted {
  mapfix::test::ExtractorFixture fx{200, 120};
  std::vector<Segment2> segments;
  explicit Extracted(const GreyImage& img) {
    REQUIRE(fx.init_status == Status::kOk);
    REQUIRE(fx.extractor.extract(img.view()) == Status::kOk);
    for (const LineSegment& s : fx.extractor.segments()) segments.push_back(Segment2{s.p0, s.p1});
  }
  Span<const Segment2> span() const { return Span<const Segment2>(segments.data(), segments.size()); }
  double x(const LineMatch& m) const { return 0.5 * (segments[m.image].a.x() + segments[m.image].b.x()); }
};

int countNear(const Extracted& e, Span<const LineMatch> matches, double x) {
  return int(std::count_if(matches.begin(), matches.end(),
                           [&](const LineMatch& m) { return std::abs(e.x(m) - x) < 1.0; }));
}

LineMatchConfig wideMatch() {
  LineMatchConfig c;
  c.max_distance_px = 8.0;  // a first pass: both edges are in reach
  return c;
}

}  // namespace

TEST_CASE(
    "the nearest-edge filter refuses a parallel clutter edge beside a model edge, and keeps a broken edge's "
    "pieces") {
  const GreyImage img = doorFrameImage();
  const Extracted e(img);
  FixedVector<LineMatch, 64> matches;
  REQUIRE(ok(matchLines(Span<const Segment2>(&kModel, 1), e.span(), wideMatch(), matches)));
  // Before: the frame's two pieces and the leaf's edge all match the model line.
  REQUIRE(countNear(e, matches.span(), 100.5) == 2);
  REQUIRE(countNear(e, matches.span(), 104.5) >= 1);
  std::int32_t scratch[1];
  REQUIRE(ok(keepNearestEdges(e.span(), 3.0, Span<std::int32_t>(scratch), matches)));
  CHECK(countNear(e, matches.span(), 100.5) == 2);  // both pieces of the broken edge stay
  CHECK(countNear(e, matches.span(), 104.5) == 0);  // the clutter is gone
  CHECK(matches.size() == 2);
  // A tolerance wider than the gap between the edges keeps everything.
  REQUIRE(ok(matchLines(Span<const Segment2>(&kModel, 1), e.span(), wideMatch(), matches)));
  const std::size_t all = matches.size();
  REQUIRE(ok(keepNearestEdges(e.span(), 6.0, Span<std::int32_t>(scratch), matches)));
  CHECK(matches.size() == all);
}

TEST_CASE("keepNearestEdges works per model line, keeps the order, and refuses scratch that is too short") {
  const Segment2 model[] = {{{0, 0}, {200, 0}}, {{0, 50}, {200, 50}}};
  const Segment2 image[] = {{{10, 3}, {90, 3}},
                            {{10, 0.5}, {90, 0.5}},
                            {{110, 0.8}, {190, 0.6}},
                            {{10, 52}, {190, 52}},
                            {{20, 48}, {60, 48}}};
  FixedVector<LineMatch, 8> matches;
  REQUIRE(
      ok(matchLines(Span<const Segment2>(model), Span<const Segment2>(image), LineMatchConfig(), matches)));
  REQUIRE(matches.size() == 5);
  std::int32_t scratch[2];
  REQUIRE(ok(keepNearestEdges(Span<const Segment2>(image), 1.0, Span<std::int32_t>(scratch), matches)));
  // Line 0: the nearest (image 1 at 0.5 px) and its continuation (image 2) stay, image 0 at 3 px goes.
  // Line 1: both are 2 px off the model, image 4 is 4 px off image 3's line: it goes.
  REQUIRE(matches.size() == 3);
  CHECK(matches[0].image == 1);
  CHECK(matches[1].image == 2);
  CHECK(matches[2].image == 3);
  std::int32_t one[1];
  CHECK(keepNearestEdges(Span<const Segment2>(image), 1.0, Span<std::int32_t>(one), matches) ==
        Status::kInvalidArgument);
}

TEST_CASE("segmentPolarity reads which side of a rendered edge is bright, and none on a flat image") {
  const GreyImage img = doorFrameImage();
  const EdgePolarityConfig c;
  const Segment2 frame_down{{100.5, 15}, {100.5, 45}}, leaf_down{{104.5, 15}, {104.5, 45}};
  // The normal (-d.y, d.x) of a->b going down (y grows) points to -x, the frame's dark wall side:
  // -1 top to bottom.
  CHECK(segmentPolarity(img.view(), frame_down, c) == -1);
  CHECK(segmentPolarity(img.view(), Segment2{frame_down.b, frame_down.a}, c) ==
        1);                                               // the sign follows the direction
  CHECK(segmentPolarity(img.view(), leaf_down, c) == 1);  // the leaf's edge: the opposite contrast
  const GreyImage flat(200, 120, 90);
  CHECK(segmentPolarity(flat.view(), frame_down, c) == 0);
  // Beyond the image: too few samples inside.
  CHECK(segmentPolarity(img.view(), Segment2{{-20, -40}, {-20, -10}}, c) == 0);
}

TEST_CASE("with the model line's polarity known, the opposite-contrast clutter edge is not matched") {
  const GreyImage img = doorFrameImage();
  const Extracted e(img);
  const EdgePolarityConfig pc;
  std::vector<std::int8_t> image_sign;
  for (const Segment2& s : e.segments) image_sign.push_back(segmentPolarity(img.view(), s, pc));
  const std::int8_t frame_sign =
      segmentPolarity(img.view(), kModel, pc);  // what learning gives the model line
  REQUIRE(frame_sign == -1);
  MatchPolarity p;
  p.image = Span<const std::int8_t>(image_sign.data(), image_sign.size());
  p.model = Span<const std::int8_t>(&frame_sign, 1);
  FixedVector<LineMatch, 64> matches;
  // The prediction is 2.5 px right of the frame: the leaf's edge (2 px off) is nearer than the frame's.
  const Segment2 shifted{{103.0, 10.5}, {103.0, 110.5}};
  REQUIRE(ok(matchLines(Span<const Segment2>(&shifted, 1), e.span(), wideMatch(), Span<const double>(), p,
                        matches)));
  CHECK(countNear(e, matches.span(), 100.5) == 2);
  CHECK(countNear(e, matches.span(), 104.5) == 0);
  // Either direction of the model segment gives the same answer (its sign is turned with it).
  const Segment2 reversed{shifted.b, shifted.a};
  const std::int8_t reversed_sign = std::int8_t(-frame_sign);
  p.model = Span<const std::int8_t>(&reversed_sign, 1);
  REQUIRE(ok(matchLines(Span<const Segment2>(&reversed, 1), e.span(), wideMatch(), Span<const double>(), p,
                        matches)));
  CHECK(countNear(e, matches.span(), 100.5) == 2);
  CHECK(countNear(e, matches.span(), 104.5) == 0);
  // Unknown (0) polarity: everything in reach matches, as without polarities.
  const std::int8_t unknown = 0;
  p.model = Span<const std::int8_t>(&unknown, 1);
  REQUIRE(ok(matchLines(Span<const Segment2>(&shifted, 1), e.span(), wideMatch(), Span<const double>(), p,
                        matches)));
  CHECK(countNear(e, matches.span(), 104.5) >= 1);
}

TEST_CASE(
    "a model edge's polarity is known after agreeing observations and unlearned by as many opposite ones") {
  std::vector<std::uint8_t> memory(256);
  Arena arena(memory.data(), memory.size());
  EdgePolarityConfig c;  // known_after 2: the count saturates at 4
  c.max_edges = 3;
  EdgePolarityMemory m;
  REQUIRE(ok(m.init(10, c, arena)));
  CHECK(m.known(0) == 0);
  m.learn(0, 1);
  CHECK(m.known(0) == 0);
  m.learn(0, 0);  // no sign: no observation
  CHECK(m.known(0) == 0);
  m.learn(0, 1);
  CHECK(m.known(0) == 1);
  for (int i = 0; i < 5; ++i) m.learn(0, 1);  // saturates at 4
  m.learn(0, -1);
  m.learn(0, -1);
  CHECK(m.known(0) == 1);  // 2 left
  m.learn(0, -1);
  CHECK(m.known(0) == 0);
  m.learn(0, -1);
  m.learn(0, -1);
  m.learn(0, -1);
  CHECK(m.known(0) == -1);
  CHECK(m.known(1) == 0);
  m.learn(5, 1);  // past max_edges: never learned, never known
  m.learn(5, 1);
  CHECK(m.known(5) == 0);
  m.reset();
  CHECK(m.known(0) == 0);
  EdgePolarityConfig bad;
  bad.known_after = 0;
  EdgePolarityMemory b;
  CHECK(b.init(4, bad, arena) == Status::kInvalidArgument);
}
