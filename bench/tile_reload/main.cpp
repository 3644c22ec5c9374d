// mapfix-bench-tile-reload --db TILES --from N,E --to N,E [--radius R] [--steps K] [--frame-thread sync|loader]
// Walks the position estimate from one point to the other in K steps; at every step whose tiles
// differ from the loaded ones, loads them into the spare buffer and swaps (as AutoStart::moveTo
// does). Prints the start-up (every tile read and checked, buffers sized), then per reload the
// tiles, views, MB, milliseconds and heap allocations (counted operator new).
// --frame-thread: the time a frame thread spends per reload through io::AutoStart (the localizer
// rebound too): `sync` = AutoStart::moveTo on it (mapfix-track), `loader` = mapfix-node's
// io::TileLoader (request, then a poll every millisecond until the swap; the load runs on the
// loader thread). Per reload and median / max at the end.
// mapfix-bench-tile-reload --db TILES --startup warm|cold [--radius R]: the start-up alone (init's
// wall time, peak RSS, the set's pages in the page cache), `cold` after evicting the set's pages.
// mapfix-bench-tile-reload --db TILES --around N,E [--radius R]: the GPS fix's tile check alone.
// mapfix-bench-tile-reload --generate STEM --tiles N [--tile-size T] [--index yes|no]: writes a
// synthetic set of about N tiny tiles with holes (and its index) for the start-up scaling runs.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "alloc_count.hpp"
#include "mapfix/io/tile_loader.hpp"
#include "mapfix/io/tile_reloader.hpp"
#include "startup.hpp"
#include "synthetic_tiles.hpp"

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
  std::fprintf(stderr, "usage: mapfix-bench-tile-reload --db TILES --from N,E --to N,E [--radius R] [--steps K] "
               "[--frame-thread sync|loader]\n       mapfix-bench-tile-reload --db TILES --startup warm|cold "
               "[--radius R]\n       mapfix-bench-tile-reload --db TILES --around N,E [--radius R]\n"
               "       mapfix-bench-tile-reload --generate STEM --tiles N [--tile-size T] "
               "[--index yes|no]\n");
  return 2;
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Walk {
  std::string db;
  double n0 = 0, e0 = 0, n1 = 0, e1 = 0, radius = -1;
  int steps = 100;
};

