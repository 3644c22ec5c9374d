// Tile reloads without heap allocation: sizing at init() from the tile set's index (or, for an old
// set without one, from every tile), POSIX reads into one preallocated buffer, and a merge written
// straight into the spare database buffer (the same bytes as mergeLocateDbs + serializeLocateDb,
// which allocate; tests compare the two).
#include "mapfix/io/tile_reloader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstddef>
#include <cstring>
#include <filesystem>

#include "mapfix/io/locate_tile_index.hpp"
#include "mapfix/io/tile_windows.hpp"

namespace mapfix::io {

namespace {

std::size_t padded(std::size_t bytes) { return (bytes + 7u) & ~std::size_t(7u); }

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Views are duplicates when their pose and kind are bit-identical (every tile is cut from one
// viewpoint list, so a view two margins share is the same bytes in both files).
std::uint64_t viewHash(const DbView& v) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  const auto* p = reinterpret_cast<const std::uint8_t*>(v.camera_T_model);
  for (std::size_t i = 0; i < sizeof v.camera_T_model; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return (h ^ v.kind) * 1099511628211ull;
}

bool sameView(const DbView& a, const DbView& b) {
  return a.kind == b.kind && std::memcmp(a.camera_T_model, b.camera_T_model, sizeof a.camera_T_model) == 0;
}

// The slot of the view's identity in the open-addressing table: the one holding an identical
// view, or the first empty one.
const DbView** findSlot(const DbView& v, std::vector<const DbView*>* slots) {
  const std::size_t mask = slots->size() - 1;
  for (std::size_t i = viewHash(v) & mask;; i = (i + 1) & mask) {
    const DbView*& s = (*slots)[i];
    if (s == nullptr || sameView(*s, v)) return &s;
  }
}

// Where each section of a database with these counts starts (the order of locate_db.hpp).
struct Layout {
  std::size_t views, lines, bases, keys, entries, series, end;
};
Layout layoutFor(const LocateDbCounts& c) {
  Layout l;
  l.views = sizeof(LocateDbHeader);
  l.lines = l.views + padded(std::size_t(c.views) * sizeof(DbView));
  l.bases = l.lines + padded(std::size_t(c.lines) * sizeof(DbLine));
  l.keys = l.bases + padded(std::size_t(c.bases) * sizeof(DbBasis));
  l.entries = l.keys + padded((std::size_t(c.keys) + 1) * sizeof(std::uint32_t));
  l.series = l.entries + padded(std::size_t(c.entries) * sizeof(std::uint32_t));
  l.end = l.series + padded(std::size_t(c.series) * c.series_length);
  return l;
}

// Where the next kept view of a merge goes: the counts of views, lines, bases and series written.
struct MergeCursor {
  std::size_t views = 0, lines = 0, bases = 0, series = 0;
};

// The kept view v of db written at the cursor with its lines, bases (pointing at it) and panorama
// series, its first indices re-pointed at the merged sections; the cursor advanced past it.
void copyView(const LocateDb& db, const DbView& v, const Layout& at, std::uint8_t* out, MergeCursor* c) {
  DbView nv = v;
  nv.first_line = std::uint32_t(c->lines);
  nv.first_basis = std::uint32_t(c->bases);
  nv.first_series = db.series_length == 0 ? 0 : std::uint32_t(c->series);
  std::memcpy(out + at.lines + c->lines * sizeof(DbLine), &db.lines[v.first_line],
              v.line_count * sizeof(DbLine));
  for (std::uint32_t b = 0; b < v.basis_count; ++b) {
    DbBasis nb = db.bases[v.first_basis + b];
    nb.view = std::uint32_t(c->views);
    std::memcpy(out + at.bases + (c->bases + b) * sizeof(DbBasis), &nb, sizeof nb);
  }
  if (ViewKind(v.kind) == ViewKind::kPanorama) {
    std::memcpy(out + at.series + c->series * db.series_length,
                db.series.data() + std::size_t(v.first_series) * db.series_length,
                std::size_t(v.line_count) * db.series_length);
    c->series += v.line_count;
  }
  std::memcpy(out + at.views + c->views * sizeof(DbView), &nv, sizeof nv);
  ++c->views, c->lines += v.line_count, c->bases += v.basis_count;
}

}  // namespace

TileWindow TileReloader::windowAround(double north_m, double east_m) const {
  TileWindow w = tileWindowAround(north_m, east_m, tile_size_m_, radius_m_);
  // Rounding can add a tile whose edge lies exactly at the radius (2R / T whole): not one more
  // than init() sized for.
  w.n1 = std::min(w.n1, w.n0 + window_edge_ - 1);
  w.e1 = std::min(w.e1, w.e0 + window_edge_ - 1);
  return w;
}

bool TileReloader::init(const std::string& path, double radius_m, const LocalizerConfig& localizer,
                        std::string* error) {
  const auto t0 = std::chrono::steady_clock::now();
  path_ = path;
  std::error_code ec;
  // The stem names missing tiles as loadLocateDbSource does.
  stem_ = std::filesystem::is_directory(path, ec) ? "" : path;
  tiles_.clear();
  init_files_.clear();
  std::vector<std::size_t> arena;  // Localizer::arenaBytes of each tile
  std::string index_path, stem;
  indexed_ = findLocateTileIndex(path, &index_path, &stem);
  if (!(indexed_ ? readIndex(index_path, stem, localizer, &arena, error)
                 : readEveryTile(localizer, &arena, error)))
    return false;
  radius_m_ = radius_m >= 0 ? radius_m : 0.5 * tile_size_m_;
  sizeForWindows(arena);
  init_ms_ = msSince(t0);
  return true;
}

bool TileReloader::readEveryTile(const LocalizerConfig& localizer, std::vector<std::size_t>* arena,
                                 std::string* error) {
  std::map<std::pair<std::int32_t, std::int32_t>, std::string> files;
  if (!findLocateTiles(path_, &files, error)) return false;
  LoadedLocateDb first, db;
  for (const auto& kv : files) {
    LoadedLocateDb& into = tiles_.empty() ? first : db;
    init_files_.push_back(kv.second);
    if (!loadLocateDb(kv.second, &into, error)) return *error += " (refused)", false;
    if (!(into.db.tile_size_m > 0)) return *error = kv.second + ": not a tile (tile size 0)", false;
    if (const char* what = locateDbConfigDifference(first.db, into.db)) {
      *error = kv.second + ": refused, its " + what + " differs from " + tiles_.front().path + "'s";
      return false;
    }
    tiles_.push_back(Tile{kv.first.first, kv.first.second, kv.second, into.bytes,
                          std::uint32_t(into.db.views.size()), std::uint32_t(into.db.bases.size()),
                          locateTileIndexRow(into).payload_crc32});
    arena->push_back(Localizer::arenaBytes(localizer, into.db));
  }
  tile_size_m_ = first.db.tile_size_m;
  return true;
}

namespace {

// Localizer::arenaBytes of an indexed tile without reading it: a stand-in database of the row's
// counts whose largest view and largest line edge are the row's (all that arenaBytes reads of the
// lines and views; the tests compare it with the tiles' own). The scratch only grows.
struct ArenaStandIn {
  std::vector<DbView> views;
  std::vector<DbLine> lines;
  std::vector<DbBasis> bases;
  std::vector<std::uint8_t> series;
  template <typename T>
  static Span<const T> first(std::vector<T>* v, std::size_t n) {
    if (v->size() < n) v->resize(n);
    return Span<const T>(v->data(), n);
  }
  std::size_t arenaBytes(const LocalizerConfig& config, const LocateTileIndexRow& row,
                         std::uint32_t enhanced_bins) {
    LocateDb db;
    db.views = first(&views, row.views);
    db.lines = first(&lines, row.lines);
    db.bases = first(&bases, row.bases);
    db.series = first(&series, row.series_bytes);
    db.hash.enhanced_bins = enhanced_bins;
    if (row.views > 0) views[0].line_count = row.max_lines_per_view;
    if (row.lines > 0) lines[0].edge = row.max_edge;
    const std::size_t bytes = Localizer::arenaBytes(config, db);
    if (row.views > 0) views[0].line_count = 0;
    if (row.lines > 0) lines[0].edge = 0;
    return bytes;
  }
};

}  // namespace

bool TileReloader::readIndex(const std::string& index_path, const std::string& stem,
                             const LocalizerConfig& localizer, std::vector<std::size_t>* arena,
                             std::string* error) {
  LocateTileIndex index;
  init_files_.push_back(index_path);
  if (!readLocateTileIndex(index_path, &index, error)) return false;
  ArenaStandIn stand_in;
  for (const LocateTileIndexRow& row : index.rows) {
    tiles_.push_back(Tile{row.north, row.east, locateTilePath(stem, row.north, row.east),
                          std::size_t(row.bytes), row.views, row.bases, row.payload_crc32});
    arena->push_back(stand_in.arenaBytes(localizer, row, index.enhanced_bins));
  }
  tile_size_m_ = index.tile_size_m;
  return true;
}

// The largest sum over every window of window_edge_ x window_edge_ tiles that holds a tile: a
// merged set is no larger than the sum of its tiles (views kept once, one key table).
void TileReloader::sizeForWindows(const std::vector<std::size_t>& arena) {
  // Tiles per axis within a radius: floor((x + r) / T) - floor((x - r) / T) + 1 <= ceil(2r / T) + 1.
  window_edge_ = std::int32_t(std::ceil(2.0 * radius_m_ / tile_size_m_ - 1e-9)) + 1;
  std::vector<TileTerms> terms(tiles_.size());
  for (std::size_t i = 0; i < tiles_.size(); ++i) {
    const Tile& t = tiles_[i];
    terms[i] = TileTerms{t.north, t.east, padded(t.bytes), t.views, t.bases, arena[i]};
  }
  const TileWindowSums most = largestTileWindow(terms, window_edge_);
  localizer_bytes_ = most.arena;
  sizeFor(std::size_t(window_edge_) * std::size_t(window_edge_), most.views, most.bases, most.bytes);
}

void TileReloader::sizeFor(std::size_t window_tiles, std::size_t views, std::size_t bases,
                           std::size_t bytes) {
  read_storage_.assign(bytes / 8, 0);
  merged_capacity_ = bytes;
  for (Side& s : side_) {
    s.storage.assign(bytes / 8, 0);
    s.loaded.reserve(window_tiles);
    s.db = LocateDb();
    s.window = TileWindow();
  }
  read_dbs_.assign(window_tiles, LocateDb());
  basis_base_.assign(window_tiles, 0);
  std::size_t slots = 16;
  while (slots < 2 * views) slots *= 2;  // at most half full: short probes
  view_slots_.assign(slots, nullptr);
  basis_map_.assign(bases, 0);
  active_ = 0;
}

bool TileReloader::readTile(const Tile& tile, std::uint64_t* buffer, std::size_t capacity, LocateDb* db,
                            std::string* error) {
  auto* at = reinterpret_cast<std::uint8_t*>(buffer);
  const int fd = ::open(tile.path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return *error = tile.path + ": cannot open: " + std::strerror(errno), false;
  struct stat st{};
  bool read_all = ::fstat(fd, &st) == 0 && std::size_t(st.st_size) == tile.bytes && tile.bytes <= capacity;
  for (std::size_t done = 0; read_all && done < tile.bytes;) {
    const ssize_t n = ::read(fd, at + done, tile.bytes - done);
    if (n < 0 && errno == EINTR) continue;
    read_all = n > 0;
    done += read_all ? std::size_t(n) : 0;
  }
  ::close(fd);
  if (!read_all) {
    *error = tile.path + (indexed_ ? ": refused: its size is not the tile index's (or it cannot be read)"
                                   : ": refused: its size changed since start-up (or it cannot be read)");
    return false;
  }
  std::uint32_t crc = 0;  // the header's: the tile's own check (bindLocateDb) is against it
  std::memcpy(&crc, at + offsetof(LocateDbHeader, payload_crc32), sizeof crc);
  if (crc != tile.payload_crc32) {
    *error = tile.path + (indexed_ ? ": refused: its CRC is not the tile index's (a tile of another build?)"
                                   : ": refused: it changed since start-up");
    return false;
  }
  const char* reason = "";
  if (!ok(bindLocateDb(Span<const std::uint8_t>(at, tile.bytes), db, &reason)))
    return *error = tile.path + ": " + reason + " (refused)", false;
  // The scratch was sized from init's counts: a tile rewritten to the same size is refused too.
  if (db->views.size() != tile.views || db->bases.size() != tile.bases)
    return *error = tile.path + ": refused: it changed since start-up", false;
  return true;
}

const TileReloader::Tile* TileReloader::find(std::int32_t north, std::int32_t east) const {
  const auto it = std::lower_bound(tiles_.begin(), tiles_.end(), std::make_pair(north, east),
                                   [](const Tile& t, const std::pair<std::int32_t, std::int32_t>& k) {
                                     return std::make_pair(t.north, t.east) < k;
                                   });
  return it != tiles_.end() && it->north == north && it->east == east ? &*it : nullptr;
}

bool TileReloader::load(double north_m, double east_m, std::string* error) {
  const auto t0 = std::chrono::steady_clock::now();
  const TileWindow w = windowAround(north_m, east_m);
  Side& side = side_[1 - active_];
  side.loaded.clear();
  for (std::int32_t n = w.n0; n <= w.n1; ++n) {
    for (std::int32_t e = w.e0; e <= w.e1; ++e) {
      if (const Tile* t = find(n, e)) side.loaded.push_back(std::uint32_t(t - tiles_.data()));
    }
  }
  const std::size_t count = side.loaded.size();
  if (count == 0) return *error = path_ + ": no tile within the radius of the position estimate", false;
  side.duplicate_views = 0;
  if (count == 1) {  // one tile is used as it is: read straight into the spare buffer
    const Tile& t = tiles_[side.loaded[0]];
    if (!readTile(t, side.storage.data(), merged_capacity_, &side.db, error)) return false;
    side.bytes = t.bytes;
  } else {
    std::size_t offset = 0;
    for (std::size_t d = 0; d < count; ++d) {
      const Tile& t = tiles_[side.loaded[d]];
      if (!readTile(t, read_storage_.data() + offset / 8, readCapacityBytes() - offset, &read_dbs_[d], error))
        return false;
      offset += padded(t.bytes);
    }
    if (!mergeInto(count, &side, error)) return false;
  }
  side.window = w;
  side.views = side.db.views.size();
  side.load_ms = msSince(t0);
  return true;
}

// Pass 1 of a merge: which views stay (the first copy of each), the merged basis of every kept
// basis, and the merged counts; refuses a tile whose configuration differs from the first's.
bool TileReloader::countKept(std::size_t count, Side* side, LocateDbCounts* c, std::string* error) {
  const LocateDb& first = read_dbs_[0];
  c->keys = std::uint32_t(first.key_offsets.size() - 1);
  c->series_length = 2 * first.hash.enhanced_bins;
  std::fill(view_slots_.begin(), view_slots_.end(), nullptr);
  std::size_t map_at = 0;
  for (std::size_t d = 0; d < count; ++d) {
    const LocateDb& db = read_dbs_[d];
    if (const char* what = locateDbConfigDifference(first, db))
      return *error = tiles_[side->loaded[d]].path + ": refused, its " + what + " differs", false;
    basis_base_[d] = map_at;
    std::fill(basis_map_.begin() + std::ptrdiff_t(map_at),
              basis_map_.begin() + std::ptrdiff_t(map_at + db.bases.size()), UINT32_MAX);
    for (const DbView& v : db.views) {
      const DbView** slot = findSlot(v, &view_slots_);
      if (*slot != nullptr) {
        ++side->duplicate_views;
        continue;
      }
      *slot = &v;
      for (std::uint32_t b = 0; b < v.basis_count; ++b) basis_map_[map_at + v.first_basis + b] = c->bases++;
      ++c->views;
      c->lines += v.line_count;
      if (ViewKind(v.kind) == ViewKind::kPanorama) c->series += v.line_count;
    }
    for (const std::uint32_t e : db.entries) c->entries += basis_map_[map_at + e] != UINT32_MAX;
    map_at += db.bases.size();
  }
  return true;
}

// The conventional table in CSR form: per key, the tiles' entries in tile order (mergeLocateDbs'
// order), each as its merged basis; the entries of dropped bases left out.
void TileReloader::mergeTable(std::size_t count, std::uint32_t keys, std::uint32_t* offsets,
                              std::uint32_t* entries) const {
  std::uint32_t n = 0;
  for (std::uint32_t k = 0; k < keys; ++k) {
    offsets[k] = n;
    for (std::size_t d = 0; d < count; ++d) {
      const LocateDb& db = read_dbs_[d];
      for (std::uint32_t i = db.key_offsets[k]; i < db.key_offsets[k + 1]; ++i) {
        const std::uint32_t m = basis_map_[basis_base_[d] + db.entries[i]];
        if (m != UINT32_MAX) entries[n++] = m;
      }
    }
  }
  offsets[keys] = n;
}

bool TileReloader::mergeInto(std::size_t count, Side* side, std::string* error) {
  LocateDbCounts c;
  if (!countKept(count, side, &c, error)) return false;
  const Layout at = layoutFor(c);
  if (at.end > merged_capacity_) return *error = "merged tiles larger than sized at start-up", false;
  auto* out = reinterpret_cast<std::uint8_t*>(side->storage.data());
  std::memset(out, 0, at.end);  // the padding too: the CRC covers it
  // Pass 2: the kept views with their lines, bases and series, re-indexed.
  MergeCursor cursor;
  for (std::size_t d = 0; d < count; ++d) {
    for (const DbView& v : read_dbs_[d].views) {
      if (*findSlot(v, &view_slots_) != &v) continue;  // a later copy
      copyView(read_dbs_[d], v, at, out, &cursor);
    }
  }
  mergeTable(count, c.keys, reinterpret_cast<std::uint32_t*>(out + at.keys),
             reinterpret_cast<std::uint32_t*>(out + at.entries));
  const LocateDb& first = read_dbs_[0];
  LocateDbHeader h = makeLocateDbHeader(c, first.hash, first.up);
  h.tile_north = first.tile_north, h.tile_east = first.tile_east, h.tile_size_m = first.tile_size_m;
  setWallDirections(&h, first.wall_azimuth_rad, first.wall_direction_count);
  setMapSigma(&h, first.map_sigma_m);
  setModelEdgeCount(&h, first.model_edge_count);
  h.payload_crc32 = crc32(out + sizeof h, at.end - sizeof h);
  std::memcpy(out, &h, sizeof h);
  const char* reason = "";
  if (!ok(bindLocateDb(Span<const std::uint8_t>(out, at.end), &side->db, &reason)))
    return *error = path_ + ": merged: " + reason, false;
  side->bytes = at.end;
  return true;
}

std::string TileReloader::sizing() const {
  char text[200];
  std::snprintf(
      text, sizeof text,
      "buffers for up to %d x %d tiles: 2 x %.2f MB merged, %.2f MB read, %.2f MB localizer; %zu tiles "
      "%s in %.1f ms",
      window_edge_, window_edge_, double(merged_capacity_) / 1e6, double(readCapacityBytes()) / 1e6,
      double(localizer_bytes_) / 1e6, tiles_.size(), indexed_ ? "from the index" : "checked", init_ms_);
  return text;
}

void TileReloader::swap() { active_ = 1 - active_; }

LocateTileReport TileReloader::report() const {
  const Side& s = side_[active_];
  LocateTileReport r;
  r.tiled = true;
  r.tile_size_m = tile_size_m_;
  for (const std::uint32_t i : s.loaded) r.loaded.push_back(tiles_[i].path);
  for (std::int32_t n = s.window.n0; n <= s.window.n1; ++n) {
    for (std::int32_t e = s.window.e0; e <= s.window.e1; ++e) {
      r.around.emplace_back(n, e);
      const bool have = std::any_of(s.loaded.begin(), s.loaded.end(), [&](std::uint32_t i) {
        return tiles_[i].north == n && tiles_[i].east == e;
      });
      if (have) continue;
      r.missing.push_back(stem_.empty() ? "tile n" + std::to_string(n) + " e" + std::to_string(e)
                                        : locateTilePath(stem_, n, e));
    }
  }
  r.views = s.views;
  r.duplicate_views = s.duplicate_views;
  r.bytes = s.bytes;
  r.load_ms = s.load_ms;
  return r;
}

}  // namespace mapfix::io
