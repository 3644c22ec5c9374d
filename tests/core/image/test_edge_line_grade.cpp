// gradeEdgeLine (climbOutline's graded score): a walk a few pixels beside an edge scores by how near
// it runs, hits where walkEdgeLine does, and reads nothing beyond the image's border.
#include <vector>

#include "mapfix/image/edge_detector.hpp"
#include "mapfix/image/edge_line_check.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

// A 64 x 48 edge map with one-pixel border (as EdgeDetector::edgeMap()) and one vertical edge at x.
struct ColumnEdge {
  std::vector<std::uint8_t> pixels = std::vector<std::uint8_t>(66 * 50, edge_code::kNone);
  ImageView<std::uint8_t> full = ImageView<std::uint8_t>(pixels.data(), 66, 50);
  ImageView<const std::uint8_t> map() const { return full.sub(1, 1, 64, 48); }
  explicit ColumnEdge(int x) {
    for (int y = 0; y < 48; ++y) full.at(x + 1, y + 1) = edge_code::kEdge;
  }
};

}  // namespace

TEST_CASE("gradeEdgeLine: closeness falls off with the distance to the edge, hits stay walkEdgeLine's") {
  const ColumnEdge edge(30);
  constexpr int kRadius = 4, kMargin = 2;
  for (int offset = -6; offset <= 6; ++offset) {
    CAPTURE(offset);
    const int x = 30 + offset;
    const GradedLineSupport graded = gradeEdgeLine(edge.map(), x, 5, x, 40, kMargin, kRadius);
    const LineSupport walk = walkEdgeLine(edge.map(), x, 5, x, 40, kMargin);
    const int d = offset < 0 ? -offset : offset;
    CHECK(graded.samples == walk.samples);
    CHECK(graded.hits == walk.hits);
    CHECK(graded.hits == (d <= 1 ? graded.samples : 0));
    CHECK(graded.closeness == std::uint32_t(d <= kRadius ? (kRadius + 1 - d) * graded.samples : 0));
  }
}

TEST_CASE("gradeEdgeLine: walks along the border read only the image, and radius 0 still hits") {
  const ColumnEdge edge(0);
  // The walk on column 1 looks across to columns -3..5; the left three are outside and not read
  // (the map's border is one pixel: an unguarded read would land in the row above).
  const GradedLineSupport beside = gradeEdgeLine(edge.map(), 1, 0, 1, 47, 0, 4);
  CHECK(beside.samples == 48);
  CHECK(beside.hits == 48);
  CHECK(beside.closeness == 4u * 48u);
  // Radius 0: only the 1-pixel band counts as a hit, and no closeness.
  const GradedLineSupport narrow = gradeEdgeLine(edge.map(), 1, 0, 1, 47, 0, 0);
  CHECK(narrow.hits == 48);
  CHECK(narrow.closeness == 0u);
  const GradedLineSupport away = gradeEdgeLine(edge.map(), 3, 0, 3, 47, 0, 0);
  CHECK(away.hits == 0);
  CHECK(away.closeness == 0u);
}
