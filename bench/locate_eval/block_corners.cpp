#include "block_corners.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace mapfix::locate_eval {

namespace {

constexpr double kRightPx = 4.0;     // detection noise and the corner's blur: a right corner
constexpr double kOnEdgePx = 3.0;    // a point this near a true edge's image lies on that edge
constexpr double kTwinAlongM = 0.05;
constexpr double kSamePilasterM = 0.75;  // a pilaster's diagonal is 0.72 m

int edgeOfCorner(const std::vector<TrueEdge>& edges, const Eigen::Vector3d& corner) {
  for (std::size_t e = 0; e < edges.size(); ++e) {
    if ((edges[e].bottom - corner).norm() < 1e-6 || (edges[e].top - corner).norm() < 1e-6) return int(e);
  }
  return -1;
}

double segmentDistancePx(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = b - a;
  const double t = std::clamp((p - a).dot(d) / std::max(d.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + t * d - p).norm();
}

// The true edge the pixel lies on (the nearest in depth of those within kOnEdgePx), or -1.
int observedEdge(const Camera& camera, const Pose& truth, const std::vector<TrueEdge>& edges,
                 const Eigen::Vector2d& px) {
  int best = -1;
  double best_depth = std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const Eigen::Vector3d b = truth.apply(edges[e].bottom), t = truth.apply(edges[e].top);
    Eigen::Vector2d ub, ut;
    if (!camera.project(b, &ub, 0.1) || !camera.project(t, &ut, 0.1)) continue;
    if (segmentDistancePx(ub, ut, px) > kOnEdgePx) continue;
    const double depth = 0.5 * (b.z() + t.z());
    if (depth < best_depth) best_depth = depth, best = int(e);
  }
  return best;
}

bool insideImage(const Camera& camera, const Eigen::Vector2d& uv) {
  const Intrinsics& k = camera.intrinsics();
  return uv.x() >= 0 && uv.y() >= 0 && uv.x() <= k.width - 1 && uv.y() <= k.height - 1;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int nearestVertex(const std::vector<Eigen::Vector3d>& vertices, const Eigen::Vector3d& p, double* distance) {
  int best = -1;
  *distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const double d = (vertices[i] - p).norm();
    if (d < *distance) *distance = d, best = int(i);
  }
  return best;
}

const char* cornerClassName(CornerClass c) {
  static const char* names[] = {"right", "end-outside", "end-inside", "same-pilaster", "pilaster", "twin", "other", "clutter",
                                "unmapped"};
  return names[int(c)];
}

CornerVerdict classifyCorner(const SweepControlPoint& c, const Camera& camera, const Pose& truth,
                             const std::vector<TrueEdge>& edges, const std::vector<Eigen::Vector3d>& map_vertices,
                             const std::vector<Eigen::Vector3d>& true_vertices) {
  CornerVerdict v;
  v.frame = c.frame;
  double map_distance = 0.0;
  const int vertex = nearestVertex(map_vertices, c.p_model, &map_distance);
  if (vertex < 0 || map_distance > 1e-6) return v;
  const Eigen::Vector3d corner = true_vertices[std::size_t(vertex)];
  const int matched = edgeOfCorner(edges, corner);
  if (matched < 0) return v;
  v.top = (edges[std::size_t(matched)].top - corner).norm() < 1e-6;
  v.building = edges[std::size_t(matched)].building;
  const Eigen::Vector3d corner_camera = truth.apply(corner);
  Eigen::Vector2d uv;
  const bool projects = camera.project(corner_camera, &uv, 0.1);
  v.px = projects ? (uv - c.uv_px).norm() : std::numeric_limits<double>::infinity();
  const Eigen::Vector3d ray = camera.unproject(c.uv_px).normalized();
  v.m = (corner_camera - corner_camera.dot(ray) * ray).norm();
  if (projects && v.px < kRightPx) {
    v.kind = CornerClass::kRight;
    return v;
  }
  const int seen = observedEdge(camera, truth, edges, c.uv_px);
  if (seen < 0) {
    v.kind = CornerClass::kClutter;
  } else if (seen == matched) {
    v.kind = projects && insideImage(camera, uv) ? CornerClass::kEndInside : CornerClass::kEndOutside;
  } else if (edges[std::size_t(seen)].building == edges[std::size_t(matched)].building) {
    v.pilaster_gap_m = (edges[std::size_t(seen)].bottom - edges[std::size_t(matched)].bottom).head<2>().norm();
    v.kind = v.pilaster_gap_m <= kSamePilasterM ? CornerClass::kSamePilaster : CornerClass::kPilaster;
  } else if (edges[std::size_t(seen)].building == edges[std::size_t(matched)].twin &&
             std::abs(edges[std::size_t(seen)].along - edges[std::size_t(matched)].along) < kTwinAlongM) {
    v.kind = CornerClass::kTwin;
  } else {
    v.kind = CornerClass::kOther;
  }
  return v;
}

void printCornerClasses(const char* label, const std::vector<CornerVerdict>& v, bool detail) {
  int count[int(CornerClass::kCount)] = {};
  std::vector<double> px, m, gaps;
  for (const CornerVerdict& c : v) {
    ++count[int(c.kind)];
    if (c.kind == CornerClass::kRight || c.kind == CornerClass::kUnmapped) continue;
    if (std::isfinite(c.px)) px.push_back(c.px);
    m.push_back(c.m);
    if (c.kind == CornerClass::kPilaster || c.kind == CornerClass::kSamePilaster) gaps.push_back(c.pilaster_gap_m);
  }
  const int wrong = int(v.size()) - count[int(CornerClass::kRight)] - count[int(CornerClass::kUnmapped)];
  std::printf("  corners %s: %zu, wrong %d (%.0f %%):", label, v.size(), wrong,
              v.empty() ? 0.0 : 100.0 * wrong / double(v.size()));
  for (int k = 0; k < int(CornerClass::kCount); ++k) std::printf(" %s %d", cornerClassName(CornerClass(k)), count[k]);
  std::printf("; wrong: %.1f / %.1f px, %.2f / %.2f m (median / max)", median(px),
              px.empty() ? 0.0 : *std::max_element(px.begin(), px.end()), median(m),
              m.empty() ? 0.0 : *std::max_element(m.begin(), m.end()));
  if (!gaps.empty()) std::printf(", pilaster gap median %.2f m", median(gaps));
  // The map's error is one shift per building: how many independent ones the points carry.
  int per_building[16] = {};
  for (const CornerVerdict& c : v) {
    if (c.building >= 0 && c.building < 16) ++per_building[c.building];
  }
  int buildings = 0, largest = 0;
  for (int b : per_building) buildings += b > 0 ? 1 : 0, largest = std::max(largest, b);
  std::printf("; buildings %d, the largest's share %.0f %%\n", buildings, v.empty() ? 0.0 : 100.0 * largest / double(v.size()));
  if (!detail) return;
  for (const CornerVerdict& c : v)
    std::printf("    frame %u %s: %s %.1f px %.2f m gap %.2f m\n", c.frame, c.top ? "top" : "bottom",
                cornerClassName(c.kind), c.px, c.m, c.pilaster_gap_m);
}

CornerHits cornerHits(const LocateDb& db, std::uint32_t view, Span<const QueryLine> frame_lines, const Camera& camera,
                      const std::vector<Pose>& poses, const std::vector<char>& posed, double px) {
  CornerHits h;
  const Span<const DbLine> lines = db.viewLines(view);
  for (const QueryLine& q : frame_lines) {
    if (!posed[q.frame]) continue;
    const Eigen::Vector2d ends_px[2] = {q.top_px, q.bottom_px};
    for (int e = 0; e < 2; ++e) {
      if ((q.corner_ends & (1u << e)) == 0) continue;
      ++h.ends;
      bool hit = false;
      for (const DbLine& l : lines) {
        const double* m = e == 0 ? l.top_model : l.bottom_model;
        Eigen::Vector2d uv;
        hit = hit || (camera.project(poses[q.frame].apply(Eigen::Vector3d(m[0], m[1], m[2])), &uv, 0.1) &&
                      (uv - ends_px[e]).norm() < px);
      }
      h.hits += hit ? 1 : 0;
    }
  }
  return h;
}

}  // namespace mapfix::locate_eval
