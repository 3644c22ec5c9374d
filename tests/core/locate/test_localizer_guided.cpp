// LocalizerConfig::guided_matches (docs/LOCALIZATION.md section 7 "Rooms", session 9): after
// verification every query line is matched again under the hypothesis. A sweep whose one edge is
// seen as two pieces (furniture in front of its middle) and with one clutter line between the
// edges: both pieces are matched to that edge (the consistency test takes one query line per model
// line), the clutter line to nothing, every other line to its edge; the pose, its acceptance and
// the candidates are those of the run without the option; zero heap allocations per query.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "initialized_localizer.hpp"
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/locate/hashing.hpp"
#include "mapfix/locate/localizer.hpp"
#include "mapfix_test.hpp"
#include "panorama_db.hpp"
#include "sweep_query.hpp"

using namespace mapfix;

namespace {

constexpr double kPi = 3.14159265358979323846;

void setEnd(QueryLine* q, bool top, const Eigen::Vector2d& view) {
  const Eigen::Vector3d ray = Eigen::Vector3d(std::cos(view.x()), std::sin(view.x()), view.y()).normalized();
  (top ? q->top_view : q->bottom_view) = view;
  (top ? q->top_ray : q->bottom_ray) = ray;
}

// Line k cut into its upper 70 % and lower 15 % (the pieces' cut ends are not corners); the lower
// piece is too short for the enhanced series (min_series_length), so the hashing sees the same lines.
void splitLine(IVector<QueryLine>* lines, std::size_t k) {
  QueryLine upper = (*lines)[k], lower = upper;
  const Eigen::Vector2d top = upper.top_view, bottom = upper.bottom_view;
  setEnd(&upper, false, top + 0.7 * (bottom - top));
  setEnd(&lower, true, top + 0.85 * (bottom - top));
  upper.corner_ends &= 1u;
  lower.corner_ends &= 2u;
  (*lines)[k] = upper;
  REQUIRE(lines->push_back(lower));
}

// A short line (below min_series_length, so not hashed) of class `side` midway in the widest
// azimuth gap between the lines.
QueryLine clutterLine(const IVector<QueryLine>& lines, VlfSide side) {
  std::vector<double> az;
  for (const QueryLine& l : lines) az.push_back(std::fmod(0.5 * (l.top_view.x() + l.bottom_view.x()) + 2 * kPi, 2 * kPi));
  std::sort(az.begin(), az.end());
  double gap = 0, mid = 0;
  for (std::size_t i = 0; i < az.size(); ++i) {
    const double next = i + 1 < az.size() ? az[i + 1] : az[0] + 2 * kPi;
    if (next - az[i] > gap) {
      gap = next - az[i];
      mid = std::fmod(az[i] + 0.5 * gap, 2 * kPi);
    }
  }
  QueryLine q = lines[0];
  setEnd(&q, true, Eigen::Vector2d(mid, -0.1));
  setEnd(&q, false, Eigen::Vector2d(mid, 0.1));
  q.side = side;
  q.corner_ends = 0;
  return q;
}

struct GuidedRun {
  LocateResult result;
  std::vector<LineCorrespondence> guided, inliers, candidates;  // copied: the spans are the arena's
  std::size_t allocations = 0;
};

GuidedRun run(const test::PanoramaDb& p, const LocateQuery& q, bool guided) {
  LocalizerConfig config;
  config.sweep_all_frames = true;
  config.max_frames = 8;
  config.guided_matches = guided;
  test::InitializedLocalizer initialized(config, p.db);
  Localizer& localizer = initialized.localizer;
  GuidedRun r;
  {
    mapfix::test::AllocationScope scope;
    REQUIRE(ok(localizer.locate(q, LocateMethod::kEnhanced, &r.result)));
    r.allocations = scope.count();
  }
  r.guided.assign(r.result.guided_matches.begin(), r.result.guided_matches.end());
  r.inliers.assign(r.result.inlier_matches.begin(), r.result.inlier_matches.end());
  r.candidates.assign(r.result.candidates.begin(), r.result.candidates.end());
  return r;
}

std::uint32_t indexOf(const IVector<QueryLine>& lines, const QueryLine& line) {
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].top_view == line.top_view && lines[i].bottom_view == line.bottom_view) return std::uint32_t(i);
  }
  FAIL("line not found");
  return 0;
}

