// EdgeSupport (LocalizerConfig::edge_check_ratio's scorer): how much of a pose's visible model
// outline an edge map shows. A box drawn into an edge map at its true pose: that pose's outline is
// all on edges, the same box turned by a few degrees (its outline ~35 px off) is not; occluded
// and back edges are not asked; score() does not allocate.
#include <Eigen/Geometry>
#include <memory>
#include <string>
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

namespace {

DbLine dbLine(const Eigen::Vector3d& top, const Eigen::Vector3d& bottom) {
  DbLine l{};
  for (int k = 0; k < 3; ++k) {
    l.top_model[k] = top[k];
    l.bottom_model[k] = bottom[k];
  }
  return l;
}

}  // namespace

TEST_CASE("matched visibility: a pose sees the matched lines in front of it, not hidden or behind ones") {
  test::TestScene box;
  box.box(Eigen::Vector3d(0.5, -2.5, 4),
          Eigen::Vector3d(2.5, -0.5, 6));  // as above: front, left, bottom faces
  box.deriveEdges(kUp);
  const DbLine lines[] = {
      // The front face's left edge runs off the top of the image above y = -1.92: its lower metre.
      dbLine({0.5, -1.5, 4}, {0.5, -0.5, 4}),    // 0: 1 m of the front face's left edge, visible
      dbLine({0.5, -1.0, 4}, {0.5, -0.5, 4}),    // 1: its lower half (a database view saw only that)
      dbLine({2.5, -2.5, 6}, {2.5, -0.5, 6}),    // 2: the back right edge, 2 m, behind the box
      dbLine({0.51, -1.5, 4}, {0.51, -0.5, 4}),  // 3: 1 cm beside line 0: no model edge, never visible
  };
  const Span<const DbLine> db(lines, 4);
  const LineCorrespondence front[] = {{0, 0, 0.f}, {1, 1, 0.f}}, hidden[] = {{0, 2, 0.f}, {1, 3, 0.f}},
                           mixed[] = {{0, 0, 0.f}, {1, 2, 0.f}}, bad[] = {{0, 4, 0.f}};
  // The camera turned half round about its vertical: the box behind it.
  const Pose away(Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                  Eigen::Vector3d::Zero());
  Scorer scorer;
  MatchedVisibility seen, unseen, half, behind;
  std::size_t allocations = 0;
  {
    test::AllocationScope scope;
    REQUIRE(ok(scorer.support.matchedVisibility(box.view(), Pose::identity(), db,
                                                Span<const LineCorrespondence>(front, 2), &seen)));
    REQUIRE(ok(scorer.support.matchedVisibility(box.view(), Pose::identity(), db,
                                                Span<const LineCorrespondence>(hidden, 2), &unseen)));
    REQUIRE(ok(scorer.support.matchedVisibility(box.view(), Pose::identity(), db,
                                                Span<const LineCorrespondence>(mixed, 2), &half)));
    REQUIRE(ok(scorer.support.matchedVisibility(box.view(), away, db,
                                                Span<const LineCorrespondence>(front, 2), &behind)));
    allocations = scope.count();
  }
  CHECK(seen.lines == 2);
  CHECK(seen.seen_lines == 2);
  CHECK(seen.length_m == doctest::Approx(1.5));
  CHECK(seen.share() > 0.98);  // the hidden-line test's pieces reach the corners within a pixel
  CHECK(unseen.lines == 2);
  CHECK(unseen.seen_lines == 0);
  CHECK(unseen.share() == 0.0);
  CHECK(half.seen_lines == 1);
  CHECK(half.share() == doctest::Approx(1.0 / 3.0).epsilon(0.02));  // length-weighted: 1 m of 3
  CHECK(behind.lines == 2);
  CHECK(behind.share() == 0.0);
  CHECK(allocations == 0);
  // A match outside the database lines is an error, not a zero.
  MatchedVisibility none;
  CHECK(scorer.support.matchedVisibility(box.view(), Pose::identity(), db,
                                         Span<const LineCorrespondence>(bad, 1),
                                         &none) == Status::kInvalidArgument);
}

