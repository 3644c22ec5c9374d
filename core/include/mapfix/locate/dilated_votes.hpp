#pragma once
// The conventional table read the way the radius-r vote reads it (LocalizerConfig::vote_table_dilated).
//
// The vote reads, for a query point in bin (bx, by), the runs of the (2r + 1)^2 keys around it (the
// same class sub-table, clamped at its edges) and gives each basis met there one vote, a per-point
// stamp skipping its repeats. The dilated table stores, per key, that union already: the runs in the
// order the vote reads them (rows, then columns, then the run's own order), each basis at its first
// occurrence only. Reading one dilated run gives every basis the same votes, and the bases their
// first votes in the same order (the tie order of the candidates), without the stamp's load and store
// per entry. It costs up to (2r + 1)^2 times the table's memory, so it is opt-in.
#include <cstddef>
#include <cstdint>

#include "mapfix/base/span.hpp"
#include "mapfix/locate/locate_db.hpp"

namespace mapfix {

// Entries of the dilated table before the repeats are removed: a bound on its size.
std::size_t dilatedEntryBound(const LocateDb& db, std::uint32_t radius);

// Fills offsets (conventionalKeyCount + 1) and entries (dilatedEntryBound) and returns the entries
// used; stamps (one per basis, scratch, 0 on return) mark a key's bases already listed.
// Returns 0 and leaves the spans undefined when a span is too small.
std::size_t buildDilatedTable(const LocateDb& db, std::uint32_t radius, Span<std::uint32_t> stamps,
                              Span<std::uint32_t> offsets, Span<std::uint32_t> entries);

}  // namespace mapfix
