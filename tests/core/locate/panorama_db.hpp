#pragma once
// A database of panorama views for the localizer's tests: the caller fills `lines` (view
// coordinates from the view's spot, model points, class, edge); bindPanorama() / bindPanoramas()
// sort them by azimuth, compute their enhanced series and bind the spans.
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

// Several panorama views: view k stands at centres[k] (model axes) and holds the next counts[k]
// lines of p->lines, which are sorted by azimuth within each view; the default hashing parameters.
inline void bindPanoramas(const std::vector<Eigen::Vector3d>& centres,
                          const std::vector<std::uint32_t>& counts, PanoramaDb* p) {
  const HashConfig hash;
  const std::size_t n = 2 * hash.enhanced_bins;
  p->views.assign(centres.size(), DbView{});
  p->series.assign(p->lines.size() * n, 0);
  std::uint32_t first = 0;
  for (std::size_t k = 0; k < centres.size(); ++k) {
    const auto begin = p->lines.begin() + first, end = begin + counts[k];
    std::sort(begin, end, [](const DbLine& a, const DbLine& b) { return a.top_view[0] < b.top_view[0]; });
    std::vector<HashLine> h;
    for (auto l = begin; l != end; ++l) h.push_back(hashLine(*l));
    for (std::size_t i = 0; i < h.size(); ++i)
      enhancedSeries(hash, Span<const HashLine>(h), i, p->series.data() + (first + i) * n);
    DbView& v = p->views[k];
    v.camera_T_model[0] = v.camera_T_model[5] = v.camera_T_model[10] = 1.0;
    v.camera_T_model[3] = -centres[k].x();
    v.camera_T_model[7] = -centres[k].y();
    v.camera_T_model[11] = -centres[k].z();
    v.kind = std::uint32_t(ViewKind::kPanorama);
    v.first_line = v.first_series = first;
    v.line_count = counts[k];
    first += counts[k];
  }
  p->db.views = Span<const DbView>(p->views.data(), p->views.size());
  p->db.lines = Span<const DbLine>(p->lines.data(), p->lines.size());
  p->db.key_offsets = Span<const std::uint32_t>(p->key_offsets.data(), p->key_offsets.size());
  p->db.series = Span<const std::uint8_t>(p->series.data(), p->series.size());
  p->db.series_length = std::uint32_t(n);
  p->db.hash = hash;
}

// One view whose camera stands at `centre`.
inline void bindPanorama(const Eigen::Vector3d& centre, PanoramaDb* p) {
  bindPanoramas({centre}, {std::uint32_t(p->lines.size())}, p);
}

}  // namespace mapfix::test