namespace {

constexpr double kDeg = 3.14159265358979 / 180.0;

// The scorer on one drawn edge map, as the localizer asks it (LocateQuery::image_support).
class DrawnImage final : public PoseImageSupport {
 public:
  DrawnImage(const SceneView& scene, const DrawnEdges& edges, Scorer* scorer)
      : scene_(scene), edges_(edges), scorer_(scorer) {}
  bool support(const Pose& camera_T_model, EdgeSupportScore* score) override {
    ++asked;
    return ok(scorer_->support.score(scene_, edges_.map(), camera_T_model, score));
  }
  bool gradedSupport(const Pose& camera_T_model, EdgeSupportScore* score) override {
    if (!graded) return support(camera_T_model, score);
    ++asked;
    return ok(climbing_ ? scorer_->support.rescore(edges_.map(), camera_T_model, score, true)
                        : scorer_->support.score(scene_, edges_.map(), camera_T_model, score, true));
  }
  // As the program's (io/locate_frames.cpp): the trials on the start's visible pieces.
  void beginClimb(const Pose& camera_T_model) override {
    EdgeSupportScore start;
    climbing_ = frozen && ok(scorer_->support.score(scene_, edges_.map(), camera_T_model, &start));
  }
  void endClimb() override { climbing_ = false; }
  bool graded = true;  // false: the climb goes by hits alone
  bool frozen = true;  // false: every trial rendered
  int asked = 0;

 private:
  SceneView scene_;  // a view: box.view() returns it by value
  const DrawnEdges& edges_;
  Scorer* scorer_;
  bool climbing_ = false;
};

// A box between two corners drawn into an edge map at the identity pose, its scorer, and the
// localizer's view of that image.
struct DrawnBox {
  test::TestScene box;
  std::unique_ptr<DrawnEdges> edges;
  Scorer scorer;
  std::unique_ptr<DrawnImage> image;
  DrawnBox(const Eigen::Vector3d& low, const Eigen::Vector3d& high) {
    box.box(low, high);
    box.deriveEdges(kUp);
    edges = std::make_unique<DrawnEdges>(box.view(), Pose::identity());
    image = std::make_unique<DrawnImage>(box.view(), *edges, &scorer);
  }
};

}  // namespace

TEST_CASE("climbOutline: a pose a degree and centimetres off climbs back onto its outline's edges") {
  DrawnBox drawn(Eigen::Vector3d(0.5, -2.5, 4), Eigen::Vector3d(2.5, -0.5, 6));
  DrawnImage& image = *drawn.image;
  const Pose truth = Pose::identity();
  // Off by 0.6 deg about a skew axis and 3 cm sideways (5 m away: 7 px and 4 px): nine samples in
  // ten miss the 1-pixel band.
  const Pose off(Eigen::AngleAxisd(0.6 * kDeg, Eigen::Vector3d(1, 2, 0.5).normalized()).toRotationMatrix(),
                 Eigen::Vector3d(0.03, -0.01, 0.0));
  EdgeSupportScore start, at_truth;
  REQUIRE(image.support(off, &start));
  REQUIRE(image.support(truth, &at_truth));
  OutlineClimb climb;
  climb.step_rad = 0.5 * kDeg;  // the session 15 setting: 0.5 then 0.25 deg
  climb.levels = 2;
  climb.depth_m = 5.0;
  Pose refined;
  EdgeSupportScore climbed;
  std::size_t allocations = 0;
  {
    test::AllocationScope scope;
    climbed = climbOutline(image, off, start, climb, &refined);
    allocations = scope.count();
  }
  MESSAGE("start " << start.share() << ", climbed " << climbed.share() << " (truth " << at_truth.share()
                   << ") in " << image.asked << " asks; off by " << rotationErrorRad(off, truth) / kDeg
                   << " deg -> " << rotationErrorRad(refined, truth) / kDeg << " deg, "
                   << positionError(off, truth) << " -> " << positionError(refined, truth) << " m");
  CHECK(start.share() < 0.2);
  // Most of the outline back on its edges (0.76 measured; the pose need not be the truth's: a box
  // at one depth trades a turn for a shift).
  CHECK(climbed.share() > 0.6);
  EdgeSupportScore again;
  REQUIRE(image.support(refined, &again));
  CHECK(again.hits == climbed.hits);  // the score returned is the pose returned's
  CHECK(allocations == 0);
  // A third, finer level puts all of it back when every trial is rendered (0.997 measured). On the
  // start's pieces (the program's way) it ends at 0.78: the box runs off the image's right border,
  // the start's pieces stop at that border 7 px short of the truth's (868 samples of 1056), and a
  // turn traded for a shift fits those as well; the fresh render of where it ends shows the rest.
  climb.levels = 3;
  image.frozen = false;
  CHECK(climbOutline(image, off, start, climb, nullptr).share() > 0.95);
  image.frozen = true;
  CHECK(climbOutline(image, off, start, climb, nullptr).share() > 0.6);
  // On its edges already: it stays there (a step that gains one sample may be taken), nothing lost.
  Pose stayed;
  const EdgeSupportScore kept = climbOutline(image, truth, at_truth, climb, &stayed);
  CHECK(kept.hits >= at_truth.hits);
  CHECK(rotationErrorRad(stayed, truth) <= 0.25 * kDeg);
  CHECK(positionError(stayed, truth) <= 0.25 * kDeg * climb.depth_m);
}