const LineCorrespondence* matchOf(const std::vector<LineCorrespondence>& matches, std::uint32_t query) {
  for (const LineCorrespondence& m : matches) {
    if (m.query == query) return &m;
  }
  return nullptr;
}

}  // namespace

TEST_CASE("localizer: guided_matches match both pieces of a broken edge and no clutter line, and change nothing else") {
  for (unsigned seed = 1; seed <= 3; ++seed) {  // the seeds test_localizer_sweep locates
    CAPTURE(seed);
    const test::SweepScene s = test::makeSweepScene(seed, 0.3);
    test::PanoramaDb p;
    for (std::uint32_t e = 0; e < s.edges.size(); ++e)
      p.lines.push_back(test::panoramaLine(s.edges[e], e, s.centre + Eigen::Vector3d(0.1, -0.05, 0.0)));
    test::bindPanorama(s.centre + Eigen::Vector3d(0.1, -0.05, 0.0), &p);
    p.db.up = UpAxis::kPosZ;
    FixedVector<QueryLine, 256> merged, frames;
    test::sweepQueryLines(s, &merged, &frames);
    // The line that leans least (the AHRS tilt error leans them: a piece's middle then has another
    // azimuth than the whole line's, up to the tolerance for a tall one).
    std::size_t k = 0;
    for (std::size_t i = 1; i < merged.size(); ++i) {
      const auto lean = [&merged](std::size_t j) { return std::abs(merged[j].top_view.x() - merged[j].bottom_view.x()); };
      if (lean(i) < lean(k)) k = i;
    }
    splitLine(&merged, k);
    const QueryLine upper_line = merged[k], lower_line = merged[merged.size() - 1];
    const QueryLine clutter_line = clutterLine(merged, VlfSide::kLeft);
    REQUIRE(merged.push_back(clutter_line));
    // The enhanced series want the panorama's lines sorted by azimuth (as mergeSweepLines leaves them).
    std::sort(merged.begin(), merged.end(),
              [](const QueryLine& x, const QueryLine& y) { return x.top_view.x() < y.top_view.x(); });
    const std::uint32_t piece = indexOf(merged, upper_line), lower = indexOf(merged, lower_line),
                        clutter = indexOf(merged, clutter_line);
    LocateQuery q;
    q.kind = ViewKind::kPanorama;
    q.lines = Span<const QueryLine>(merged.data(), merged.size());
    q.frame_lines = Span<const QueryLine>(frames.data(), frames.size());
    q.frames = Span<const QueryFrame>(s.frames.data(), s.frames.size());
    q.camera = s.camera;

    const GuidedRun without = run(p, q, false), with = run(p, q, true);
    MESSAGE("seed " << seed << ": " << std::string(with.result.reason) << ", hypotheses " << with.result.hypotheses
                    << ", candidates " << with.candidates.size() << ", inliers " << with.result.inliers << "/"
                    << with.result.expected << ", guided " << with.guided.size() << " of " << merged.size() << " lines");
    CHECK(without.guided.empty());
    REQUIRE(ok(with.result.status));
    // Reported only: the same decision and pose.
    CHECK(std::string(with.result.reason) == std::string(without.result.reason));
    CHECK(with.result.inliers == without.result.inliers);
    CHECK(with.result.level_pose.yaw_rad == without.result.level_pose.yaw_rad);
    CHECK(with.result.level_pose.t == without.result.level_pose.t);
    CHECK(with.candidates.size() == without.candidates.size());
    // Both pieces on one model edge; the consistency test's inliers hold at most one of them.
    const LineCorrespondence* a = matchOf(with.guided, piece);
    const LineCorrespondence* b = matchOf(with.guided, lower);
    REQUIRE(a != nullptr);
    REQUIRE(b != nullptr);
    CHECK(p.db.lines[a->line].edge == p.db.lines[b->line].edge);
    CHECK(!(matchOf(with.inliers, piece) != nullptr && matchOf(with.inliers, lower) != nullptr));
    CHECK(matchOf(with.guided, clutter) == nullptr);
    // Every other query line lies on an edge: each is matched, and one model edge per line.
    CHECK(with.guided.size() == merged.size() - 1);
    CHECK(with.guided.size() > with.inliers.size());
    for (const LineCorrespondence& m : with.guided) CHECK(p.db.lines[m.line].side == std::uint32_t(merged[m.query].side));
    CHECK(with.allocations == 0);
  }
}
