// MissDiagnosis: the cause of each missed vertical model edge (line_misses.hpp).
#include "line_misses.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mapfix/locate/hashing.hpp"

namespace mapfix::locate_eval {

namespace {

// A grey-level step across a line this large is about Canny's low threshold (30 Sobel units:
// a step of d grey levels gives ~4 d after the 3x3 Sobel).
constexpr double kStepGrey = 8.0;

double bilinear(ConstImageU8 im, double x, double y) {
  x = std::clamp(x, 0.0, im.width - 1.001);
  y = std::clamp(y, 0.0, im.height - 1.001);
  const int x0 = int(x), y0 = int(y);
  const double fx = x - x0, fy = y - y0;
  const double a = im.at(x0, y0) * (1 - fx) + im.at(x0 + 1, y0) * fx;
  const double b = im.at(x0, y0 + 1) * (1 - fx) + im.at(x0 + 1, y0 + 1) * fx;
  return a * (1 - fy) + b * fy;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

struct MissDiagnosis::Measure {
  int frame = -1;
  double visible_px = 0;             // projection inside the frame
  double step_real = 0, step_clean = 0;  // median grey step across it
  double contrast_real_px = 0, contrast_clean_px = 0;  // length with a step >= kStepGrey
  double edge_fraction = 0;          // samples with a Canny edge pixel within 1 px
  int near_segments = 0;
  double longest_segment_px = 0;     // of the segments along it
  double longest_upright_px = 0;     // ... of those >= min_segment_px that pass the lean test
  double longest_line_px = 0;        // the vertical-line extractor's output from them
};

bool MissDiagnosis::init(const io::LocateFramesOptions& options, const Intrinsics& k) {
  options_ = options;
  camera_ = Camera(k);
  memory_.assign(LineFeatureExtractor::requiredBytes(options.features, k.width, k.height) +
                     VerticalLineExtractor::arenaBytes(options.vertical_lines) + 4096,
                 0);
  arena_ = Arena(memory_.data(), memory_.size());
  return ok(features_.init(options.features, k.width, k.height, arena_)) &&
         ok(vertical_.init(options.vertical_lines, &arena_));
}

MissDiagnosis::Measure MissDiagnosis::measure(const MissFrame& frame, const MissedEdge& edge, int frame_index) {
  Measure m;
  m.frame = frame_index;
  const Intrinsics& k = camera_.intrinsics();
  std::vector<Eigen::Vector2d> px;  // the projection's samples inside the frame (3 px margin)
  constexpr int kSamples = 600;
  for (int i = 0; i <= kSamples; ++i) {
    const Eigen::Vector3d p = edge.top_model + (edge.bottom_model - edge.top_model) * (double(i) / kSamples);
    const Eigen::Vector3d c = frame.truth.rotation * p + frame.truth.translation;
    Eigen::Vector2d uv;
    if (!camera_.project(c, &uv, 0.05)) continue;
    if (uv.x() < 3 || uv.y() < 3 || uv.x() > k.width - 4 || uv.y() > k.height - 4) continue;
    px.push_back(uv);
  }
  if (px.size() < 2) return m;
  m.visible_px = (px.back() - px.front()).norm();
  const Eigen::Vector2d dir = (px.back() - px.front()).normalized(), normal(-dir.y(), dir.x());
  const double spacing = m.visible_px / double(px.size() - 1);
  std::vector<double> real, clean;
  int edges = 0;
  const ImageView<std::uint8_t> map = features_.edges().edgeMap();
  for (const Eigen::Vector2d& p : px) {
    const Eigen::Vector2d a = p + 2.0 * normal, b = p - 2.0 * normal;
    real.push_back(std::abs(bilinear(frame.image, a.x(), a.y()) - bilinear(frame.image, b.x(), b.y())));
    clean.push_back(std::abs(bilinear(frame.clean, a.x(), a.y()) - bilinear(frame.clean, b.x(), b.y())));
    m.contrast_real_px += real.back() >= kStepGrey ? spacing : 0;
    m.contrast_clean_px += clean.back() >= kStepGrey ? spacing : 0;
    bool edge_pixel = false;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        edge_pixel = edge_pixel || (map.at(int(std::lround(p.x())) + dx, int(std::lround(p.y())) + dy) &
                                    edge_code::kMask) == edge_code::kEdge;
    edges += edge_pixel ? 1 : 0;
  }
  m.step_real = median(real);
  m.step_clean = median(clean);
  m.edge_fraction = double(edges) / double(px.size());
  // Segments along the projection: both ends within 2.5 px of its line, direction within 5 deg.
  std::vector<LineSegment> near;
  for (const LineSegment& s : features_.segments()) {
    if (std::abs(normal.dot(s.p0 - px.front())) > 2.5 || std::abs(normal.dot(s.p1 - px.front())) > 2.5 ||
        std::abs(s.direction.dot(normal)) > 0.087)
      continue;
    near.push_back(s);
    m.longest_segment_px = std::max(m.longest_segment_px, s.length());
    const Eigen::Vector3d r0 = frame.camera_R_level.transpose() * camera_.unproject(s.p0);
    const Eigen::Vector3d r1 = frame.camera_R_level.transpose() * camera_.unproject(s.p1);
    const Eigen::Vector2d v0 = viewCoordinates(ViewKind::kPanorama, r0), v1 = viewCoordinates(ViewKind::kPanorama, r1);
    const double lean = std::abs(std::remainder(v1.x() - v0.x(), kTwoPi)) / std::max(1e-9, std::abs(v1.y() - v0.y()));
    if (s.length() >= options_.vertical_lines.min_segment_px && lean <= options_.vertical_lines.max_lean)
      m.longest_upright_px = std::max(m.longest_upright_px, s.length());
  }
  m.near_segments = int(near.size());
  std::vector<QueryLine> storage(256);
  ExternalVector<QueryLine> lines;
  lines.bind(Span<QueryLine>(storage.data(), storage.size()));
  (void)vertical_.addFrame(Span<const LineSegment>(near.data(), near.size()), camera_, frame.camera_R_level, 0,
                           ViewKind::kPanorama, &lines);
  for (const QueryLine& l : lines) m.longest_line_px = std::max(m.longest_line_px, (l.bottom_px - l.top_px).norm());
  return m;
}

// The first cause that explains the miss, in the order the extraction meets them.
std::string MissDiagnosis::cause(const Measure& m) const {
  const double min_px = options_.vertical_lines.min_length_px;
  if (m.visible_px < min_px) return "A: shorter than min_length_px in every frame (border, extent)";
  if (m.contrast_clean_px < min_px) return "B: no contrast even without clutter (same shade)";
  if (m.contrast_real_px < min_px) return "C: occluded by clutter";
  if (m.edge_fraction * m.visible_px < min_px) return "D: contrast, but no Canny edge on it";
  if (m.longest_segment_px < options_.vertical_lines.min_segment_px) return "E: fragments < min_segment_px";
  if (m.longest_upright_px <= 0) return "F: segments fail the lean test";
  if (m.longest_line_px < min_px) return "G: joined line < min_length_px";
  return "H: a line is extracted (lost later: class, height overlap, sweep merge)";
}

void MissDiagnosis::addSweep(int sweep, const std::vector<MissFrame>& frames, const std::vector<MissedEdge>& edges) {
  std::vector<Measure> best(edges.size());
  for (std::size_t f = 0; f < frames.size(); ++f) {
    (void)features_.extract(frames[f].image, VerticalReference::fromGravity(
                                                 gravityDirectionInCamera(frames[f].camera_R_level), camera_.intrinsics()));
    int long_segments = 0;  // what the sweep resection's vanishing points get (30 px, its default)
    for (const LineSegment& seg : features_.segments()) long_segments += seg.length() >= 30.0 ? 1 : 0;
    char row[120];
    std::snprintf(row, sizeof(row), "sweep %2d frame %zu: %d segments >= 30 px", sweep, f, long_segments);
    frame_rows_.emplace_back(row);
    for (std::size_t e = 0; e < edges.size(); ++e) {
      const Measure m = measure(frames[f], edges[e], int(f));
      // The frame where it has most contrast in the rendered image (then the longest projection).
      if (m.contrast_real_px + 1e-3 * m.visible_px > best[e].contrast_real_px + 1e-3 * best[e].visible_px) best[e] = m;
    }
  }
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const Measure& m = best[e];
    const std::string c = cause(m);
    char row[400];
    std::snprintf(row, sizeof(row),
                  "sweep %2d edge at %.2f %.2f z [%.2f %.2f] frame %d: visible %.0f px, step %.0f (clean %.0f) grey, "
                  "contrast %.0f (clean %.0f) px, Canny %.0f %%, segments %d longest %.0f upright %.0f line %.0f px -> %s",
                  sweep, edges[e].top_model.x(), edges[e].top_model.y(), edges[e].bottom_model.z(), edges[e].top_model.z(),
                  m.frame, m.visible_px, m.step_real, m.step_clean, m.contrast_real_px, m.contrast_clean_px,
                  100 * m.edge_fraction, m.near_segments, m.longest_segment_px, m.longest_upright_px, m.longest_line_px,
                  c.c_str());
    rows_.emplace_back(row);
    auto it = std::find_if(counts_.begin(), counts_.end(), [&](const auto& p) { return p.first == c; });
    if (it == counts_.end()) counts_.emplace_back(c, 1);
    else ++it->second;
  }
}

void MissDiagnosis::print() const {
  for (const std::string& r : frame_rows_) std::printf("frame %s\n", r.c_str());
  for (const std::string& r : rows_) std::printf("miss %s\n", r.c_str());
  std::vector<std::pair<std::string, int>> sorted = counts_;
  std::sort(sorted.begin(), sorted.end());
  for (const auto& [c, n] : sorted) std::printf("miss cause %s: %d\n", c.c_str(), n);
}

}  // namespace mapfix::locate_eval
