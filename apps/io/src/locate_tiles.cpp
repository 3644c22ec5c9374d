// Tile sets: finding a tile set's files, loading those around a position estimate, and merging
// their views into one database (rebuilt table) that binds like a single file.
#include "mapfix/io/locate_tiles.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <utility>

#include "mapfix/io/locate_tile_index.hpp"

namespace mapfix::io {

namespace {

namespace fs = std::filesystem;

using TileKey = std::pair<std::int32_t, std::int32_t>;

// "<stem>_n<N>_e<E>.mfxdb" -> stem and key; false for any other name.
bool parseTileName(const std::string& name, std::string* stem, TileKey* key) {
  const std::string ext = ".mfxdb";
  if (name.size() <= ext.size() || name.compare(name.size() - ext.size(), ext.size(), ext) != 0) return false;
  const std::string base = name.substr(0, name.size() - ext.size());
  const std::size_t e_at = base.rfind("_e");
  const std::size_t n_at = e_at == std::string::npos ? std::string::npos : base.rfind("_n", e_at);
  if (n_at == std::string::npos || n_at == 0) return false;
  int n = 0, e = 0, used = 0;
  const std::string digits = base.substr(n_at);
  if (std::sscanf(digits.c_str(), "_n%d_e%d%n", &n, &e, &used) != 2 || std::size_t(used) != digits.size())
    return false;
  *stem = base.substr(0, n_at);
  *key = {n, e};
  return locateTilePath(*stem, n, e) == base + ext;  // no "+1" or "01": the name the writer makes
}

}  // namespace

bool findLocateTiles(const std::string& path, std::map<TileKey, std::string>* tiles, std::string* error) {
  std::error_code ec;
  const bool is_dir = fs::is_directory(path, ec);
  const fs::path dir = is_dir ? fs::path(path) : fs::path(path).parent_path();
  const std::string want_stem = is_dir ? "" : fs::path(path).filename().string();
  std::set<std::string> stems;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir.empty() ? fs::path(".") : dir, ec)) {
    std::string stem;
    TileKey key;
    if (!entry.is_regular_file(ec) || !parseTileName(entry.path().filename().string(), &stem, &key)) continue;
    if (!is_dir && stem != want_stem) continue;
    stems.insert(stem);
    (*tiles)[key] = dir.empty() ? entry.path().filename().string() : entry.path().string();  // as given
  }
  if (stems.size() > 1) {
    *error = path + ": holds " + std::to_string(stems.size()) + " tile sets (" + *stems.begin() + ", " +
             *stems.rbegin() + ", ...): give a prefix";
    return false;
  }
  if (tiles->empty()) {
    *error =
        path + ": no database file and no tiles " + (is_dir ? path + "/NAME" : path) + "_n<N>_e<E>.mfxdb";
    return false;
  }
  return true;
}

namespace {

bool readHeader(const std::string& path, LocateDbHeader* h, std::string* error) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  const bool read = f != nullptr && std::fread(h, sizeof *h, 1, f) == 1;
  if (f != nullptr) std::fclose(f);
  if (!read) *error = path + ": cannot read a database header";
  return read;
}

}  // namespace

namespace {

// A set's tiles by key, from its index when it has one (rows: the index's, to check each loaded
// tile against) or else from the file names (rows empty), and the tile size (the index's, or the
// first tile header's).
struct TileSetFiles {
  std::map<TileKey, std::string> files;
  std::vector<LocateTileIndexRow> rows;  // sorted by key; empty without an index
  double tile_size_m = 0.0;
};

bool listTileSet(const std::string& path, TileSetFiles* out, std::string* error) {
  std::string index_path, stem;
  if (findLocateTileIndex(path, &index_path, &stem)) {
    LocateTileIndex index;
    if (!readLocateTileIndex(index_path, &index, error)) return false;  // refused by name, not replaced
    for (const LocateTileIndexRow& r : index.rows)
      out->files[{r.north, r.east}] = locateTilePath(stem, r.north, r.east);
    out->rows = std::move(index.rows);
    out->tile_size_m = index.tile_size_m;
    return true;
  }
  LocateDbHeader header{};
  if (!findLocateTiles(path, &out->files, error) || !readHeader(out->files.begin()->second, &header, error))
    return false;
  out->tile_size_m = header.tile_size_m;
  return true;
}

const LocateTileIndexRow* rowOf(const std::vector<LocateTileIndexRow>& rows, const TileKey& key) {
  const auto it = std::lower_bound(
      rows.begin(), rows.end(), key,
      [](const LocateTileIndexRow& r, const TileKey& k) { return TileKey(r.north, r.east) < k; });
  return it != rows.end() && it->north == key.first && it->east == key.second ? &*it : nullptr;
}

// A loaded tile against its index row (as io::TileReloader checks it): false with *error.
bool matchesRow(const std::string& path, const LoadedLocateDb& tile, const LocateTileIndexRow* row,
                std::string* error) {
  if (row == nullptr) return true;
  const LocateTileIndexRow got = locateTileIndexRow(tile);
  if (got.bytes != row->bytes) return *error = path + ": refused: its size is not the tile index's", false;
  if (got.payload_crc32 != row->payload_crc32)
    return *error = path + ": refused: its CRC is not the tile index's (a tile of another build?)", false;
  return true;
}

}  // namespace

