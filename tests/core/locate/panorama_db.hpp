#pragma once
// A database of one panorama view for the localizer's tests: the caller fills `lines` (view
// coordinates from the view's spot, model points, class, edge); bindPanorama() sorts them by
// azimuth, computes their enhanced series and binds the spans.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "mapfix/locate/hashing.hpp"
#include "mapfix/locate/locate_db.hpp"

namespace mapfix::test {

struct PanoramaDb {
  std::vector<DbView> views = std::vector<DbView>(1);
  std::vector<DbLine> lines;
  std::vector<std::uint8_t> series;
  std::vector<std::uint32_t> key_offsets = std::vector<std::uint32_t>(1, 0);
  LocateDb db;
};

// The view's camera stands at `centre` (model axes); the default hashing parameters.
inline void bindPanorama(const Eigen::Vector3d& centre, PanoramaDb* p) {
  std::sort(p->lines.begin(), p->lines.end(),
            [](const DbLine& a, const DbLine& b) { return a.top_view[0] < b.top_view[0]; });
  const HashConfig hash;
  std::vector<HashLine> h;
  for (const DbLine& l : p->lines) h.push_back(hashLine(l));
  const std::size_t n = 2 * hash.enhanced_bins;
  p->series.assign(h.size() * n, 0);
  for (std::size_t i = 0; i < h.size(); ++i) enhancedSeries(hash, Span<const HashLine>(h), i, p->series.data() + i * n);
  DbView& v = p->views[0];
  v = DbView{};
  v.camera_T_model[0] = v.camera_T_model[5] = v.camera_T_model[10] = 1.0;
  v.camera_T_model[3] = -centre.x();
  v.camera_T_model[7] = -centre.y();
  v.camera_T_model[11] = -centre.z();
  v.kind = std::uint32_t(ViewKind::kPanorama);
  v.line_count = std::uint32_t(p->lines.size());
  p->db.views = Span<const DbView>(p->views.data(), p->views.size());
  p->db.lines = Span<const DbLine>(p->lines.data(), p->lines.size());
  p->db.key_offsets = Span<const std::uint32_t>(p->key_offsets.data(), p->key_offsets.size());
  p->db.series = Span<const std::uint8_t>(p->series.data(), p->series.size());
  p->db.series_length = std::uint32_t(n);
  p->db.hash = hash;
}

}  // namespace mapfix::test