TEST_CASE(
    "climbOutline: a yaw error traded for a shift is undone by orbits about the scene, on the graded score") {
  DrawnBox drawn(Eigen::Vector3d(-1, -1, 4), Eigen::Vector3d(1, 1, 6));  // ahead, its front face 4 m off
  DrawnImage& image = *drawn.image;
  const Pose truth = Pose::identity();
  // Orbited by 4 deg about the vertical through a point 4 m ahead, then turned 0.4 deg about the
  // camera's x axis: the front face's centre barely moves, yet 2 % of the outline is in the band.
  const Eigen::Vector3d pivot(0, 0, 4);
  const Eigen::Matrix3d orbit = Eigen::AngleAxisd(4 * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.4 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Pose off(turn * orbit, turn * (orbit * (truth.translation - pivot) + pivot));
  EdgeSupportScore start;
  REQUIRE(image.support(off, &start));
  OutlineClimb climb;
  climb.step_rad = 0.5 * kDeg;
  climb.levels = 2;
  climb.depth_m = 4.0;
  struct Climbed {
    EdgeSupportScore score;
    double turn_deg, shift_m;  // from the truth
  };
  const auto climbed = [&](double orbit_ratio, bool graded) {
    climb.orbit_ratio = orbit_ratio;
    image.graded = graded;
    Pose refined;
    const EdgeSupportScore s = climbOutline(image, off, start, climb, &refined);
    const Climbed c{s, rotationErrorRad(refined, truth) / kDeg, positionError(refined, truth)};
    MESSAGE("orbit ratio " << orbit_ratio << std::string(graded ? ", graded" : ", hits") << ": "
                           << start.share() << " -> " << s.share() << ", " << c.turn_deg << " deg, "
                           << c.shift_m << " m from the truth");
    return c;
  };
  const Climbed turns_only = climbed(0.0, true), by_hits = climbed(4.0, false), both = climbed(4.0, true);
  CHECK(start.share() < 0.3);
  // Turns and moves alone end where the outline is mostly back but the yaw is not (0.86, 3.8 deg).
  CHECK(turns_only.turn_deg > 2.0);
  // With orbits, all of it back; the graded score lands nearest the truth (0.17 deg, 0.4 mm; by
  // hits alone 0.42 deg, 4 cm).
  CHECK(both.score.share() > 0.95);
  CHECK(both.turn_deg < 0.25);
  CHECK(both.shift_m < 0.01);
  CHECK(by_hits.turn_deg > both.turn_deg);
}

TEST_CASE("edge support: rescore projects the last score's pieces, clipped to the image") {
  DrawnBox drawn(Eigen::Vector3d(0.5, -2.5, 4), Eigen::Vector3d(2.5, -0.5, 6));
  EdgeSupport& scorer = drawn.scorer.support;
  const ImageView<const std::uint8_t> map = drawn.edges->map();
  const Pose truth = Pose::identity();
  EdgeSupportScore none;
  CHECK(scorer.rescore(map, truth, &none, false) == Status::kInvalidArgument);  // no pieces yet
  EdgeSupportScore rendered, projected;
  REQUIRE(ok(scorer.score(drawn.box.view(), map, truth, &rendered, true)));
  std::size_t allocations = 0;
  {
    test::AllocationScope scope;
    REQUIRE(ok(scorer.rescore(map, truth, &projected, true)));
    allocations = scope.count();
  }
  // At the scored pose: the same pieces walked, the same counts.
  CHECK(projected.segments == rendered.segments);
  CHECK(projected.samples == rendered.samples);
  CHECK(projected.hits == rendered.hits);
  CHECK(projected.closeness == rendered.closeness);
  CHECK(allocations == 0);
  // Moved 1.5 m right: the box runs off the image's left border, its pieces are clipped to it
  // (fewer samples, nothing read outside), and a move behind the box's front leaves those out.
  Pose aside = truth;
  aside.translation.x() -= 1.5;
  EdgeSupportScore clipped;
  REQUIRE(ok(scorer.rescore(map, aside, &clipped, true)));
  CHECK(clipped.samples > 0);
  CHECK(clipped.samples < rendered.samples);
  Pose past = truth;
  past.translation.z() -= 5.0;  // the camera 5 m ahead: the box's front 1 m behind it
  EdgeSupportScore behind;
  REQUIRE(ok(scorer.rescore(map, past, &behind, true)));
  CHECK(behind.segments < rendered.segments);
}
