#include "mapfix/locate/locate_db.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "mapfix/locate/hashing.hpp"

namespace mapfix {

namespace {

constexpr std::size_t pad8(std::size_t n) { return (n + 7u) & ~std::size_t(7u); }

template <typename T>
const T* recordsAt(const std::uint8_t* base, std::size_t offset) {
  return static_cast<const T*>(static_cast<const void*>(base + offset));  // sections are 8-byte aligned
}

struct Sections {
  std::size_t views, lines, bases, keys, entries, series, end;
};

Sections sectionOffsets(const LocateDbCounts& c) {
  Sections s{};
  s.views = 0;
  s.lines = s.views + pad8(std::size_t(c.views) * sizeof(DbView));
  s.bases = s.lines + pad8(std::size_t(c.lines) * sizeof(DbLine));
  s.keys = s.bases + pad8(std::size_t(c.bases) * sizeof(DbBasis));
  s.entries = s.keys + pad8((std::size_t(c.keys) + 1) * sizeof(std::uint32_t));
  s.series = s.entries + pad8(std::size_t(c.entries) * sizeof(std::uint32_t));
  s.end = s.series + pad8(std::size_t(c.series) * std::size_t(c.series_length));
  return s;
}

// The header's count and hashing fields beside their in-memory counterparts, listed once for
// both directions: copy(header field, other) for writing, or with the arguments swapped.
template <typename Header, typename Counts, typename Copy>
void countFields(Header& h, Counts& c, Copy copy) {
  copy(h.view_count, c.views);
  copy(h.line_count, c.lines);
  copy(h.basis_count, c.bases);
  copy(h.key_count, c.keys);
  copy(h.entry_count, c.entries);
  copy(h.series_count, c.series);
  copy(h.series_length, c.series_length);
}

template <typename Header, typename Hash, typename Copy>
void hashFields(Header& h, Hash& hash, Copy copy) {
  copy(h.min_basis_length, hash.min_basis_length);
  copy(h.min_basis_separation, hash.min_basis_separation);
  copy(h.conventional_range, hash.conventional_range);
  copy(h.conventional_bin, hash.conventional_bin);
  copy(h.enhanced_bins, hash.enhanced_bins);
  copy(h.max_bases_per_view, hash.max_bases_per_view);
  copy(h.min_series_length, hash.min_series_length);
}

constexpr auto kIntoFirst = [](auto& to, const auto& from) { to = from; };
constexpr auto kIntoSecond = [](const auto& from, auto& to) { to = from; };

LocateDbCounts countsOf(const LocateDbHeader& h) {
  LocateDbCounts c;
  countFields(h, c, kIntoSecond);
  return c;
}

Status fail(const char** reason, const char* why, Status s = Status::kParseError) {
  *reason = why;
  return s;
}

bool hashConfigValid(const HashConfig& h) {
  const bool positive = h.conventional_bin > 0 && h.conventional_range > 0 && h.min_basis_length >= 0;
  return positive && h.conventional_range / h.conventional_bin <= 4096 && h.enhanced_bins >= 2 &&
         h.enhanced_bins <= 1024;
}

Status checkHeader(const LocateDbHeader& h, std::size_t size, const char** reason) {
  if (std::memcmp(h.magic, kLocateDbMagic, sizeof kLocateDbMagic) != 0)
    return fail(reason, "not a mapfix localization database (bad magic)");
  if (h.endian_marker != kLocateDbEndianMarker)
    return fail(reason, "written on a machine of the other byte order");
  if (h.version != kLocateDbVersion)
    return fail(reason, "written by another version of mapfix-db (this program reads version 1)",
                Status::kUnsupported);
  if (h.header_bytes != sizeof(LocateDbHeader)) return fail(reason, "header size does not match version 1");
  if (h.up_axis > std::uint32_t(UpAxis::kNegZ)) return fail(reason, "bad up axis in the header");
  // Counts bounded so the section arithmetic cannot wrap on a 32-bit board.
  const std::uint32_t limit = 1u << 26;
  if (h.view_count > limit || h.line_count > limit || h.basis_count > limit || h.key_count > limit ||
      h.entry_count > limit || h.series_count > limit || h.series_length > 4096) {
    return fail(reason, "implausible section sizes in the header");
  }
  if (locateDbPayloadBytes(countsOf(h)) != h.payload_bytes)
    return fail(reason, "section sizes do not add up to the payload size");
  if (size - sizeof(LocateDbHeader) < h.payload_bytes)
    return fail(reason, "truncated: the file is shorter than its header says");
  if (size - sizeof(LocateDbHeader) > h.payload_bytes)
    return fail(reason, "trailing bytes after the payload");
  return Status::kOk;
}

bool viewsValid(const LocateDb& db) {
  for (const DbView& v : db.views) {
    const bool lines_ok = v.first_line <= db.lines.size() && v.line_count <= db.lines.size() - v.first_line;
    const bool bases_ok =
        v.first_basis <= db.bases.size() && v.basis_count <= db.bases.size() - v.first_basis;
    const bool panorama = v.kind == std::uint32_t(ViewKind::kPanorama);
    const std::size_t series_count = db.series_length == 0 ? 0 : db.series.size() / db.series_length;
    const bool series_ok =
        !panorama || (v.first_series <= series_count && v.line_count <= series_count - v.first_series);
    if (!lines_ok || !bases_ok || !series_ok || v.kind > 1u || v.line_count > 65535u) return false;
  }
  return true;
}

bool basesValid(const LocateDb& db) {
  for (const DbBasis& b : db.bases) {
    if (b.view >= db.views.size()) return false;
    const DbView& v = db.views[b.view];
    if (b.a >= v.line_count || b.b >= v.line_count) return false;
  }
  return true;
}

bool keysValid(const LocateDb& db) {
  if (db.key_offsets[0] != 0 || db.key_offsets[db.key_offsets.size() - 1] != db.entries.size()) return false;
  for (std::size_t k = 1; k < db.key_offsets.size(); ++k) {
    if (db.key_offsets[k] < db.key_offsets[k - 1]) return false;
  }
  for (std::uint32_t e : db.entries) {
    if (e >= db.bases.size()) return false;
  }
  return true;
}

}  // namespace

// zlib's CRC-32 one byte at a time from a table built at compile time: the bit-by-bit loop was more
// than half of loading a merged tile set (8 shifts per byte over megabytes).
struct Crc32Table {
  std::uint32_t v[256];
};

constexpr Crc32Table makeCrc32Table() {
  Crc32Table t{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int bit = 0; bit < 8; ++bit) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    t.v[n] = c;
  }
  return t;
}

