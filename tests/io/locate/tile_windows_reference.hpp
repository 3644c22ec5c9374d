#pragma once
// The window scan io::TileReloader::init used up to session 8 (every window of every tile compared
// with every tile: quadratic), kept as the reference io::largestTileWindow must equal.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "mapfix/io/tile_windows.hpp"

namespace mapfix::test {

inline io::TileWindowSums quadraticLargestTileWindow(const std::vector<io::TileTerms>& tiles, std::int32_t w) {
  io::TileWindowSums most;
  for (const io::TileTerms& corner : tiles) {
    for (std::int32_t n0 = corner.north - w + 1; n0 <= corner.north; ++n0) {
      for (std::int32_t e0 = corner.east - w + 1; e0 <= corner.east; ++e0) {
        io::TileWindowSums s;
        for (const io::TileTerms& t : tiles) {
          if (t.north < n0 || t.north >= n0 + w || t.east < e0 || t.east >= e0 + w) continue;
          s.bytes += t.bytes, s.views += t.views, s.bases += t.bases, s.arena += t.arena;
        }
        most.bytes = std::max(most.bytes, s.bytes), most.views = std::max(most.views, s.views);
        most.bases = std::max(most.bases, s.bases), most.arena = std::max(most.arena, s.arena);
      }
    }
  }
  return most;
}

}  // namespace mapfix::test
