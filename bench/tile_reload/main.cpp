// mapfix-bench-tile-reload --db TILES --from N,E --to N,E [--radius R] [--steps K]
// Walks the position estimate from one point to the other in K steps; at every step whose tiles
// differ from the loaded ones, loads them into the spare buffer and swaps (as AutoStart::moveTo
// does). Prints the start-up (every tile read and checked, buffers sized), then per reload the
// tiles, views, MB, milliseconds and heap allocations (counted operator new).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "alloc_count.hpp"
#include "mapfix/io/tile_reloader.hpp"

namespace {

bool point(const char* text, double* n, double* e) { return std::sscanf(text, "%lf,%lf", n, e) == 2; }

// The same tiles through io::loadLocateDbSource (what mapfix-locate and a start-up load use): its
// time and allocations, for the comparison in the same run.
std::string allocatingLoad(const std::string& db, double n, double e, double radius) {
  mapfix::io::LocateDbSource source;
  source.path = db, source.near_set = true, source.north_m = n, source.east_m = e, source.radius_m = radius;
  mapfix::io::LoadedLocateDb loaded;
  mapfix::io::LocateTileReport report;
  std::string error;
  const std::size_t before = mapfix::apps::heapAllocations();
  const auto t0 = std::chrono::steady_clock::now();
  const bool ok = mapfix::io::loadLocateDbSource(source, &loaded, &report, &error);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  char text[120];
  std::snprintf(text, sizeof text, "loadLocateDbSource %.1f ms, %zu allocations%s", ms,
                mapfix::apps::heapAllocations() - before, ok ? "" : " (failed)");
  return text;
}

int usage() {
  std::fprintf(stderr, "usage: mapfix-bench-tile-reload --db TILES --from N,E --to N,E [--radius R] [--steps K]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string db;
  double n0 = 0, e0 = 0, n1 = 0, e1 = 0, radius = -1;
  int steps = 100;
  bool from = false, to = false;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--db") == 0) db = argv[i + 1];
    else if (std::strcmp(argv[i], "--from") == 0) from = point(argv[i + 1], &n0, &e0);
    else if (std::strcmp(argv[i], "--to") == 0) to = point(argv[i + 1], &n1, &e1);
    else if (std::strcmp(argv[i], "--radius") == 0) radius = std::atof(argv[i + 1]);
    else if (std::strcmp(argv[i], "--steps") == 0) steps = std::atoi(argv[i + 1]);
    else return usage();
  }
  if (db.empty() || !from || !to || steps < 1) return usage();
  mapfix::io::TileReloader tiles;
  std::string error;
  if (!tiles.init(db, radius, mapfix::LocalizerConfig(), &error))
    return std::fprintf(stderr, "mapfix-bench-tile-reload: %s\n", error.c_str()), 1;
  std::printf("start-up: %s\n", tiles.sizing().c_str());
  std::size_t reloads = 0, allocations = 0;
  double worst_ms = 0;
  for (int s = 0; s <= steps; ++s) {
    const double n = n0 + (n1 - n0) * s / steps, e = e0 + (e1 - e0) * s / steps;
    if (s > 0 && tiles.windowAround(n, e) == tiles.activeWindow()) continue;
    const std::size_t before = mapfix::apps::heapAllocations();
    const auto t0 = std::chrono::steady_clock::now();
    const bool loaded = tiles.load(n, e, &error);
    if (loaded) tiles.swap();
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const std::size_t allocs = mapfix::apps::heapAllocations() - before;
    if (!loaded) {
      std::printf("at %.1f,%.1f: %s\n", n, e, error.c_str());
      continue;
    }
    if (s > 0) ++reloads, allocations += allocs, worst_ms = ms > worst_ms ? ms : worst_ms;
    std::printf("%s at %.1f,%.1f: %zu tiles, %zu views, %.2f MB, %.1f ms, %zu allocations; %s\n",
                s == 0 ? "load  " : "reload", n, e, tiles.report().loaded.size(), tiles.active().views.size(),
                double(tiles.activeBytes()) / 1e6, ms, allocs, allocatingLoad(db, n, e, radius).c_str());
  }
  std::printf("%zu reloads: max %.1f ms, %zu heap allocations in all\n", reloads, worst_ms, allocations);
  return 0;
}
