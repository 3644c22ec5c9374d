// The database file (refusals) and the localizer end to end on a synthetic block of buildings,
// with query lines taken from the model at a pose no database view has.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "initialized_localizer.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/sim_scene.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix/locate/hashing.hpp"
#include "mapfix/locate/localizer.hpp"
#include "mapfix/locate/query_builder.hpp"
#include "mapfix/model/visible_lines.hpp"
#include "mapfix_test.hpp"
#include "block_query.hpp"

using namespace mapfix;

namespace {

using test::blockScene;

Intrinsics camera640() { return test::blockCamera(); }

struct Fixture {
  io::SceneData scene = blockScene();
  io::LocateDbData data;
  std::vector<std::uint8_t> bytes;
  Fixture() {
    io::LocateDbBuildOptions o;
    o.up = UpAxis::kPosZ;
    o.intrinsics = camera640();
    std::string error;
    REQUIRE(io::buildLocateDb(scene, o, &data, &error));
    bytes = io::serializeLocateDb(data);
  }
  void bind(io::LoadedLocateDb* db) const {
    std::string error;
    REQUIRE(io::bindLocateDbBytes(bytes, db, &error));
  }
};

// The fixture with its database bound (a base, so that members of a derived struct can use `db`).
struct BoundFixture : Fixture {
  io::LoadedLocateDb db;
  BoundFixture() { bind(&db); }
};

// The model's query seen from near the best view: a pose no database view has.
struct UnseenViewQuery : BoundFixture {
  Pose truth = test::nearBestView(db.db);
  test::ModelQuery model{scene, truth};
  const LocateQuery& query = model.query;
  UnseenViewQuery() { REQUIRE(query.lines.size() >= 6); }
};

// Locates the query, counting the heap allocations the locate makes.
std::size_t locateCounted(Localizer* localizer, const LocateQuery& query, LocateResult* result) {
  test::AllocationScope scope;
  const Status s = localizer->locate(query, LocateMethod::kConventional, result);
  const std::size_t allocations = scope.count();
  REQUIRE(ok(s));
  return allocations;
}

std::int64_t fakeClockUs() {
  static std::int64_t now_us = 0;
  return now_us += 1000;
}

std::string refusal(std::vector<std::uint8_t> bytes) {
  io::LoadedLocateDb db;
  std::string error;
  return io::bindLocateDbBytes(bytes, &db, &error) ? "accepted" : error;
}

}  // namespace

TEST_CASE("the database file round-trips and refuses truncated, corrupted and other-version files") {
  Fixture f;
  CHECK(f.data.views.size() >= 4);
  io::LoadedLocateDb db;
  std::string error;
  REQUIRE(io::bindLocateDbBytes(f.bytes, &db, &error));
  CHECK(db.db.views.size() == f.data.views.size());
  CHECK(db.db.lines.size() == f.data.lines.size());
  CHECK(db.db.entries.size() == f.data.entries.size());
  CHECK(db.db.up == UpAxis::kPosZ);

  std::vector<std::uint8_t> truncated(f.bytes.begin(), f.bytes.end() - 9);
  CHECK(refusal(truncated).find("truncated") != std::string::npos);
  CHECK(refusal(std::vector<std::uint8_t>(f.bytes.begin(), f.bytes.begin() + 100)).find("truncated") != std::string::npos);
  std::vector<std::uint8_t> corrupted = f.bytes;
  corrupted[corrupted.size() / 2] ^= 0x10;
  CHECK(refusal(corrupted).find("checksum") != std::string::npos);
  std::vector<std::uint8_t> other = f.bytes;
  const std::uint32_t version = kLocateDbVersion + 1;
  std::memcpy(other.data() + 8, &version, sizeof version);
  CHECK(refusal(other).find("another version") != std::string::npos);
  std::vector<std::uint8_t> magic = f.bytes;
  magic[0] = 'X';
  CHECK(refusal(magic).find("magic") != std::string::npos);
  std::vector<std::uint8_t> trailing = f.bytes;
  trailing.push_back(0);
  CHECK(refusal(trailing).find("trailing") != std::string::npos);
}