const char* locateDbConfigDifference(const LocateDb& a, const LocateDb& b) {
  if (a.up != b.up) return "up axis";
  if (a.tile_size_m != b.tile_size_m) return "tile size";
  if (a.series_length != b.series_length || a.hash.enhanced_bins != b.hash.enhanced_bins)
    return "enhanced bins";
  if (a.key_offsets.size() != b.key_offsets.size() ||
      a.hash.conventional_range != b.hash.conventional_range ||
      a.hash.conventional_bin != b.hash.conventional_bin)
    return "conventional table (range, bin)";
  if (a.hash.min_basis_length != b.hash.min_basis_length ||
      a.hash.min_basis_separation != b.hash.min_basis_separation ||
      a.hash.max_bases_per_view != b.hash.max_bases_per_view)
    return "basis selection (min length, separation, bases per view)";
  if (a.hash.min_series_length != b.hash.min_series_length) return "min series length";
  if (a.model_edge_count != b.model_edge_count) return "model (its edge count)";
  return nullptr;
}

namespace {

// The identity of a view for duplicate removal: every tile is cut from the same viewpoint list,
// so a view in two tiles' margins is bit-identical in both.
std::vector<std::uint8_t> viewIdentity(const DbView& v) {
  std::vector<std::uint8_t> id(sizeof v.camera_T_model + sizeof v.kind);
  std::memcpy(id.data(), v.camera_T_model, sizeof v.camera_T_model);
  std::memcpy(id.data() + sizeof v.camera_T_model, &v.kind, sizeof v.kind);
  return id;
}

// Appends one database's views (but those already present) to *out; basis_map[old basis] = new
// basis or UINT32_MAX for a dropped view's bases.
void appendViews(const LocateDb& db, std::set<std::vector<std::uint8_t>>* seen, LocateDbData* out,
                 std::vector<std::uint32_t>* basis_map, std::size_t* duplicates) {
  basis_map->assign(db.bases.size(), UINT32_MAX);
  for (std::size_t i = 0; i < db.views.size(); ++i) {
    DbView v = db.views[i];
    if (!seen->insert(viewIdentity(v)).second) {
      ++*duplicates;
      continue;
    }
    const auto view = std::uint32_t(out->views.size());
    const std::uint32_t first_basis = v.first_basis, first_line = v.first_line, first_series = v.first_series;
    v.first_line = std::uint32_t(out->lines.size());
    v.first_basis = std::uint32_t(out->bases.size());
    v.first_series = db.series_length == 0 ? 0 : std::uint32_t(out->series.size() / db.series_length);
    out->lines.insert(out->lines.end(), db.lines.begin() + first_line,
                      db.lines.begin() + first_line + v.line_count);
    for (std::uint32_t b = 0; b < v.basis_count; ++b) {
      (*basis_map)[first_basis + b] = std::uint32_t(out->bases.size());
      DbBasis basis = db.bases[first_basis + b];
      basis.view = view;
      out->bases.push_back(basis);
    }
    if (ViewKind(v.kind) == ViewKind::kPanorama) {
      const std::uint8_t* s = db.series.data() + std::size_t(first_series) * db.series_length;
      out->series.insert(out->series.end(), s, s + std::size_t(v.line_count) * db.series_length);
    }
    out->views.push_back(v);
  }
}

// The files into *out: one as it is, several merged; each checked against its index row (rows[i],
// nullptr without an index).
bool loadTiles(const LocateDbSource& source, const std::vector<std::string>& paths,
               const std::vector<const LocateTileIndexRow*>& rows, LoadedLocateDb* out,
               std::size_t* duplicate_views, std::string* error) {
  if (paths.size() == 1)
    return (loadLocateDb(paths[0], out, error) || (*error += " (refused)", false)) &&
           matchesRow(paths[0], *out, rows[0], error);
  std::vector<LoadedLocateDb> tiles(paths.size());
  std::vector<const LocateDb*> dbs;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    if (!loadLocateDb(paths[i], &tiles[i], error)) return *error += " (refused)", false;
    if (!matchesRow(paths[i], tiles[i], rows[i], error)) return false;
    dbs.push_back(&tiles[i].db);
  }
  LocateDbData merged;
  if (!mergeLocateDbs(dbs, paths, &merged, duplicate_views, error)) return false;
  tiles.clear();
  std::string why;
  if (!bindLocateDbBytes(serializeLocateDb(merged), out, &why))
    return *error = source.path + ": merged: " + why, false;
  return true;
}

}  // namespace

