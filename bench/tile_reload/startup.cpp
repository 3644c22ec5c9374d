// POSIX page-cache eviction and residency (mincore) around one TileReloader::init.
#include "startup.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "mapfix/io/locate_tiles.hpp"
#include "mapfix/io/tile_reloader.hpp"

namespace mapfix::bench {

namespace {

namespace fs = std::filesystem;

// The files of a set given as a directory (all of them) or a prefix (those named PREFIX_* or PREFIX.*).
std::vector<std::string> setFiles(const std::string& db) {
  std::error_code ec;
  const bool dir = fs::is_directory(db, ec);
  const fs::path parent = dir ? fs::path(db) : fs::path(db).parent_path();
  const std::string prefix = dir ? "" : fs::path(db).filename().string();
  std::vector<std::string> out;
  for (const fs::directory_entry& e : fs::directory_iterator(parent.empty() ? fs::path(".") : parent, ec)) {
    const std::string name = e.path().filename().string();
    const bool ours = prefix.empty() || (name.size() > prefix.size() && name.compare(0, prefix.size(), prefix) == 0 &&
                                         (name[prefix.size()] == '_' || name[prefix.size()] == '.'));
    if (e.is_regular_file(ec) && ours) out.push_back(e.path().string());
  }
  return out;
}

struct Pages {
  std::size_t resident = 0, total = 0;
};

// Resident pages of the file in the page cache (mincore of a read-only mapping).
void addResidency(const std::string& path, Pages* p) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  struct stat st{};
  if (fd < 0 || ::fstat(fd, &st) != 0 || st.st_size == 0) {
    if (fd >= 0) ::close(fd);
    return;
  }
  const auto page = std::size_t(::sysconf(_SC_PAGESIZE));
  const std::size_t pages = (std::size_t(st.st_size) + page - 1) / page;
  void* map = ::mmap(nullptr, std::size_t(st.st_size), PROT_READ, MAP_SHARED, fd, 0);
  ::close(fd);
  if (map == MAP_FAILED) return;
  std::vector<unsigned char> in(pages);
  if (::mincore(map, std::size_t(st.st_size), in.data()) == 0) {
    for (unsigned char c : in) p->resident += c & 1u;
    p->total += pages;
  }
  ::munmap(map, std::size_t(st.st_size));
}

Pages residency(const std::vector<std::string>& files) {
  Pages p;
  for (const std::string& f : files) addResidency(f, &p);
  return p;
}

void evict(const std::vector<std::string>& files) {
  for (const std::string& f : files) {
    const int fd = ::open(f.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;
    ::fdatasync(fd);
    ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
    ::close(fd);
  }
}

long maxRssKb() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

}  // namespace

int startupRun(const std::string& db, double radius_m, bool evict_first) {
  const std::vector<std::string> files = setFiles(db);
  if (evict_first) evict(files);
  const Pages before = residency(files);
  const long rss_before = maxRssKb();
  io::TileReloader tiles;
  std::string error;
  const auto t0 = std::chrono::steady_clock::now();
  const bool ok = tiles.init(db, radius_m, LocalizerConfig(), &error);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!ok) return std::fprintf(stderr, "mapfix-bench-tile-reload: %s\n", error.c_str()), 1;
  const Pages after = residency(files);
  std::printf("start-up%s: %s; init %.1f ms wall; peak RSS %.1f MB (%.1f MB before init); set's pages cached "
              "%zu / %zu before, %zu after (%zu files)\n",
              evict_first ? " (set evicted)" : "", tiles.sizing().c_str(), ms, maxRssKb() / 1024.0,
              rss_before / 1024.0, before.resident, before.total, after.resident, files.size());
  return 0;
}

int aroundRun(const std::string& db, double north_m, double east_m, double radius_m) {
  io::LocateDbSource source;
  source.path = db, source.near_set = true, source.north_m = north_m, source.east_m = east_m, source.radius_m = radius_m;
  double fastest = 1e30, slowest = 0;
  bool found = false;
  std::string error;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    found = io::hasLocateTileAround(source, &error);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    fastest = ms < fastest ? ms : fastest, slowest = ms > slowest ? ms : slowest;
  }
  std::printf("hasLocateTileAround: %s; %.2f-%.2f ms (5 calls)\n", found ? "a tile there" : error.c_str(), fastest,
              slowest);
  return 0;
}

}  // namespace mapfix::bench