TEST_CASE("the wall directions round-trip in the header's reserved doubles; old files (zeros) have none") {
  Fixture f;
  // The block's buildings are axis-aligned boxes: two directions, 90 deg apart.
  REQUIRE(f.data.wall_azimuth_rad.size() == 2);
  const double gap = std::abs(f.data.wall_azimuth_rad[0] - f.data.wall_azimuth_rad[1]);
  CHECK(std::abs(gap - 1.5707963267948966) < 0.01);
  io::LoadedLocateDb db;
  std::string error;
  REQUIRE(io::bindLocateDbBytes(f.bytes, &db, &error));
  REQUIRE(db.db.wall_direction_count == 2);
  for (std::size_t i = 0; i < 2; ++i) CHECK(db.db.wall_azimuth_rad[i] == f.data.wall_azimuth_rad[i]);
  // A file written before session 8: its reserved doubles are zeros, and it still loads, with none.
  io::LocateDbData old = f.data;
  old.wall_azimuth_rad.clear();
  io::LoadedLocateDb old_db;
  REQUIRE(io::bindLocateDbBytes(io::serializeLocateDb(old), &old_db, &error));
  CHECK(old_db.db.wall_direction_count == 0);
  // A count that is no count, or an azimuth out of [0, pi), is refused.
  io::LocateDbData bad = f.data;
  bad.wall_azimuth_rad[1] = 4.0;
  CHECK(refusal(io::serializeLocateDb(bad)).find("wall direction") != std::string::npos);
  std::vector<std::uint8_t> count = f.bytes;
  const double five = 5.0;
  std::memcpy(count.data() + offsetof(LocateDbHeader, reserved), &five, sizeof five);
  const std::uint32_t crc = crc32(count.data() + sizeof(LocateDbHeader), count.size() - sizeof(LocateDbHeader));
  std::memcpy(count.data() + offsetof(LocateDbHeader, payload_crc32), &crc, sizeof crc);
  CHECK(refusal(count).find("wall directions' count") != std::string::npos);
}

TEST_CASE("the map's sigma round-trips in the header's reserved[5]; old files (zero) read unknown") {
  Fixture f;
  io::LoadedLocateDb db;
  std::string error;
  REQUIRE(io::bindLocateDbBytes(f.bytes, &db, &error));
  CHECK(db.db.map_sigma_m == 0.0);  // written without one, as every file before session 9
  io::LocateDbData surveyed = f.data;
  surveyed.map_sigma_m = 0.2;
  const std::vector<std::uint8_t> bytes = io::serializeLocateDb(surveyed);
  io::LoadedLocateDb back;
  REQUIRE(io::bindLocateDbBytes(bytes, &back, &error));
  CHECK(back.db.map_sigma_m == 0.2);
  CHECK(back.db.wall_direction_count == db.db.wall_direction_count);  // its neighbours untouched
  LocateDbHeader h;
  std::memcpy(&h, bytes.data(), sizeof h);
  CHECK(h.version == 1);
  CHECK(h.reserved[5] == 0.2);
  for (const double broken : {-0.1, 1e9, std::nan("")}) {
    io::LocateDbData bad = f.data;
    bad.map_sigma_m = broken;
    CHECK(refusal(io::serializeLocateDb(bad)).find("the map's sigma") != std::string::npos);
  }
}

TEST_CASE("the model's edge count round-trips in the header's reserved[6]; old files (zero) read unknown") {
  Fixture f;
  io::LoadedLocateDb db;
  f.bind(&db);
  CHECK(db.db.model_edge_count == f.scene.edges.size());  // buildLocateDb counts the scene it was given
  CHECK(db.db.model_edge_count > 0);
  LocateDbHeader h;
  std::memcpy(&h, f.bytes.data(), sizeof h);
  CHECK(h.reserved[6] == double(f.scene.edges.size()));
  io::LocateDbData old = f.data;
  old.model_edge_count = 0;  // every file before session 13
  io::LoadedLocateDb unknown;
  std::string error;
  REQUIRE(io::bindLocateDbBytes(io::serializeLocateDb(old), &unknown, &error));
  CHECK(unknown.db.model_edge_count == 0);
  for (const double broken : {-1.0, 2.5, 1e12, std::nan("")}) {
    std::vector<std::uint8_t> bytes = f.bytes;
    std::memcpy(bytes.data() + offsetof(LocateDbHeader, reserved) + 6 * sizeof(double), &broken,
                sizeof broken);
    CHECK(refusal(bytes).find("the model's edge count") != std::string::npos);
  }
}

