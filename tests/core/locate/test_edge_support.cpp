// EdgeSupport (LocalizerConfig::edge_check_ratio's scorer): how much of a pose's visible model
// outline an edge map shows. A box drawn into an edge map at its true pose: that pose's outline is
// all on edges, the same box turned by a few degrees (its outline ~35 px off) is not; occluded
// and back edges are not asked; score() does not allocate.
#include <Eigen/Geometry>
#include <vector>

#include "../model/scene_fixture.hpp"
#include "alloc_counter.hpp"
#include "mapfix/image/edge_detector.hpp"
#include "mapfix/image/edge_line_check.hpp"
#include "mapfix/locate/edge_support.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

const Eigen::Vector3d kUp(0, -1, 0);  // camera y points down; the model frame is the camera frame

// An edge map (with the one-pixel border EdgeDetector::edgeMap() has) holding the visible pieces of
// `scene` at `pose` as Canny edge pixels.
struct DrawnEdges {
  std::vector<std::uint8_t> pixels;
  ImageView<std::uint8_t> full;
  ImageView<const std::uint8_t> map() const { return full.sub(1, 1, full.width - 2, full.height - 2); }

  DrawnEdges(const SceneView& scene, const Pose& pose) : pixels(642 * 482, edge_code::kNone) {
    full = ImageView<std::uint8_t>(pixels.data(), 642, 482);
    test::LinesFixture<256> lines(VisibleLinesConfig(), kUp);
    REQUIRE(ok(lines.lines.compute(scene, pose, &lines.out)));
    for (const VisibleSegment& s : lines.out) {
      forEachBresenhamPixel(roundToPixel(s.uv[0].x(), 640), roundToPixel(s.uv[0].y(), 480),
                            roundToPixel(s.uv[1].x(), 640), roundToPixel(s.uv[1].y(), 480),
                            [&](int x, int y, int, int) { full.at(x + 1, y + 1) = edge_code::kEdge; });
    }
  }
};

struct Scorer {
  std::vector<unsigned char> memory;
  Arena arena;
  EdgeSupport support;
  Scorer() {
    EdgeSupportConfig config;
    config.visible.up_model = kUp;
    memory.resize(EdgeSupport::arenaBytes(test::vgaCamera().intrinsics(), config));
    arena = Arena(memory.data(), memory.size());
    REQUIRE(ok(support.init(test::vgaCamera(), config, &arena)));
  }
};

}  // namespace

TEST_CASE("edge support: the true pose's outline lies on the edges, a turned pose's does not") {
  test::TestScene box;
  // Up and to the right of the camera: its front, left and bottom faces in view, 9 of its 12 edges.
  box.box(Eigen::Vector3d(0.5, -2.5, 4), Eigen::Vector3d(2.5, -0.5, 6));
  box.deriveEdges(kUp);
  const Pose truth = Pose::identity();
  const DrawnEdges edges(box.view(), truth);
  // Turned by 5.7 deg about a diagonal axis: every edge ~35 px off across itself.
  const Pose turned(Eigen::AngleAxisd(0.1, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix(),
                    Eigen::Vector3d::Zero());
  Scorer scorer;
  EdgeSupportScore right, wrong;
  std::size_t allocations = 0;
  {
    test::AllocationScope scope;
    REQUIRE(ok(scorer.support.score(box.view(), edges.map(), truth, &right)));
    REQUIRE(ok(scorer.support.score(box.view(), edges.map(), turned, &wrong)));
    allocations = scope.count();
  }
  MESSAGE("true pose " << right.share() << " (" << right.hits << " of " << right.samples << ", "
                       << right.segments << " pieces), turned " << wrong.share() << " (" << wrong.hits
                       << " of " << wrong.samples << ")");
  // Pieces of the 9 edges of the three faces in view, never the 3 hidden ones.
  CHECK(right.segments >= 6);
  CHECK(right.segments <= 9);
  CHECK(right.share() > 0.95);
  CHECK(wrong.share() < 0.3);
  CHECK(allocations == 0);
  // An empty edge map shows nothing of any pose.
  std::vector<std::uint8_t> blank(642 * 482, edge_code::kNone);
  const ImageView<const std::uint8_t> none =
      ImageView<const std::uint8_t>(blank.data(), 642, 482).sub(1, 1, 640, 480);
  EdgeSupportScore nothing;
  REQUIRE(ok(scorer.support.score(box.view(), none, truth, &nothing)));
  CHECK(nothing.samples == right.samples);
  CHECK(nothing.hits == 0);
  // Not initialized: refused, nothing scored.
  EdgeSupport unset;
  CHECK(unset.score(box.view(), edges.map(), truth, &nothing) == Status::kInvalidArgument);
  CHECK(nothing.samples == 0);
}
