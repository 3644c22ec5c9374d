#pragma once
// The localization database file (docs/LOCALIZATION.md, "File format"): one versioned, checksummed
// blob of flat arrays. apps/io writes it; bindLocateDb() checks a loaded copy and points spans
// into it, so a board reads the file into one preallocated buffer and queries it in place.
//
//   header (LocateDbHeader, 192 bytes)
//   views   DbView[view_count]
//   lines   DbLine[line_count]          per view, left to right (panoramas: by azimuth)
//   bases   DbBasis[basis_count]        conventional bases, per view
//   keys    uint32[key_count + 1]       CSR offsets into entries, one run per conventional key
//   entries uint32[entry_count]         basis indices
//   series  uint8[series_count * series_length]   enhanced series, one per panorama line
//
// Every section starts at a multiple of 8 bytes (zero padding). Little-endian only: the header's
// endian marker refuses a file from a big-endian writer. The CRC-32 (IEEE 802.3, as zlib) covers
// everything after the header.
#include <cstddef>
#include <cstdint>

#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/locate/locate_types.hpp"

namespace mapfix {

constexpr std::uint32_t kLocateDbVersion = 1;
constexpr std::uint32_t kLocateDbEndianMarker = 0x01020304u;
constexpr char kLocateDbMagic[8] = {'M', 'F', 'X', 'L', 'O', 'C', 'D', 'B'};

struct LocateDbHeader {
  char magic[8];
  std::uint32_t version;
  std::uint32_t header_bytes;
  std::uint64_t payload_bytes;
  std::uint32_t payload_crc32;
  std::uint32_t endian_marker;
  std::uint32_t view_count, line_count, basis_count, key_count, entry_count, series_count, series_length;
  std::uint32_t up_axis;  // UpAxis
  double min_basis_length, min_basis_separation, conventional_range, conventional_bin;
  std::uint32_t enhanced_bins, max_bases_per_view;
  // Tile: the views of this file have their camera centres in [x0, x0 + size) x [y0, y0 + size) of
  // the two horizontal level axes (north, east); size 0 = one file for the whole model.
  std::int32_t tile_north, tile_east;
  double tile_size_m;
  double min_series_length;  // HashConfig::min_series_length
  // reserved[0]: how many dominant horizontal wall directions follow (0 = none: files before
  // session 8), reserved[1..4]: their level azimuths in [0, pi) (LocateDb::wall_azimuth_rad).
  // reserved[5]: the map's error in metres (LocateDb::map_sigma_m; 0 = unknown: files before session 9).
  // reserved[6]: the model's edge count (LocateDb::model_edge_count; 0 = unknown: files before session 13).
  double reserved[8];
};
static_assert(sizeof(LocateDbHeader) == 192, "the header is a file record");

struct LocateDbCounts {
  std::uint32_t views = 0, lines = 0, bases = 0, keys = 0, entries = 0, series = 0, series_length = 0;
};

// The bound database: spans into the caller's buffer (which must outlive it).
struct LocateDb {
  Span<const DbView> views;
  Span<const DbLine> lines;
  Span<const DbBasis> bases;
  Span<const std::uint32_t> key_offsets;  // key_count + 1
  Span<const std::uint32_t> entries;
  Span<const std::uint8_t> series;
  std::uint32_t series_length = 0;
  HashConfig hash;
  UpAxis up = UpAxis::kPosZ;
  std::int32_t tile_north = 0, tile_east = 0;
  double tile_size_m = 0.0;
  // The model's dominant horizontal wall directions, level azimuths (north = 0, east = pi / 2) in
  // [0, pi), area-weighted over the wall faces (the sweep resection's vanishing points); 0: none.
  static constexpr std::uint32_t kMaxWallDirections = 4;
  std::uint32_t wall_direction_count = 0;
  double wall_azimuth_rad[kMaxWallDirections] = {0.0, 0.0, 0.0, 0.0};
  // The map's error as its maker knows it (metres; mapfix-db --map-sigma), what the located poses'
  // covariance holds when LocalizerConfig::covariance_map_sigma_m is 0; 0: unknown.
  double map_sigma_m = 0.0;
  // How many edges the model it was built from has (every file mapfix-db read, in order): the model a
  // locator weighs poses against must have exactly these (a file appended after them would add
  // outline and occluders the per-line checks cannot see); 0: unknown.
  std::uint32_t model_edge_count = 0;

  std::size_t maxLinesPerView() const;
  Span<const DbLine> viewLines(std::uint32_t view) const;
  std::uint32_t viewOfLine(std::uint32_t line) const;  // the view whose lines hold index `line`
  const std::uint8_t* lineSeries(std::uint32_t view, std::uint32_t line_in_view) const;
};

std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc = 0);

// Bytes of each section and of the whole file for these counts.
std::size_t locateDbPayloadBytes(const LocateDbCounts& counts);
// A header for the counts and configuration (crc and payload size still to fill by the writer).
LocateDbHeader makeLocateDbHeader(const LocateDbCounts& counts, const HashConfig& hash, UpAxis up);
// The wall directions into the header's reserved doubles (at most LocateDb::kMaxWallDirections).
void setWallDirections(LocateDbHeader* header, const double* azimuth_rad, std::uint32_t count);
// The map's error (metres, LocateDb::map_sigma_m) into the header's reserved[5].
void setMapSigma(LocateDbHeader* header, double map_sigma_m);
void setModelEdgeCount(LocateDbHeader* header, std::uint32_t edge_count);

// Checks and binds a whole file image; the buffer must be 8-byte aligned. On failure `reason`
// points at a static sentence ("truncated: ...", "checksum mismatch", "version 2, this program
// reads version 1", ...). No allocation.
[[nodiscard]] Status bindLocateDb(Span<const std::uint8_t> bytes, LocateDb* db, const char** reason);

}  // namespace mapfix