TEST_CASE("a file whose checksum is right but whose indices point outside is refused") {
  Fixture f;
  f.data.bases[0].a = 60000;
  CHECK(refusal(io::serializeLocateDb(f.data)).find("basis") != std::string::npos);
  Fixture g;
  g.data.entries[0] = std::uint32_t(g.data.bases.size());
  CHECK(refusal(io::serializeLocateDb(g.data)).find("out of range") != std::string::npos);
}

TEST_CASE("tiles: names and the tiles around a position") {
  CHECK(io::locateTilePath("campus", -1, 2) == "campus_n-1_e2.mfxdb");
  const auto tiles = io::locateTilesAround(150.0, -10.0, 100.0, 60.0);
  CHECK(tiles.size() == 6);  // north 90..210 m -> tiles 0, 1, 2; east -70..50 m -> tiles -1, 0
}

TEST_CASE("conventional localization of an unseen view of a block, with no allocation") {
  const UnseenViewQuery u;
  const Pose& truth = u.truth;
  const LocateQuery& query = u.query;
  LocalizerConfig config;
  test::InitializedLocalizer located(config, u.db.db);
  Localizer& localizer = located.localizer;
  LocateResult result;
  CHECK(locateCounted(&localizer, query, &result) == 0);
  INFO("reason: " << std::string(result.reason) << ", inliers " << result.inliers << "/" << result.expected
                  << ", runner-up " << result.runner_up << ", hypotheses " << result.hypotheses
                  << ", query lines " << query.lines.size());
  REQUIRE(ok(result.status));
  // Not exact: some query end points are where the image border or an occluder cuts a line, not the
  // model corner (measured 1.5 cm, 0.02 deg at about 30 m).
  CHECK(positionError(result.camera_T_model, truth) < 0.05);
  CHECK(rotationErrorRad(result.camera_T_model, truth) < 0.0017);
  CHECK(result.inliers >= 5);
  CHECK(result.covariance.diagonal().minCoeff() > 0);
  CHECK_FALSE(result.out_of_time);

  // The time budget, with a clock that advances 1 ms whenever it is read: 3 ms run out before the
  // hypotheses are all tried and the frame is refused; a budget the work fits in changes nothing.
  const std::uint32_t all_hypotheses = result.hypotheses;
  config.clock_us = fakeClockUs;
  for (const double budget_ms : {3.0, 100000.0}) {
    config.time_budget_ms = budget_ms;
    Arena budget_arena(located.memory.data(), located.memory.size());
    REQUIRE(ok(localizer.init(config, u.db.db, &budget_arena)));
    LocateResult timed;
    REQUIRE(ok(localizer.locate(query, LocateMethod::kConventional, &timed)));
    const bool short_budget = budget_ms < 10.0;
    CHECK(timed.out_of_time == short_budget);
    CHECK(ok(timed.status) == !short_budget);
    CHECK((std::string(timed.reason) == "time budget spent") == short_budget);
    CHECK((timed.hypotheses < all_hypotheses) == short_budget);
  }
}