// The frame thread's time for one reload through the loader thread: the request, then one poll
// per simulated 1 ms frame until the swap (or the failure); *polls counts them.
double loaderReload(mapfix::io::TileLoader* loader, double n, double e, int* polls, bool* swapped) {
  using Poll = mapfix::io::TileLoader::Poll;
  auto t0 = std::chrono::steady_clock::now();
  loader->request(n, e);
  double ms = msSince(t0);
  for (*polls = 1;; ++*polls) {
    t0 = std::chrono::steady_clock::now();
    const Poll p = loader->poll();
    ms += msSince(t0);
    if (p != Poll::kNothing) return *swapped = p == Poll::kSwapped, ms;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

int frameThreadRun(const Walk& w, bool use_loader) {
  mapfix::io::LocateDbSource source;
  source.path = w.db, source.near_set = true, source.north_m = w.n0, source.east_m = w.e0, source.radius_m = w.radius;
  mapfix::Intrinsics k;
  k.fx = k.fy = 600, k.cx = 319.5, k.cy = 239.5, k.width = 640, k.height = 480;
  mapfix::io::AutoStart start;
  std::string error;
  if (!start.init(source, k, mapfix::io::AutoStartOptions(), &error) || !start.tileReloader())
    return std::fprintf(stderr, "mapfix-bench-tile-reload: %s\n", error.empty() ? "not a tile set" : error.c_str()), 1;
  std::printf("start-up: %s\n", start.tileReloader()->sizing().c_str());
  mapfix::io::TileLoader loader;
  if (use_loader) loader.start(&start);
  std::vector<double> frame_ms;
  std::size_t allocations = 0;
  for (int s = 1; s <= w.steps; ++s) {
    const double n = w.n0 + (w.n1 - w.n0) * s / w.steps, e = w.e0 + (w.e1 - w.e0) * s / w.steps;
    if (!start.wantsMove(n, e)) continue;
    const std::size_t before = mapfix::apps::heapAllocations();
    int polls = 0;
    bool moved = false, reloaded = false;
    double ms = 0;
    if (use_loader) {
      ms = loaderReload(&loader, n, e, &polls, &moved);
    } else {
      const auto t0 = std::chrono::steady_clock::now();
      moved = start.moveTo(n, e, &reloaded, &error);
      ms = msSince(t0);
    }
    const std::size_t allocs = mapfix::apps::heapAllocations() - before;  // this thread's and the loader's
    if (!moved) {
      std::printf("at %.1f,%.1f: %s\n", n, e, use_loader ? loader.lastError() : error.c_str());
      continue;
    }
    frame_ms.push_back(ms), allocations += allocs;
    std::printf("reload at %.1f,%.1f: %zu tiles, %zu views, %.2f MB, load %.1f ms; frame thread %.3f ms (%d polls), "
                "%zu allocations\n", n, e, start.tiles().loaded.size(), start.tileReloader()->active().views.size(),
                double(start.tileReloader()->activeBytes()) / 1e6, start.tileReloader()->activeLoadMs(), ms,
                polls, allocs);
  }
  std::sort(frame_ms.begin(), frame_ms.end());
  if (frame_ms.empty()) return std::printf("no reload\n"), 0;
  std::printf("%zu reloads (%s): frame thread per reload median %.3f ms, max %.3f ms; %zu heap allocations in all\n",
              frame_ms.size(), use_loader ? "loader thread" : "on the frame thread", frame_ms[frame_ms.size() / 2],
              frame_ms.back(), allocations);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Walk walk;
  std::string& db = walk.db;
  double &n0 = walk.n0, &e0 = walk.e0, &n1 = walk.n1, &e1 = walk.e1, &radius = walk.radius;
  int& steps = walk.steps;
  std::string frame_thread, startup, generate, index = "yes";
  int generate_tiles = 0;
  double tile_size = 25.0;
  bool from = false, to = false, around = false;
  double around_n = 0, around_e = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--db") == 0) db = argv[i + 1];
    else if (std::strcmp(argv[i], "--frame-thread") == 0) frame_thread = argv[i + 1];
    else if (std::strcmp(argv[i], "--from") == 0) from = point(argv[i + 1], &n0, &e0);
    else if (std::strcmp(argv[i], "--to") == 0) to = point(argv[i + 1], &n1, &e1);
    else if (std::strcmp(argv[i], "--radius") == 0) radius = std::atof(argv[i + 1]);
    else if (std::strcmp(argv[i], "--steps") == 0) steps = std::atoi(argv[i + 1]);
    else if (std::strcmp(argv[i], "--startup") == 0) startup = argv[i + 1];
    else if (std::strcmp(argv[i], "--around") == 0) around = point(argv[i + 1], &around_n, &around_e);
    else if (std::strcmp(argv[i], "--generate") == 0) generate = argv[i + 1];
    else if (std::strcmp(argv[i], "--tiles") == 0) generate_tiles = std::atoi(argv[i + 1]);
    else if (std::strcmp(argv[i], "--tile-size") == 0) tile_size = std::atof(argv[i + 1]);
    else if (std::strcmp(argv[i], "--index") == 0) index = argv[i + 1];
    else return usage();
  }
  std::string error;
  if (!generate.empty()) {
    if (generate_tiles < 1 || !(tile_size > 0) || (index != "yes" && index != "no")) return usage();
    if (!mapfix::bench::writeSyntheticTiles(generate, generate_tiles, tile_size, index == "yes", &error))
      return std::fprintf(stderr, "mapfix-bench-tile-reload: %s\n", error.c_str()), 1;
    return 0;
  }
  if (around) return db.empty() ? usage() : mapfix::bench::aroundRun(db, around_n, around_e, radius);
  if (!startup.empty()) {
    if (db.empty() || (startup != "warm" && startup != "cold")) return usage();
    return mapfix::bench::startupRun(db, radius, startup == "cold");
  }
  if (db.empty() || !from || !to || steps < 1) return usage();
  if (!frame_thread.empty()) {
    if (frame_thread != "sync" && frame_thread != "loader") return usage();
    return frameThreadRun(walk, frame_thread == "loader");
  }
  mapfix::io::TileReloader tiles;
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
