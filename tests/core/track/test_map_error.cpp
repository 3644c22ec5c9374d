// The map-error weighting of the tracker's line points (tracker.hpp, linePointSigmaPx).
#include <cmath>

#include "mapfix/track/tracker.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

TEST_CASE("a model line's map error weighs as one offset, whatever number of segments it broke into") {
  // With no image noise, the information the points of one line carry about its (shared) map
  // offset, sum 1 / sigma^2, is that of the offset itself: 1 / map_px^2, for 1 to 6 segments.
  const double map_px = 3.0;
  for (int segments = 1; segments <= 6; ++segments) {
    const int points = 2 * segments;
    const double sigma = linePointSigmaPx(0.0, map_px, points);
    CHECK(points / (sigma * sigma) == doctest::Approx(1.0 / (map_px * map_px)));
  }
  // The image share is each point's own: on an exact map (map_px 0) the fit sigma is left alone.
  CHECK(linePointSigmaPx(0.7, 0.0, 10) == doctest::Approx(0.7));
  CHECK(linePointSigmaPx(0.5, 2.0, 2) == doctest::Approx(std::sqrt(0.25 + 8.0)));
  CHECK(linePointSigmaPx(0.5, 2.0, 0) == doctest::Approx(std::sqrt(0.25 + 4.0)));  // at least one point
}

TEST_CASE("the map-error keys: lines share their error by default, per-line matching distances are opt-in") {
  const TrackerConfig c;
  CHECK(c.map_share_per_line);
  CHECK(c.map_match_sigmas == 0.0);
  CHECK(c.map_sigma_m == 0.0);  // an exact CAD model: neither changes anything there
}
