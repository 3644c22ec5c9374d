// The database file: serialization with the header and CRC of core/locate/locate_db.hpp, loading
// into one aligned buffer, and the tile naming scheme.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "mapfix/io/image_file.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/locate/hashing.hpp"

namespace mapfix::io {

namespace {

template <typename T>
void appendSection(const std::vector<T>& records, std::vector<std::uint8_t>* bytes) {
  const std::size_t n = records.size() * sizeof(T);
  const std::size_t at = bytes->size();
  bytes->resize(at + ((n + 7u) & ~std::size_t(7u)), 0);
  if (n > 0) std::memcpy(bytes->data() + at, records.data(), n);
}

}  // namespace

std::vector<std::uint8_t> serializeLocateDb(const LocateDbData& d) {
  LocateDbCounts c;
  c.views = std::uint32_t(d.views.size());
  c.lines = std::uint32_t(d.lines.size());
  c.bases = std::uint32_t(d.bases.size());
  c.keys = std::uint32_t(d.key_offsets.empty() ? 0 : d.key_offsets.size() - 1);
  c.entries = std::uint32_t(d.entries.size());
  c.series_length = 2 * d.hash.enhanced_bins;
  c.series = std::uint32_t(d.series.size() / c.series_length);
  LocateDbHeader h = makeLocateDbHeader(c, d.hash, d.up);
  h.tile_north = d.tile_north;
  h.tile_east = d.tile_east;
  h.tile_size_m = d.tile_size_m;
  setWallDirections(&h, d.wall_azimuth_rad.data(), std::uint32_t(d.wall_azimuth_rad.size()));
  setMapSigma(&h, d.map_sigma_m);
  setModelEdgeCount(&h, d.model_edge_count);
  std::vector<std::uint8_t> bytes(sizeof h, 0);
  appendSection(d.views, &bytes);
  appendSection(d.lines, &bytes);
  appendSection(d.bases, &bytes);
  appendSection(d.key_offsets, &bytes);
  appendSection(d.entries, &bytes);
  appendSection(d.series, &bytes);
  h.payload_crc32 = crc32(bytes.data() + sizeof h, bytes.size() - sizeof h);
  std::memcpy(bytes.data(), &h, sizeof h);
  return bytes;
}

bool writeLocateDb(const std::string& path, const LocateDbData& data, std::string* error) {
  const std::vector<std::uint8_t> bytes = serializeLocateDb(data);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    *error = path + ": cannot create";
    return false;
  }
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed) *error = path + ": write failed";
  return written && closed;
}

bool bindLocateDbBytes(const std::vector<std::uint8_t>& bytes, LoadedLocateDb* out, std::string* error) {
  out->storage.assign((bytes.size() + 7) / 8, 0);
  if (!bytes.empty()) std::memcpy(out->storage.data(), bytes.data(), bytes.size());
  out->bytes = bytes.size();
  const char* reason = "";
  const Span<const std::uint8_t> view(
      static_cast<const std::uint8_t*>(static_cast<const void*>(out->storage.data())), bytes.size());
  if (!ok(bindLocateDb(view, &out->db, &reason))) {
    *error = reason;
    return false;
  }
  return true;
}

bool loadLocateDb(const std::string& path, LoadedLocateDb* out, std::string* error) {
  std::vector<std::uint8_t> bytes;
  std::string why;
  if (!readFileBytes(path, &bytes, &why)) {
    *error = path + ": cannot open";  // the wording the tile refusals and the tests expect
    return false;
  }
  if (!bindLocateDbBytes(bytes, out, &why)) {
    *error = path + ": " + why;
    return false;
  }
  return true;
}

std::string locateTilePath(const std::string& stem, std::int32_t north, std::int32_t east) {
  return stem + "_n" + std::to_string(north) + "_e" + std::to_string(east) + ".mfxdb";
}

TileWindow tileWindowAround(double north_m, double east_m, double tile_size_m, double radius_m) {
  TileWindow w;
  w.n0 = std::int32_t(std::floor((north_m - radius_m) / tile_size_m));
  w.n1 = std::int32_t(std::floor((north_m + radius_m) / tile_size_m));
  w.e0 = std::int32_t(std::floor((east_m - radius_m) / tile_size_m));
  w.e1 = std::int32_t(std::floor((east_m + radius_m) / tile_size_m));
  return w;
}

std::vector<std::pair<std::int32_t, std::int32_t>> locateTilesAround(double north_m, double east_m,
                                                                     double tile_size_m, double radius_m) {
  const TileWindow w = tileWindowAround(north_m, east_m, tile_size_m, radius_m);
  std::vector<std::pair<std::int32_t, std::int32_t>> tiles;
  for (std::int32_t n = w.n0; n <= w.n1; ++n) {
    for (std::int32_t e = w.e0; e <= w.e1; ++e) tiles.emplace_back(n, e);
  }
  return tiles;
}

}  // namespace mapfix::io