constexpr Crc32Table kCrc32Table = makeCrc32Table();

std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc) {
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = kCrc32Table.v[(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

std::size_t locateDbPayloadBytes(const LocateDbCounts& counts) { return sectionOffsets(counts).end; }

LocateDbHeader makeLocateDbHeader(const LocateDbCounts& c, const HashConfig& hash, UpAxis up) {
  LocateDbHeader h;
  std::memset(&h, 0, sizeof h);
  std::memcpy(h.magic, kLocateDbMagic, sizeof h.magic);
  h.version = kLocateDbVersion;
  h.header_bytes = sizeof(LocateDbHeader);
  h.payload_bytes = locateDbPayloadBytes(c);
  h.endian_marker = kLocateDbEndianMarker;
  countFields(h, c, kIntoFirst);
  h.up_axis = std::uint32_t(up);
  hashFields(h, hash, kIntoFirst);
  return h;
}

void setWallDirections(LocateDbHeader* header, const double* azimuth_rad, std::uint32_t count) {
  count = std::min(count, LocateDb::kMaxWallDirections);
  header->reserved[0] = double(count);
  for (std::uint32_t i = 0; i < LocateDb::kMaxWallDirections; ++i)
    header->reserved[1 + i] = i < count ? azimuth_rad[i] : 0.0;
}

void setMapSigma(LocateDbHeader* header, double map_sigma_m) { header->reserved[5] = map_sigma_m; }

void setModelEdgeCount(LocateDbHeader* header, std::uint32_t edge_count) {
  header->reserved[6] = double(edge_count);
}

// A kilometre bounds any map a drone flies by: beyond it (or negative, NaN) the header is broken.
constexpr double kMaxMapSigmaM = 1000.0;

Status bindLocateDb(Span<const std::uint8_t> bytes, LocateDb* db, const char** reason) {
  static const char* ignored = nullptr;
  if (reason == nullptr) reason = &ignored;
  if (db == nullptr) return fail(reason, "no database to bind", Status::kInvalidArgument);
  if (reinterpret_cast<std::uintptr_t>(bytes.data()) % 8 != 0)
    return fail(reason, "buffer is not 8-byte aligned", Status::kInvalidArgument);
  if (bytes.size() < sizeof(LocateDbHeader)) return fail(reason, "truncated: shorter than the header");
  LocateDbHeader h;
  std::memcpy(&h, bytes.data(), sizeof h);
  Status s = checkHeader(h, bytes.size(), reason);
  if (!ok(s)) return s;
  const std::uint8_t* payload = bytes.data() + sizeof(LocateDbHeader);
  if (crc32(payload, std::size_t(h.payload_bytes)) != h.payload_crc32)
    return fail(reason, "checksum mismatch: the file is corrupted");
  LocateDb out;
  hashFields(h, out.hash, kIntoSecond);
  if (!hashConfigValid(out.hash)) return fail(reason, "bad hashing parameters in the header");
  if (h.key_count != conventionalKeyCount(out.hash))
    return fail(reason, "key count does not match the table size");
  if (h.series_count > 0 && h.series_length != 2 * h.enhanced_bins)
    return fail(reason, "series length does not match the bins");
  const Sections sec = sectionOffsets(countsOf(h));
  out.views = Span<const DbView>(recordsAt<DbView>(payload, sec.views), h.view_count);
  out.lines = Span<const DbLine>(recordsAt<DbLine>(payload, sec.lines), h.line_count);
  out.bases = Span<const DbBasis>(recordsAt<DbBasis>(payload, sec.bases), h.basis_count);
  out.key_offsets =
      Span<const std::uint32_t>(recordsAt<std::uint32_t>(payload, sec.keys), std::size_t(h.key_count) + 1);
  out.entries = Span<const std::uint32_t>(recordsAt<std::uint32_t>(payload, sec.entries), h.entry_count);
  out.series = Span<const std::uint8_t>(payload + sec.series, std::size_t(h.series_count) * h.series_length);
  out.series_length = h.series_length;
  out.up = UpAxis(h.up_axis);
  out.tile_north = h.tile_north;
  out.tile_east = h.tile_east;
  out.tile_size_m = h.tile_size_m;
  const double directions = h.reserved[0];
  if (!(directions >= 0.0 && directions <= LocateDb::kMaxWallDirections &&
        directions == std::floor(directions)))
    return fail(reason, "the wall directions' count is not 0 to 4");
  out.wall_direction_count = std::uint32_t(directions);
  for (std::uint32_t i = 0; i < out.wall_direction_count; ++i) {
    out.wall_azimuth_rad[i] = h.reserved[1 + i];
    if (!(out.wall_azimuth_rad[i] >= 0.0 && out.wall_azimuth_rad[i] < 3.14159265358979323846))
      return fail(reason, "a wall direction is not an azimuth in [0, pi)");
  }
  out.map_sigma_m = h.reserved[5];
  if (!(out.map_sigma_m >= 0.0 && out.map_sigma_m <= kMaxMapSigmaM))
    return fail(reason, "the map's sigma is not a length in [0, 1000] m");
  const double edges = h.reserved[6];
  if (!(edges >= 0.0 && edges <= double(UINT32_MAX) && edges == std::floor(edges)))
    return fail(reason, "the model's edge count is not a whole number of edges");
  out.model_edge_count = std::uint32_t(edges);
  if (!viewsValid(out)) return fail(reason, "a view points outside the line, basis or series sections");
  if (!basesValid(out)) return fail(reason, "a basis points outside its view");
  if (!keysValid(out)) return fail(reason, "the hash table's offsets or entries are out of range");
  *db = out;
  return Status::kOk;
}

std::size_t LocateDb::maxLinesPerView() const {
  std::size_t n = 0;
  for (const DbView& v : views) n = v.line_count > n ? v.line_count : n;
  return n;
}

Span<const DbLine> LocateDb::viewLines(std::uint32_t view) const {
  return Span<const DbLine>(lines.data() + views[view].first_line, views[view].line_count);
}

std::uint32_t LocateDb::viewOfLine(std::uint32_t line) const {
  std::size_t lo = 0, hi = views.size();  // the last view whose first line is <= line
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    if (views[mid].first_line <= line) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return std::uint32_t(lo);
}

const std::uint8_t* LocateDb::lineSeries(std::uint32_t view, std::uint32_t line_in_view) const {
  return series.data() + (std::size_t(views[view].first_series) + line_in_view) * series_length;
}

}  // namespace mapfix
