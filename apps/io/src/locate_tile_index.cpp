// The tile-set index file: rows from the tiles (mapfix-db), written and read back with its checks.
#include "mapfix/io/locate_tile_index.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <cstddef>
#include <filesystem>

#include "mapfix/io/image_file.hpp"
#include "mapfix/io/locate_tiles.hpp"

namespace mapfix::io {

namespace {

namespace fs = std::filesystem;
constexpr const char* kIndexExtension = ".mfxtiles";

std::uint32_t indexCrc(LocateTileIndexHeader h, const std::vector<LocateTileIndexRow>& rows) {
  h.crc32 = 0;
  const std::uint32_t crc = mapfix::crc32(reinterpret_cast<const std::uint8_t*>(&h), sizeof h);
  return mapfix::crc32(reinterpret_cast<const std::uint8_t*>(rows.data()),
                       rows.size() * sizeof(LocateTileIndexRow), crc);
}

bool byKey(const LocateTileIndexRow& a, const LocateTileIndexRow& b) {
  return a.north != b.north ? a.north < b.north : a.east < b.east;
}

}  // namespace

std::string locateTileIndexPath(const std::string& stem) { return stem + kIndexExtension; }

bool findLocateTileIndex(const std::string& set_path, std::string* index_path, std::string* stem) {
  std::error_code ec;
  if (!fs::is_directory(set_path, ec)) {
    *stem = set_path;
    *index_path = locateTileIndexPath(set_path);
    return fs::is_regular_file(*index_path, ec);
  }
  std::vector<fs::path> found;
  for (const fs::directory_entry& entry : fs::directory_iterator(set_path, ec)) {
    if (entry.is_regular_file(ec) && entry.path().extension() == kIndexExtension)
      found.push_back(entry.path());
  }
  if (found.size() != 1) return false;  // none: an old set; several: findLocateTiles says which
  *index_path = found[0].string();
  *stem = (found[0].parent_path() / found[0].stem()).string();
  return true;
}

LocateTileIndexRow locateTileIndexRow(const LoadedLocateDb& tile) {
  const LocateDb& db = tile.db;
  LocateTileIndexRow r{};
  r.north = db.tile_north, r.east = db.tile_east;
  r.bytes = tile.bytes;
  std::memcpy(&r.payload_crc32, reinterpret_cast<const std::uint8_t*>(tile.storage.data()) +
                                    offsetof(LocateDbHeader, payload_crc32), sizeof r.payload_crc32);
  r.views = std::uint32_t(db.views.size()), r.lines = std::uint32_t(db.lines.size());
  r.bases = std::uint32_t(db.bases.size());
  r.series_bytes = db.series.size();
  r.max_lines_per_view = std::uint32_t(db.maxLinesPerView());
  for (const DbLine& l : db.lines) r.max_edge = std::max(r.max_edge, l.edge);
  return r;
}

bool indexLocateTiles(const std::map<std::pair<std::int32_t, std::int32_t>, std::string>& files,
                      LocateTileIndex* out, std::string* error) {
  *out = LocateTileIndex();
  if (files.empty()) return *error = "no tile to index", false;
  LoadedLocateDb first, tile;
  for (const auto& kv : files) {
    LoadedLocateDb& into = out->rows.empty() ? first : tile;
    if (!loadLocateDb(kv.second, &into, error)) return *error += " (not indexed)", false;
    if (!(into.db.tile_size_m > 0)) return *error = kv.second + ": not a tile (tile size 0)", false;
    if (const char* what = locateDbConfigDifference(first.db, into.db)) {
      *error = kv.second + ": its " + what + " differs from " + files.begin()->second + "'s (not indexed)";
      return false;
    }
    if (into.db.tile_north != kv.first.first || into.db.tile_east != kv.first.second)
      return *error = kv.second + ": its header's tile key is not its name's (not indexed)", false;
    out->rows.push_back(locateTileIndexRow(into));
  }
  out->tile_size_m = first.db.tile_size_m;
  out->enhanced_bins = first.db.hash.enhanced_bins;
  return true;
}

bool writeLocateTileIndex(const std::string& path, const LocateTileIndex& index, std::string* error) {
  LocateTileIndexHeader h{};
  std::memcpy(h.magic, kLocateTileIndexMagic, sizeof h.magic);
  h.version = kLocateTileIndexVersion;
  h.endian_marker = kLocateDbEndianMarker;
  h.tile_count = std::uint32_t(index.rows.size());
  h.tile_size_m = index.tile_size_m;
  h.enhanced_bins = index.enhanced_bins;
  std::vector<LocateTileIndexRow> rows = index.rows;
  std::sort(rows.begin(), rows.end(), byKey);
  h.crc32 = indexCrc(h, rows);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return *error = path + ": cannot write", false;
  bool written = std::fwrite(&h, sizeof h, 1, f) == 1;
  written =
      written && (rows.empty() || std::fwrite(rows.data(), sizeof rows[0], rows.size(), f) == rows.size());
  written = std::fclose(f) == 0 && written;
  if (!written) *error = path + ": write failed";
  return written;
}

bool readLocateTileIndex(const std::string& path, LocateTileIndex* out, std::string* error) {
  std::vector<std::uint8_t> bytes;
  std::string unread;  // the refusal says what the file is instead of the system's reason
  if (!readFileBytes(path, &bytes, &unread)) return *error = path + ": cannot read the tile index", false;
  const auto refuse = [&](const std::string& why) {
    return *error = path + ": tile index refused: " + why, false;
  };
  LocateTileIndexHeader h{};
  if (bytes.size() < sizeof h) return refuse("truncated (no header)");
  std::memcpy(&h, bytes.data(), sizeof h);
  if (std::memcmp(h.magic, kLocateTileIndexMagic, sizeof h.magic) != 0) return refuse("not a tile index");
  if (h.endian_marker != kLocateDbEndianMarker) return refuse("written on a machine of other byte order");
  if (h.version != kLocateTileIndexVersion)
    return refuse("version " + std::to_string(h.version) + ", this program reads version " +
                  std::to_string(kLocateTileIndexVersion));
  if (bytes.size() != sizeof h + std::size_t(h.tile_count) * sizeof(LocateTileIndexRow))
    return refuse(bytes.size() < sizeof h + std::size_t(h.tile_count) * sizeof(LocateTileIndexRow)
                      ? "truncated"
                      : "longer than its rows");
  std::vector<LocateTileIndexRow> rows(h.tile_count);
  if (!rows.empty()) std::memcpy(rows.data(), bytes.data() + sizeof h, rows.size() * sizeof rows[0]);
  if (indexCrc(h, rows) != h.crc32) return refuse("checksum mismatch (rewrite it: mapfix-db --tile-size)");
  if (rows.empty()) return refuse("no tile");
  if (!(h.tile_size_m > 0)) return refuse("tile size not positive");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (!byKey(rows[i - 1], rows[i])) return refuse("rows not sorted by tile");
  }
  out->tile_size_m = h.tile_size_m;
  out->enhanced_bins = h.enhanced_bins;
  out->rows = std::move(rows);
  return true;
}

}  // namespace mapfix::io