// The localizer carries state from one frame to the next (the vote stamps, the edge stamps, the vote
// counts it clears after each basis): a localizer that has located the frame many times must decide
// as a fresh one, candidate for candidate and bit for bit (the time work of session 8 compares runs
// by MAPFIX_LOCATE_TRACE on this premise).
TEST_CASE("conventional localization: a reused localizer decides as a fresh one") {
  const UnseenViewQuery u;
  const LocateQuery& query = u.query;
  const LocalizerConfig config;
  test::InitializedLocalizer fresh_on(config, u.db.db), reused_on(config, u.db.db);
  Localizer &fresh = fresh_on.localizer, &reused = reused_on.localizer;
  LocateResult first;
  REQUIRE(ok(fresh.locate(query, LocateMethod::kConventional, &first)));
  REQUIRE(ok(first.status));
  REQUIRE(first.hypotheses > 0);
  for (int run = 0; run < 5; ++run) {
    LocateResult again;
    REQUIRE(ok(reused.locate(query, LocateMethod::kConventional, &again)));
    REQUIRE(again.hypotheses == first.hypotheses);
    REQUIRE(again.candidates.size() == first.candidates.size());
    for (std::size_t c = 0; c < first.candidates.size(); ++c) {
      REQUIRE(again.candidates[c].query == first.candidates[c].query);
      REQUIRE(again.candidates[c].line == first.candidates[c].line);
      REQUIRE(again.candidates[c].score == first.candidates[c].score);
    }
    REQUIRE(again.inliers == first.inliers);
    REQUIRE(again.camera_T_model.translation == first.camera_T_model.translation);
    REQUIRE(again.camera_T_model.rotation == first.camera_T_model.rotation);
  }
}

// Session 9 (docs/LOCALIZATION.md section 7, "Outdoor block"): with each query line in one voted
// basis at most, the vote reads fewer table entries and the frame is still located at the same
// pose, without allocating.
TEST_CASE("conventional localization: bases spread over the query lines read fewer entries, same pose") {
  const UnseenViewQuery u;
  const Pose& truth = u.truth;
  const LocateQuery& query = u.query;
  LocateResult results[2];
  for (const std::uint32_t cap : {0u, 1u}) {
    LocalizerConfig config;
    config.max_bases_per_query_line = cap;
    test::InitializedLocalizer located(config, u.db.db);
    LocateResult& result = results[cap];
    CHECK(locateCounted(&located.localizer, query, &result) == 0);
    INFO("cap " << cap << ": " << std::string(result.reason) << ", bases " << result.bases_voted << ", entries "
                << result.vote_entries);
    REQUIRE(ok(result.status));
    CHECK(positionError(result.camera_T_model, truth) < 0.05);
    CHECK(rotationErrorRad(result.camera_T_model, truth) < 0.0017);
  }
  // Uncapped, the best-scored bases repeat their lines: more bases than half the lines.
  CHECK(results[0].bases_voted > query.lines.size() / 2);
  CHECK(results[1].bases_voted <= query.lines.size() / 2);
  CHECK(results[1].bases_voted > 0);
  CHECK(results[1].vote_entries < results[0].vote_entries);
  CHECK(results[1].vote_entries > 0);
}

TEST_CASE("the default verification radius comes from the database's view spacing (single frames only)") {
  const BoundFixture f;
  const io::LoadedLocateDb& db = f.db;
  // The median over views of the distance to the nearest other view, computed here independently.
  std::vector<Eigen::Vector3d> centres;
  for (const DbView& v : db.db.views) {
    Eigen::Matrix3d R;
    const double* p = v.camera_T_model;
    R << p[0], p[1], p[2], p[4], p[5], p[6], p[8], p[9], p[10];
    centres.push_back(-(R.transpose() * Eigen::Vector3d(p[3], p[7], p[11])));
  }
  REQUIRE(centres.size() >= 3);
  std::vector<double> nearest;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    double d = 1e300;
    for (std::size_t j = 0; j < centres.size(); ++j) d = j == i ? d : std::min(d, (centres[j] - centres[i]).norm());
    nearest.push_back(d);
  }
  std::sort(nearest.begin(), nearest.end());
  const double spacing = nearest[nearest.size() / 2];
  REQUIRE(spacing > 0.1);
  LocalizerConfig config;
  test::InitializedLocalizer located(config, db.db);
  Localizer& localizer = located.localizer;
  CHECK(localizer.verifyRadius(ViewKind::kPerspective) == doctest::Approx(2.0 * spacing));
  CHECK(localizer.verifyRadius(ViewKind::kPanorama) == 0.0);
  config.verify_radius_m = 3.5;  // an explicit radius holds for both
  Arena arena2(located.memory.data(), located.memory.size());
  REQUIRE(ok(localizer.init(config, db.db, &arena2)));
  CHECK(localizer.verifyRadius(ViewKind::kPerspective) == 3.5);
  CHECK(localizer.verifyRadius(ViewKind::kPanorama) == 3.5);
}