std::string LocateTileReport::summary() const {
  char head[160];
  std::snprintf(head, sizeof head, "%zu tile%s of %g m loaded (%zu views, %zu shared, %.2f MB, %.1f ms)",
                loaded.size(), loaded.size() == 1 ? "" : "s", tile_size_m, views, duplicate_views,
                double(bytes) / 1e6, load_ms);
  std::string out = head;
  for (const std::string& f : loaded) out += "\n  loaded  " + f;
  for (const std::string& f : missing) out += "\n  missing " + f + " (no such tile: the edge of the map?)";
  return out;
}

bool parseLocateNear(const std::string& text, LocateDbSource* source, std::string* error) {
  double n = 0, e = 0, r = -1;
  int used = 0;
  const int got = std::sscanf(text.c_str(), "%lf,%lf%n,%lf%n", &n, &e, &used, &r, &used);
  if (got < 2 || std::size_t(used) != text.size() || !std::isfinite(n) || !std::isfinite(e) ||
      (got == 3 && !(r >= 0 && std::isfinite(r)))) {
    *error = "--near wants N,E or N,E,RADIUS (metres, level frame), got '" + text + "'";
    return false;
  }
  source->near_set = true;
  source->north_m = n;
  source->east_m = e;
  if (got == 3) source->radius_m = r;
  return true;
}

bool mergeLocateDbs(const std::vector<const LocateDb*>& dbs, const std::vector<std::string>& names,
                    LocateDbData* out, std::size_t* duplicate_views, std::string* error) {
  if (dbs.empty()) return *error = "no database to merge", false;
  const LocateDb& first = *dbs.front();
  *out = LocateDbData();
  out->hash = first.hash;
  out->up = first.up;
  out->tile_north = first.tile_north;
  out->tile_east = first.tile_east;
  out->tile_size_m = first.tile_size_m;
  out->wall_azimuth_rad.assign(first.wall_azimuth_rad, first.wall_azimuth_rad + first.wall_direction_count);
  out->map_sigma_m = first.map_sigma_m;
  out->model_edge_count = first.model_edge_count;
  *duplicate_views = 0;
  std::set<std::vector<std::uint8_t>> seen;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> keyed;  // (key, merged basis)
  std::vector<std::uint32_t> basis_map;
  for (std::size_t d = 0; d < dbs.size(); ++d) {
    const LocateDb& db = *dbs[d];
    if (const char* what = locateDbConfigDifference(first, db)) {
      *error = names[d] + ": refused, its " + what + " differs from " + names[0] +
               "'s (tiles of one set are built with the same mapfix-db options)";
      return false;
    }
    appendViews(db, &seen, out, &basis_map, duplicate_views);
    for (std::size_t k = 0; k + 1 < db.key_offsets.size(); ++k) {
      for (std::uint32_t i = db.key_offsets[k]; i < db.key_offsets[k + 1]; ++i) {
        if (basis_map[db.entries[i]] != UINT32_MAX)
          keyed.emplace_back(std::uint32_t(k), basis_map[db.entries[i]]);
      }
    }
  }
  // The table in CSR form again, as buildLocateDb writes it.
  out->key_offsets.assign(first.key_offsets.size(), 0);
  for (const auto& kv : keyed) ++out->key_offsets[kv.first + 1];
  for (std::size_t k = 0; k + 1 < out->key_offsets.size(); ++k)
    out->key_offsets[k + 1] += out->key_offsets[k];
  out->entries.assign(keyed.size(), 0);
  std::vector<std::uint32_t> fill(out->key_offsets.begin(), out->key_offsets.end() - 1);
  for (const auto& kv : keyed) out->entries[fill[kv.first]++] = kv.second;
  return true;
}

