// How the conventional vote reads the table (docs/LOCALIZATION.md section 7, "Session 11 (time)"):
// the dilated table (LocalizerConfig::vote_table_dilated) decides as the plain vote, bit for bit;
// the cap with fewer of the best bases added (cap_best_bases) votes fewer of them. No allocation.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "alloc_counter.hpp"
#include "block_query.hpp"
#include "initialized_localizer.hpp"
#include "mapfix/locate/dilated_votes.hpp"
#include "mapfix/locate/hashing.hpp"
#include "mapfix/locate/localizer.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

struct Voted {
  LocateResult result;
  std::vector<LineCorrespondence> candidates;  // copied: the result's span is the localizer's arena
  std::size_t allocations = 0;
};

Voted vote(const LocateDb& db, const LocateQuery& query, const LocalizerConfig& config) {
  test::InitializedLocalizer located(config, db);
  Voted v;
  {
    test::AllocationScope scope;
    REQUIRE(ok(located.localizer.locate(query, LocateMethod::kConventional, &v.result)));
    v.allocations = scope.count();
  }
  v.candidates.assign(v.result.candidates.begin(), v.result.candidates.end());
  return v;
}

void checkSameDecisions(const Voted& a, const Voted& b) {
  CHECK(a.result.status == b.result.status);
  CHECK(a.result.bases_voted == b.result.bases_voted);
  CHECK(a.result.vote_entries == b.result.vote_entries);
  CHECK(a.result.hypotheses == b.result.hypotheses);
  CHECK(a.result.inliers == b.result.inliers);
  CHECK(a.result.expected == b.result.expected);
  CHECK(a.result.runner_up == b.result.runner_up);
  CHECK(a.result.camera_T_model.translation == b.result.camera_T_model.translation);
  CHECK(a.result.camera_T_model.rotation == b.result.camera_T_model.rotation);
  REQUIRE(a.candidates.size() == b.candidates.size());
  for (std::size_t c = 0; c < a.candidates.size(); ++c) {
    CHECK(a.candidates[c].query == b.candidates[c].query);
    CHECK(a.candidates[c].line == b.candidates[c].line);
    CHECK(a.candidates[c].score == b.candidates[c].score);
  }
}

// The keys around `key` the radius-r vote reads, in its order (rows, then columns, same sub-table).
std::vector<std::size_t> neighbourKeys(const HashConfig& hash, std::size_t key, int r) {
  const int n = conventionalBinsPerAxis(hash);
  const std::size_t area = std::size_t(n) * std::size_t(n), base = key / area * area;
  const int by = int((key - base) / std::size_t(n)), bx = int((key - base) % std::size_t(n));
  std::vector<std::size_t> keys;
  for (int y = by - r; y <= by + r; ++y) {
    for (int x = bx - r; x <= bx + r; ++x) {
      if (x >= 0 && y >= 0 && x < n && y < n) keys.push_back(base + std::size_t(y * n + x));
    }
  }
  return keys;
}

}  // namespace

TEST_CASE("dilated vote table: each key holds its neighbours' bases once, in the vote's order") {
  const test::MapDb map(test::blockMesh());
  const LocateDb& db = map.db.db;
  const std::size_t keys = conventionalKeyCount(db.hash);
  const std::size_t bound = dilatedEntryBound(db, 1);
  std::vector<std::uint32_t> stamps(db.bases.size(), 7u), offsets(keys + 1), entries(bound);
  const std::size_t used = buildDilatedTable(db, 1, stamps, offsets, entries);
  REQUIRE(used > db.entries.size());
  CHECK(used < bound);  // a basis with two end points in one neighbourhood is listed once
  CHECK(offsets[keys] == used);
  for (const std::uint32_t s : stamps) CHECK(s == 0u);
  std::size_t checked = 0;
  for (std::size_t key = 0; key < keys; ++key) {
    std::vector<std::uint32_t> expected;
    std::vector<bool> seen(db.bases.size(), false);
    for (const std::size_t k : neighbourKeys(db.hash, key, 1)) {
      for (std::uint32_t e = db.key_offsets[k]; e < db.key_offsets[k + 1]; ++e) {
        if (!seen[db.entries[e]]) expected.push_back(db.entries[e]);
        seen[db.entries[e]] = true;
      }
    }
    const std::vector<std::uint32_t> got(entries.begin() + offsets[key], entries.begin() + offsets[key + 1]);
    CHECK(got == expected);
    checked += expected.empty() ? 0 : 1;
  }
  CHECK(checked > 0);
  // Too small a span is refused.
  CHECK(buildDilatedTable(db, 1, stamps, offsets, Span<std::uint32_t>(entries.data(), bound - 1)) == 0);
}

TEST_CASE("conventional localization: the dilated vote table decides as the plain vote, bit for bit") {
  const test::MapDb map(test::blockMesh());
  const LocateDb& db = map.db.db;
  const Pose truth = test::nearBestView(db);
  const test::ModelQuery model(test::blockScene(), truth);
  for (const std::uint32_t radius : {0u, 1u, 2u}) {
    for (const std::uint32_t cap : {0u, 1u}) {
      LocalizerConfig config;
      config.vote_radius_bins = radius;
      config.max_bases_per_query_line = cap;
      const Voted plain = vote(db, model.query, config);
      config.vote_table_dilated = true;
      const Voted dilated = vote(db, model.query, config);
      INFO("radius " << radius << ", cap " << cap << ": " << std::string(plain.result.reason) << ", entries "
                     << plain.result.vote_entries << ", candidates " << plain.candidates.size());
      CHECK(dilated.allocations == 0);
      CHECK(plain.result.hypotheses > 0);
      checkSameDecisions(plain, dilated);
      if (radius == 1 && cap == 0) CHECK(ok(plain.result.status));  // the default locates this query
    }
  }
}

TEST_CASE("the cap with fewer of the best bases added votes fewer bases than with all of them") {
  const test::MapDb map(test::blockMesh());
  const LocateDb& db = map.db.db;
  const test::ModelQuery model(test::blockScene(), test::nearBestView(db));
  LocalizerConfig config;
  config.max_bases_per_query_line = 1;
  const Voted capped = vote(db, model.query, config);
  config.cap_adds_best_bases = true;
  const Voted all = vote(db, model.query, config);
  config.cap_best_bases = config.max_query_bases;  // the same as 0, session 10's choice
  const Voted named = vote(db, model.query, config);
  config.cap_best_bases = 4;
  const Voted four = vote(db, model.query, config);
  checkSameDecisions(all, named);
  CHECK(four.allocations == 0);
  INFO("bases voted: capped " << capped.result.bases_voted << ", +4 best " << four.result.bases_voted
                              << ", +all best " << all.result.bases_voted);
  CHECK(four.result.bases_voted > capped.result.bases_voted);
  CHECK(four.result.bases_voted <= capped.result.bases_voted + 4);
  CHECK(four.result.bases_voted < all.result.bases_voted);
  CHECK(four.result.vote_entries < all.result.vote_entries);
}
