// Two rooms: the sweep's own, whose map lacks five of the edges the sweep sees (clutter to it), and
// another whose panorama holds every edge the sweep sees (turned and moved) plus edges where the
// sweep sees nothing (above its frames). Counting consistent lines takes the other room; the share
// of the expected lines found takes the own (LocalizerConfig::choose_view_by_fraction), and
// min_view_fraction refuses the other room's candidates.
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "initialized_localizer.hpp"
#include "mapfix/locate/localizer.hpp"
#include "panorama_db.hpp"
#include "sweep_query.hpp"

using namespace mapfix;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct TwoRooms {
  test::PanoramaDb db;
  Eigen::Vector3d other_centre;
};

// View 0: the sweep's room, 0.11 m from the sweep's spot, without the edges `clutter` marks (the
// sweep sees them, its map does not: furniture). View 1: 20 m away, turned by 1 rad: every edge the
// sweep sees, plus `free_edges` short edges 4 m around, 47-52 deg up (above every frame: half the
// image height is 31 deg at f = 400), where the sweep sees none.
TwoRooms twoRooms(const test::SweepScene& s, const std::vector<bool>& clutter, int free_edges) {
  TwoRooms rooms;
  const Eigen::Vector3d own = s.centre + Eigen::Vector3d(0.1, -0.05, 0.0);
  for (std::uint32_t e = 0; e < s.edges.size(); ++e) {
    if (!clutter[e]) rooms.db.lines.push_back(test::panoramaLine(s.edges[e], e, own));
  }
  const auto own_lines = std::uint32_t(rooms.db.lines.size());
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d shift(20.0, 3.0, 0.0);
  auto moved = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3d(turn * (p - s.centre) + s.centre + shift);
  };
  rooms.other_centre = moved(own);
  std::uint32_t edge = 100;
  for (const test::SweepEdge& e : s.edges)
    rooms.db.lines.push_back(test::panoramaLine(test::SweepEdge{moved(e.top), moved(e.bottom), e.side},
                                                edge++, rooms.other_centre));
  for (int i = 0; i < free_edges; ++i) {
    // Between the sweep's edges (16 around, 22.5 deg apart, turned by 1 rad with the room).
    const double a = 2.0 * kPi * (i + 0.5) / 16.0 + 1.0;
    const Eigen::Vector3d foot = rooms.other_centre + 4.0 * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    const test::SweepEdge free{foot + Eigen::Vector3d(0, 0, 4.0 * std::tan(52.0 * test::kSweepDeg)),
                               foot + Eigen::Vector3d(0, 0, 4.0 * std::tan(47.0 * test::kSweepDeg)),
                               VlfSide(i % 2)};
    rooms.db.lines.push_back(test::panoramaLine(free, edge++, rooms.other_centre));
  }
  test::bindPanoramas({own, rooms.other_centre},
                      {own_lines, std::uint32_t(rooms.db.lines.size()) - own_lines}, &rooms.db);
  rooms.db.db.up = UpAxis::kPosZ;
  return rooms;
}

// What a query returned, copied out of the localizer's arena (the result's spans point into it).
struct RoomRun {
  LocateResult result;
  std::vector<ViewEvidence> verified;
  std::vector<LineCorrespondence> candidates;
  std::size_t allocations = 0;
};

RoomRun locateIn(const test::SweepScene& s, const TwoRooms& rooms, const LocalizerConfig& config) {
  test::InitializedLocalizer initialized(config, rooms.db.db);
  Localizer& localizer = initialized.localizer;
  FixedVector<QueryLine, 256> lines;
  test::sweepQueryLines(s, &lines, nullptr);
  LocateQuery q;
  q.kind = ViewKind::kPanorama;
  q.lines = Span<const QueryLine>(lines.data(), lines.size());
  q.frames = Span<const QueryFrame>(s.frames.data(), s.frames.size());
  q.camera = s.camera;
  RoomRun run;
  mapfix::test::AllocationScope scope;
  const Status status = localizer.locate(q, LocateMethod::kEnhanced, &run.result);
  run.allocations = scope.count();
  REQUIRE(ok(status));
  run.verified.assign(run.result.verified.begin(), run.result.verified.end());
  run.candidates.assign(run.result.candidates.begin(), run.result.candidates.end());
  run.result.verified = Span<const ViewEvidence>();
  run.result.candidates = Span<const LineCorrespondence>();
  run.result.inlier_matches = Span<const LineCorrespondence>();
  return run;
}