bool hasLocateTileAround(const LocateDbSource& source, std::string* error, bool* refused) {
  std::string index_path, stem;
  LocateTileIndex index;
  std::map<TileKey, std::string> files;
  LocateDbHeader header{};
  const bool indexed = findLocateTileIndex(source.path, &index_path, &stem);
  if (refused != nullptr) *refused = indexed;  // until the index is read
  if (indexed ? !readLocateTileIndex(index_path, &index, error)
              : !findLocateTiles(source.path, &files, error) ||
                    !readHeader(files.begin()->second, &header, error))
    return false;
  if (refused != nullptr) *refused = false;
  const double tile_size_m = indexed ? index.tile_size_m : header.tile_size_m;
  if (!(tile_size_m > 0)) return *error = files.begin()->second + ": not a tile (tile size 0)", false;
  const double radius = source.radius_m >= 0 ? source.radius_m : 0.5 * tile_size_m;
  for (const TileKey& key : locateTilesAround(source.north_m, source.east_m, tile_size_m, radius)) {
    if (indexed ? rowOf(index.rows, key) != nullptr : files.count(key) != 0) return true;
  }
  *error = source.path + ": no tile within the radius of the position estimate";
  return false;
}

bool loadLocateDbSource(const LocateDbSource& source, LoadedLocateDb* out, LocateTileReport* report,
                        std::string* error) {
  *report = LocateTileReport();
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed_ms = [t0] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  std::error_code ec;
  if (fs::is_regular_file(source.path, ec)) {
    if (!loadLocateDb(source.path, out, error)) return false;
    report->loaded.push_back(source.path);
    report->tile_size_m = out->db.tile_size_m;
    report->views = out->db.views.size();
    report->bytes = out->bytes;
    report->load_ms = elapsed_ms();
    return true;
  }
  TileSetFiles set;
  if (!listTileSet(source.path, &set, error)) return false;
  const std::map<TileKey, std::string>& files = set.files;
  report->tiled = true;
  report->tile_size_m = set.tile_size_m;
  std::vector<std::string> paths;
  std::vector<const LocateTileIndexRow*> rows;
  const auto take = [&](const std::pair<const TileKey, std::string>& kv) {
    paths.push_back(kv.second);
    rows.push_back(set.rows.empty() ? nullptr : rowOf(set.rows, kv.first));
  };
  if (!source.near_set) {
    for (const auto& kv : files) take(kv);
  } else {
    if (!(set.tile_size_m > 0))
      return *error = files.begin()->second + ": not a tile (tile size 0)", false;
    const double radius = source.radius_m >= 0 ? source.radius_m : 0.5 * set.tile_size_m;
    const std::string stem = fs::is_directory(source.path, ec) ? "" : source.path;
    report->around = locateTilesAround(source.north_m, source.east_m, set.tile_size_m, radius);
    for (const TileKey& key : report->around) {
      const auto it = files.find(key);
      if (it != files.end())
        take(*it);
      else
        report->missing.push_back(stem.empty() ? "tile n" + std::to_string(key.first) + " e" +
                                                     std::to_string(key.second)
                                               : locateTilePath(stem, key.first, key.second));
    }
    if (paths.empty()) {
      *error = source.path + ": no tile within the radius of the position estimate (" +
               std::to_string(report->missing.size()) + " tiles there have no file)";
      return false;
    }
  }
  if (!loadTiles(source, paths, rows, out, &report->duplicate_views, error)) return false;
  report->loaded = paths;
  report->views = out->db.views.size();
  report->bytes = out->bytes;
  report->load_ms = elapsed_ms();
  return true;
}

}  // namespace mapfix::io
