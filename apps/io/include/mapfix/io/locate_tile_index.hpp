#pragma once
// The index of a tile set (mapfix-db --tile-size writes it beside the tiles as <stem>.mfxtiles):
// each tile's key, file size and CRC, and the counts io::TileReloader sizes its buffers and the
// localizer's arena from, so a board's start-up reads this one small file instead of every tile
// (docs/LOCALIZATION.md section 3, "The tile-set index"). Versioned and checksummed; a tile is
// still checked (its own CRC) when it is loaded, and one that disagrees with its row is refused.
//
//   io::LocateTileIndex index;
//   io::indexLocateTiles(files, &index, &error);   // reads every tile (mapfix-db, once)
//   io::writeLocateTileIndex(io::locateTileIndexPath("district"), index, &error);
//   io::readLocateTileIndex(io::locateTileIndexPath("district"), &index, &error);   // a board
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "mapfix/io/locate_db.hpp"

namespace mapfix::io {

constexpr std::uint32_t kLocateTileIndexVersion = 1;
constexpr char kLocateTileIndexMagic[8] = {'M', 'F', 'X', 'T', 'I', 'L', 'E', 'S'};

// The file's header (40 bytes) then tile_count rows, sorted by (north, east). The CRC-32 covers
// the header (with its crc32 field 0) and the rows.
struct LocateTileIndexHeader {
  char magic[8];
  std::uint32_t version;
  std::uint32_t endian_marker;  // kLocateDbEndianMarker
  std::uint32_t tile_count;
  std::uint32_t crc32;
  double tile_size_m;
  std::uint32_t enhanced_bins;  // HashConfig::enhanced_bins of every tile (the localizer's series bins)
  std::uint32_t reserved;
};
static_assert(sizeof(LocateTileIndexHeader) == 40, "the header is a file record");

// One tile: its file and what Localizer::arenaBytes reads of it.
struct LocateTileIndexRow {
  std::int32_t north, east;
  std::uint64_t bytes;          // the file's size
  std::uint32_t payload_crc32;  // the tile header's (the CRC of everything after its header)
  std::uint32_t views, lines, bases;
  std::uint64_t series_bytes;
  std::uint32_t max_lines_per_view, max_edge;  // LocateDb::maxLinesPerView(), the largest DbLine::edge
};
static_assert(sizeof(LocateTileIndexRow) == 48, "a row is a file record");

struct LocateTileIndex {
  double tile_size_m = 0.0;
  std::uint32_t enhanced_bins = 0;
  std::vector<LocateTileIndexRow> rows;  // sorted by (north, east)
};

// <stem>.mfxtiles (not a tile name: findLocateTiles never takes it for a tile).
std::string locateTileIndexPath(const std::string& stem);
// The index beside a tile set given as a prefix (PREFIX.mfxtiles) or a directory (its one
// *.mfxtiles) and the tiles' stem; false when there is none (an old set: its tiles are read).
bool findLocateTileIndex(const std::string& set_path, std::string* index_path, std::string* stem);

// A tile's row from its loaded file.
LocateTileIndexRow locateTileIndexRow(const LoadedLocateDb& tile);
// Reads and checks the tiles (by key, as findLocateTiles lists them); false with *error for a
// corrupted tile, one that is not a tile or whose header's key is not its name's, or tiles whose
// configuration differs.
bool indexLocateTiles(const std::map<std::pair<std::int32_t, std::int32_t>, std::string>& files,
                      LocateTileIndex* out, std::string* error);
bool writeLocateTileIndex(const std::string& path, const LocateTileIndex& index, std::string* error);
// "PATH: reason" on failure: cannot be read, not a tile index, other version or byte order,
// truncated or too long, checksum mismatch, rows not sorted.
bool readLocateTileIndex(const std::string& path, LocateTileIndex* out, std::string* error);

}  // namespace mapfix::io
