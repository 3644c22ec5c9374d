#include "mapfix/locate/dilated_votes.hpp"

#include <algorithm>

#include "mapfix/locate/hashing.hpp"

namespace mapfix {
namespace {

// Calls visit(neighbour key) for the keys the radius-r vote reads around `key`, in its order.
template <typename Visit>
void forNeighbours(std::int32_t n, std::int32_t r, std::size_t key, Visit visit) {
  const std::size_t area = std::size_t(n) * std::size_t(n);
  const std::size_t base = key / area * area;  // the class sub-table
  const auto by = std::int32_t((key - base) / std::size_t(n)),
             bx = std::int32_t((key - base) % std::size_t(n));
  for (std::int32_t yy = std::max(0, by - r); yy <= std::min(n - 1, by + r); ++yy) {
    for (std::int32_t xx = std::max(0, bx - r); xx <= std::min(n - 1, bx + r); ++xx)
      visit(base + std::size_t(yy) * std::size_t(n) + std::size_t(xx));
  }
}

}  // namespace

std::size_t dilatedEntryBound(const LocateDb& db, std::uint32_t radius) {
  const std::int32_t n = conventionalBinsPerAxis(db.hash);
  const std::size_t keys = conventionalKeyCount(db.hash);
  if (db.key_offsets.size() != keys + 1) return 0;
  std::size_t total = 0;
  for (std::size_t key = 0; key < keys; ++key) {
    forNeighbours(n, std::int32_t(radius), key,
                  [&](std::size_t k) { total += db.key_offsets[k + 1] - db.key_offsets[k]; });
  }
  return total;
}

std::size_t buildDilatedTable(const LocateDb& db, std::uint32_t radius, Span<std::uint32_t> stamps,
                              Span<std::uint32_t> offsets, Span<std::uint32_t> entries) {
  const std::int32_t n = conventionalBinsPerAxis(db.hash);
  const std::size_t keys = conventionalKeyCount(db.hash);
  if (db.key_offsets.size() != keys + 1 || offsets.size() < keys + 1 || stamps.size() < db.bases.size() ||
      entries.size() < dilatedEntryBound(db, radius))
    return 0;
  for (std::uint32_t& s : stamps) s = 0;
  std::size_t used = 0;
  for (std::size_t key = 0; key < keys; ++key) {
    offsets[key] = std::uint32_t(used);
    const auto stamp = std::uint32_t(key + 1);  // unique per key, so no reset between keys
    forNeighbours(n, std::int32_t(radius), key, [&](std::size_t k) {
      for (std::uint32_t e = db.key_offsets[k]; e < db.key_offsets[k + 1]; ++e) {
        const std::uint32_t basis = db.entries[e];
        if (stamps[basis] == stamp) continue;
        stamps[basis] = stamp;
        entries[used++] = basis;
      }
    });
  }
  offsets[keys] = std::uint32_t(used);
  for (std::uint32_t& s : stamps) s = 0;
  return used;
}

}  // namespace mapfix
