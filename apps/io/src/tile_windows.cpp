// The window scan of a tile set in bands: the windows whose first row is n0 hold only the tiles of
// rows n0 .. n0 + edge - 1 (a range of the sorted keys), each added to the edge windows of the
// band that hold it. Memory: one band's windows; work: tiles x edge^2 additions.
#include "mapfix/io/tile_windows.hpp"

#include <algorithm>
#include <unordered_map>

namespace mapfix::io {

namespace {

bool byKey(const TileTerms& a, const TileTerms& b) {
  return a.north != b.north ? a.north < b.north : a.east < b.east;
}

void keepLargest(const TileWindowSums& w, TileWindowSums* most) {
  most->bytes = std::max(most->bytes, w.bytes), most->views = std::max(most->views, w.views);
  most->bases = std::max(most->bases, w.bases), most->arena = std::max(most->arena, w.arena);
}

}  // namespace

TileWindowSums largestTileWindow(const std::vector<TileTerms>& tiles, std::int32_t edge) {
  std::vector<TileTerms> sorted = tiles;
  std::sort(sorted.begin(), sorted.end(), byKey);
  TileWindowSums most;
  std::unordered_map<std::int64_t, TileWindowSums> band;  // by the window's first east key
  // 64-bit keys: a window that starts edge - 1 rows before INT32_MIN does not wrap.
  std::int64_t next_n0 = INT64_MIN;  // the first row start not yet scanned
  for (const TileTerms& row : sorted) {
    for (std::int64_t n0 = std::max(next_n0, std::int64_t(row.north) - edge + 1); n0 <= row.north; ++n0) {
      const auto first = std::lower_bound(sorted.begin(), sorted.end(), n0,
                                          [](const TileTerms& t, std::int64_t n) { return t.north < n; });
      band.clear();
      for (auto t = first; t != sorted.end() && t->north < n0 + edge; ++t) {
        for (std::int64_t e0 = std::int64_t(t->east) - edge + 1; e0 <= t->east; ++e0) {
          TileWindowSums& w = band[e0];
          w.bytes += t->bytes, w.views += t->views, w.bases += t->bases, w.arena += t->arena;
        }
      }
      for (const auto& kv : band) keepLargest(kv.second, &most);
    }
    next_n0 = std::int64_t(row.north) + 1;
  }
  return most;
}

}  // namespace mapfix::io
