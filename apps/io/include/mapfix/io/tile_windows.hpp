#pragma once
// The largest window of a tile set: what io::TileReloader::init sizes its buffers for. Over every
// window of edge x edge tiles that holds a tile, the sums of its tiles' terms, each maximized on
// its own (docs/LOCALIZATION.md section 3). O(tiles x edge^2) additions, a band of edge rows of the
// sorted keys at a time (memory: one band's windows), for a city's thousands of tiles; the scan
// before compared every window with every tile (quadratic in the tiles).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mapfix::io {

struct TileTerms {
  std::int32_t north = 0, east = 0;  // the tile's key (unique in a set)
  std::size_t bytes = 0, views = 0, bases = 0, arena = 0;
};

struct TileWindowSums {
  std::size_t bytes = 0, views = 0, bases = 0, arena = 0;
  bool operator==(const TileWindowSums& o) const {
    return bytes == o.bytes && views == o.views && bases == o.bases && arena == o.arena;
  }
};

// Each term's largest sum over the windows of edge x edge keys (edge >= 1); zeros without tiles.
TileWindowSums largestTileWindow(const std::vector<TileTerms>& tiles, std::int32_t edge);

}  // namespace mapfix::io
