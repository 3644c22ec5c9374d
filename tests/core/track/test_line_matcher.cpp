#include "mapfix/track/line_matcher.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {
Segment2 seg(double ax, double ay, double bx, double by) { return Segment2{{ax, ay}, {bx, by}}; }
}  // namespace

TEST_CASE("segmentLineDistance accepts a near, parallel, overlapping piece and refuses the rest") {
  const LineMatchConfig c;
  const Segment2 model = seg(100, 100, 300, 100);
  CHECK(segmentLineDistance(model, seg(120, 102, 280, 104), c) == doctest::Approx(3.0));
  CHECK(segmentLineDistance(model, seg(280, 104, 120, 102), c) == doctest::Approx(3.0));  // no orientation
  CHECK(segmentLineDistance(model, seg(120, 100 + c.max_distance_px + 1, 280, 100), c) < 0);  // one end too far
  CHECK(segmentLineDistance(model, seg(120, 100, 280, 140), c) < 0);                          // 14 degrees off
  CHECK(segmentLineDistance(model, seg(320, 100, 400, 100), c) < 0);                          // beyond the end
  CHECK(segmentLineDistance(model, seg(150, 100, 154, 100), c) < 0);                          // too short
  CHECK(segmentLineDistance(seg(100, 100, 105, 100), seg(100, 100, 200, 100), c) < 0);        // model too short
}

TEST_CASE("matchLines gives each image segment its nearest model line, and reports a full output") {
  const Segment2 model[] = {seg(0, 0, 200, 0), seg(0, 6, 200, 6), seg(300, 0, 300, 200)};
  const Segment2 image[] = {seg(10, 1, 190, 1), seg(10, 5.5, 190, 5.2), seg(301, 20, 302, 180), seg(50, 100, 60, 150)};
  FixedVector<LineMatch, 8> out;
  REQUIRE(ok(matchLines(Span<const Segment2>(model), Span<const Segment2>(image), LineMatchConfig(), out)));
  REQUIRE(out.size() == 3);
  CHECK(out[0].image == 0);
  CHECK(out[0].model == 0);
  CHECK(out[1].model == 1);
  CHECK(out[2].model == 2);
  CHECK(out[2].distance_px == doctest::Approx(1.5));
  FixedVector<LineMatch, 2> small;
  CHECK(matchLines(Span<const Segment2>(model), Span<const Segment2>(image), LineMatchConfig(), small) ==
        Status::kCapacityExceeded);
  CHECK(small.size() == 2);
}

TEST_CASE("matchLines with a distance per model line widens only those lines, never narrows below the pass") {
  // Two model lines, each with an image segment 8 px off: the pass distance (4 px) matches neither;
  // a per-line distance of 10 px on the first line matches its segment only, and a per-line
  // distance below the pass distance does not narrow it.
  const Segment2 model[] = {seg(0, 0, 200, 0), seg(300, 0, 300, 200)};
  const Segment2 image[] = {seg(10, 8, 190, 8), seg(308, 20, 308, 180), seg(10, 3, 190, 3)};
  LineMatchConfig c;
  c.max_distance_px = 4.0;
  FixedVector<LineMatch, 8> out;
  REQUIRE(ok(matchLines(Span<const Segment2>(model), Span<const Segment2>(image), c, out)));
  REQUIRE(out.size() == 1);  // only the 3 px one
  const double widened[] = {10.0, 1.0};
  REQUIRE(ok(matchLines(Span<const Segment2>(model), Span<const Segment2>(image), c, Span<const double>(widened), out)));
  REQUIRE(out.size() == 2);
  CHECK(out[0].image == 0);
  CHECK(out[0].model == 0);
  CHECK(out[0].distance_px == doctest::Approx(8.0));
  CHECK(out[1].image == 2);  // the 3 px segment still matches: 1 px does not narrow line 1's pass
  CHECK(out[1].model == 0);
  const double too_short[] = {10.0};  // fewer entries than model lines: ignored
  REQUIRE(ok(matchLines(Span<const Segment2>(model), Span<const Segment2>(image), c, Span<const double>(too_short), out)));
  CHECK(out.size() == 1);
}
