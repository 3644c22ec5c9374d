// libFuzzer target for the localization database parser (core/include/mapfix/locate/locate_db.hpp):
// any bytes must bind or be refused with a reason; a bound database must be safe to walk (every
// index the parser let through stays inside its section) and to query.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "mapfix/locate/localizer.hpp"
#include "mapfix/locate/locate_db.hpp"

namespace {

void walk(const mapfix::LocateDb& db) {
  std::uint64_t sum = 0;
  for (std::uint32_t v = 0; v < db.views.size(); ++v) {
    for (const mapfix::DbLine& l : db.viewLines(v)) sum += l.side;
    if (db.views[v].kind == std::uint32_t(mapfix::ViewKind::kPanorama) && db.views[v].line_count > 0) {
      sum += db.lineSeries(v, db.views[v].line_count - 1)[db.series_length - 1];
    }
  }
  for (std::size_t k = 0; k + 1 < db.key_offsets.size(); ++k) {
    for (std::uint32_t e = db.key_offsets[k]; e < db.key_offsets[k + 1]; ++e) sum += db.bases[db.entries[e]].view;
  }
  if (sum == 0xFFFFFFFFFFFFFFFFull) std::abort();  // keeps the walk from being optimized away
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint64_t> aligned((size + 7) / 8);
  if (size > 0) std::memcpy(aligned.data(), data, size);
  const mapfix::Span<const std::uint8_t> bytes(static_cast<const std::uint8_t*>(static_cast<const void*>(aligned.data())), size);
  mapfix::LocateDb db;
  const char* reason = nullptr;
  if (!mapfix::ok(mapfix::bindLocateDb(bytes, &db, &reason))) {
    if (reason == nullptr) std::abort();
    return 0;
  }
  walk(db);
  if (db.bases.size() > 100000 || db.lines.size() > 100000) return 0;  // keep each input cheap
  mapfix::LocalizerConfig config;
  config.max_query_lines = 8;
  std::vector<unsigned char> memory(mapfix::Localizer::arenaBytes(config, db));
  mapfix::Arena arena(memory.data(), memory.size());
  mapfix::Localizer localizer;
  if (!mapfix::ok(localizer.init(config, db, &arena))) return 0;
  mapfix::QueryLine lines[3];
  for (int i = 0; i < 3; ++i) {
    lines[i].top_view = Eigen::Vector2d(-0.3 + 0.3 * i, -0.2);
    lines[i].bottom_view = Eigen::Vector2d(-0.3 + 0.3 * i, 0.2);
    lines[i].top_ray = Eigen::Vector3d(1.0, lines[i].top_view.x(), -0.2).normalized();
    lines[i].bottom_ray = Eigen::Vector3d(1.0, lines[i].top_view.x(), 0.2).normalized();
  }
  const mapfix::QueryFrame frames[1] = {mapfix::QueryFrame{}};
  mapfix::Intrinsics k;
  k.fx = k.fy = 500;
  k.cx = 320;
  k.cy = 240;
  k.width = 640;
  k.height = 480;
  mapfix::LocateQuery query;
  query.lines = mapfix::Span<const mapfix::QueryLine>(lines, 3);
  query.frames = mapfix::Span<const mapfix::QueryFrame>(frames, 1);
  query.camera = mapfix::Camera(k);
  mapfix::LocateResult result;
  (void)localizer.locate(query, mapfix::LocateMethod::kConventional, &result);
  query.kind = mapfix::ViewKind::kPanorama;
  (void)localizer.locate(query, mapfix::LocateMethod::kEnhanced, &result);
  return 0;
}
