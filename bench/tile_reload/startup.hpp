#pragma once
// The start-up alone (io::TileReloader::init), optionally from a cold page cache: its wall time,
// the process's peak RSS and how much of the set's files it brought into the page cache.
#include <string>

namespace mapfix::bench {

// Prints one line; with `evict`, the set's pages are dropped first (posix_fadvise
// POSIX_FADV_DONTNEED on each file of the set, after fdatasync: only clean pages are dropped).
// 0, or 1 with the error on stderr.
int startupRun(const std::string& db, double radius_m, bool evict);
// io::hasLocateTileAround (mapfix-node's check at a GPS fix, on its processing thread) five times
// at (north_m, east_m): its answer and the fastest and slowest wall time.
int aroundRun(const std::string& db, double north_m, double east_m, double radius_m);

}  // namespace mapfix::bench
