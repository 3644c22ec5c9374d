// io::largestTileWindow (TileReloader::init's sizing) against the quadratic scan it replaced, on
// irregular generated sets with holes, clusters far apart and keys at the int32 limits.
#include <cstdint>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "mapfix/io/tile_windows.hpp"
#include "mapfix_test.hpp"
#include "tile_windows_reference.hpp"

using namespace mapfix;

namespace {

// About `count` tiles in a side x side square at (n0, e0), a fraction `holes` of keys left out,
// terms drawn so that no single term decides every maximum.
void addIrregularTiles(std::mt19937* rng, std::int32_t n0, std::int32_t e0, std::int32_t side, double holes,
                       std::vector<io::TileTerms>* out) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<std::size_t> bytes(200000, 3000000), views(1, 250), bases(10, 20000),
      arena(1000, 900000);
  for (std::int32_t n = n0; n < n0 + side; ++n) {
    for (std::int32_t e = e0; e < e0 + side; ++e) {
      if (u(*rng) < holes) continue;
      io::TileTerms t;
      t.north = n, t.east = e;
      t.bytes = bytes(*rng), t.views = views(*rng), t.bases = bases(*rng), t.arena = arena(*rng);
      out->push_back(t);
    }
  }
}

}  // namespace

TEST_CASE("tile windows: the accumulated scan equals the quadratic one on irregular sets with holes") {
  std::mt19937 rng(7);
  for (const double holes : {0.0, 0.3, 0.7}) {
    std::vector<io::TileTerms> tiles;
    addIrregularTiles(&rng, -9, -4, 18, holes, &tiles);
    addIrregularTiles(&rng, 400, -300, 5, holes, &tiles);  // a second town far away
    REQUIRE(tiles.size() > 10);
    for (std::int32_t edge = 1; edge <= 6; ++edge) {
      CAPTURE(holes);
      CAPTURE(edge);
      const io::TileWindowSums got = io::largestTileWindow(tiles, edge), want = test::quadraticLargestTileWindow(tiles, edge);
      CHECK(got.bytes == want.bytes);
      CHECK(got.views == want.views);
      CHECK(got.bases == want.bases);
      CHECK(got.arena == want.arena);
    }
  }
}

TEST_CASE("tile windows: a lone tile, an empty set, keys at the int32 limits") {
  io::TileTerms lone;
  lone.north = 3, lone.east = -8, lone.bytes = 100, lone.views = 2, lone.bases = 5, lone.arena = 7;
  const io::TileWindowSums one = io::largestTileWindow({lone}, 3);
  CHECK(one.bytes == 100);
  CHECK(one.arena == 7);
  CHECK(io::largestTileWindow({}, 2) == io::TileWindowSums());
  // Windows near INT32_MIN do not wrap onto keys at INT32_MAX (wrapped, the 3 x 3 window at
  // (INT32_MAX, INT32_MAX - 1) would hold all 9 tiles).
  std::vector<io::TileTerms> edges;
  for (const std::int32_t n : {INT32_MIN, INT32_MIN + 1, INT32_MAX}) {
    for (const std::int32_t e : {INT32_MIN, INT32_MAX - 1, INT32_MAX}) {
      io::TileTerms t;
      t.north = n, t.east = e, t.bytes = 1, t.views = 1, t.bases = 1, t.arena = 1;
      edges.push_back(t);
    }
  }
  CHECK(io::largestTileWindow(edges, 3).bytes == 4);  // (INT32_MIN and + 1) x (INT32_MAX - 1 and INT32_MAX)
}