const ViewEvidence* evidenceOf(const RoomRun& r, std::uint32_t view) {
  for (const ViewEvidence& e : r.verified) {
    if (e.view == view) return &e;
  }
  return nullptr;
}

// Five of the sweep's 16 edges are clutter to its own room's map.
std::vector<bool> fiveClutterEdges(const test::SweepScene& s) {
  std::vector<bool> clutter(s.edges.size(), false);
  for (const std::size_t e : {1u, 4u, 7u, 10u, 13u}) clutter[e] = true;
  return clutter;
}

LocalizerConfig roomsConfig() {
  LocalizerConfig config;
  config.max_frames = 8;
  config.view_free_space = true;
  // The seed's NCC: the own room's series lack the clutter the sweep sees, so its lines correlate at
  // 0.4-0.8 only; the test is about the choice among verified views, not the candidates.
  config.min_ncc = 0.4;
  return config;
}

}  // namespace

TEST_CASE(
    "localizer: counting consistent lines takes the wrong room; the share of its expected lines does not") {
  const test::SweepScene s = test::makeSweepScene(1, 0.3);
  const TwoRooms rooms = twoRooms(s, fiveClutterEdges(s), 8);
  LocalizerConfig config = roomsConfig();
  const RoomRun by_count = locateIn(s, rooms, config);
  config.choose_view_by_fraction = true;
  const RoomRun by_fraction = locateIn(s, rooms, config);
  const ViewEvidence* own = evidenceOf(by_count, 0);
  const ViewEvidence* other = evidenceOf(by_count, 1);
  REQUIRE(own != nullptr);
  REQUIRE(other != nullptr);
  MESSAGE("own room " << own->inliers << "/" << own->expected << " unseen " << own->unseen << "; other room "
                      << other->inliers << "/" << other->expected << " unseen " << other->unseen
                      << "; by count: view " << by_count.result.view << " "
                      << std::string(by_count.result.reason) << "; by fraction: view "
                      << by_fraction.result.view << " " << std::string(by_fraction.result.reason));
  // The other room explains more of the sweep's lines (the own room's clutter too) but expects edges
  // where the sweep sees none: a smaller share of what it expects is found.
  CHECK(other->inliers > own->inliers);
  CHECK(other->unseen >= 6);
  CHECK(own->unseen <= 1);
  CHECK(other->fraction() < own->fraction());
  // The count takes the other room; the share takes the sweep's own.
  CHECK(by_count.result.view == 1);
  CHECK(by_fraction.result.view == 0);
  CHECK(!(ok(by_fraction.result.status) && by_fraction.result.view == 1));
  CHECK(by_count.allocations == 0);
  CHECK(by_fraction.allocations == 0);
}

TEST_CASE("localizer: min_view_fraction keeps only the candidates of views verified to that share") {
  const test::SweepScene s = test::makeSweepScene(1, 0.3);
  const TwoRooms rooms = twoRooms(s, fiveClutterEdges(s), 8);
  LocalizerConfig config = roomsConfig();
  const RoomRun all = locateIn(s, rooms, config);
  const ViewEvidence* own = evidenceOf(all, 0);
  const ViewEvidence* other = evidenceOf(all, 1);
  REQUIRE(own != nullptr);
  REQUIRE(other != nullptr);
  // A level between the two views' shares refuses the other room's candidates, keeps the own room's.
  config.min_view_fraction = 0.5 * (own->fraction() + other->fraction());
  const RoomRun kept = locateIn(s, rooms, config);
  std::size_t own_all = 0, other_all = 0, own_kept = 0, other_kept = 0;
  for (const LineCorrespondence& c : all.candidates)
    ++(rooms.db.db.viewOfLine(c.line) == 0 ? own_all : other_all);
  for (const LineCorrespondence& c : kept.candidates)
    ++(rooms.db.db.viewOfLine(c.line) == 0 ? own_kept : other_kept);
  MESSAGE("candidates own/other room: " << own_all << "/" << other_all << " -> " << own_kept << "/"
                                        << other_kept);
  CHECK(other_all > 0);
  CHECK(other_kept == 0);
  CHECK(own_kept == own_all);
  CHECK(own_kept > 0);
  // Above every view's share nothing is left.
  config.min_view_fraction = 1.01;
  CHECK(locateIn(s, rooms, config).candidates.empty());
  CHECK(kept.allocations == 0);
}
