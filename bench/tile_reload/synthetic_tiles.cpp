// Tiny valid tiles: what bindLocateDb and the index need, nothing a query could use.
#include "synthetic_tiles.hpp"

#include <cmath>
#include <cstdint>
#include <map>
#include <utility>

#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/locate_tile_index.hpp"
#include "mapfix/io/locate_tiles.hpp"
#include "mapfix/locate/hashing.hpp"

namespace mapfix::bench {

namespace {

// A key's deterministic pseudo-random number (the holes and the view counts).
std::uint32_t keyHash(std::int32_t n, std::int32_t e) {
  std::uint32_t h = std::uint32_t(n) * 73856093u ^ std::uint32_t(e) * 19349663u;
  h ^= h >> 13, h *= 0x5bd1e995u, h ^= h >> 15;
  return h;
}

// 1-4 views of two lines and one basis each, the basis in key 0; views differ per tile (no
// duplicates when merged).
io::LocateDbData tinyTile(std::int32_t n, std::int32_t e, double tile_size_m) {
  io::LocateDbData d;
  d.hash.conventional_bin = 0.5;  // 8 classes x 8 x 8 keys: 2 KB of offsets instead of 200 KB
  d.tile_north = n, d.tile_east = e, d.tile_size_m = tile_size_m;
  const std::uint32_t views = 1 + keyHash(n, e) % 4;
  for (std::uint32_t v = 0; v < views; ++v) {
    DbView view{};
    view.camera_T_model[0] = view.camera_T_model[5] = view.camera_T_model[10] = 1.0;
    view.camera_T_model[3] = (n + 0.5) * tile_size_m, view.camera_T_model[7] = (e + 0.5) * tile_size_m + v;
    view.first_line = 2 * v, view.line_count = 2, view.first_basis = v, view.basis_count = 1;
    d.views.push_back(view);
    for (int l = 0; l < 2; ++l) {
      DbLine line{};
      line.top_view[0] = line.bottom_view[0] = l == 0 ? -0.5 : 0.5;
      line.top_view[1] = 0.3, line.bottom_view[1] = -0.3;
      line.edge = 2 * v + std::uint32_t(l);
      d.lines.push_back(line);
    }
    d.bases.push_back(DbBasis{v, 0, 1});
    d.entries.push_back(v);
  }
  d.key_offsets.assign(conventionalKeyCount(d.hash) + 1, std::uint32_t(d.entries.size()));
  d.key_offsets[0] = 0;
  return d;
}

}  // namespace

bool writeSyntheticTiles(const std::string& stem, int count, double tile_size_m, bool index, std::string* error) {
  // A square a little larger than count / (6/7) keys: about `count` tiles after the holes.
  const auto side = std::int32_t(std::ceil(std::sqrt(count * 7.0 / 6.0)));
  std::map<std::pair<std::int32_t, std::int32_t>, std::string> files;
  for (std::int32_t n = -side / 2; n < side - side / 2 && int(files.size()) < count; ++n) {
    for (std::int32_t e = -side / 2; e < side - side / 2 && int(files.size()) < count; ++e) {
      if (keyHash(n, e) % 7 == 0) continue;  // a hole
      const std::string path = io::locateTilePath(stem, n, e);
      if (!io::writeLocateDb(path, tinyTile(n, e, tile_size_m), error)) return false;
      files[{n, e}] = path;
    }
  }
  if (!index) return true;
  io::LocateTileIndex rows;
  return io::indexLocateTiles(files, &rows, error) &&
         io::writeLocateTileIndex(io::locateTileIndexPath(stem), rows, error);
}

}  // namespace mapfix::bench
