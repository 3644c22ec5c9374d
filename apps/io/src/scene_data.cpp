#include "mapfix/io/scene_data.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace mapfix::io {

std::string LoadError::toString() const {
  return where.file + ":" + std::to_string(where.line) + ": " + message;
}

SceneView SceneData::view() const {
  return SceneView{vertices, loop_indices, loops, faces, triangles, edges};  // spans over the vectors
}

Eigen::Vector3d loopAreaVector(const std::vector<Eigen::Vector3d>& vertices,
                               const std::vector<std::uint32_t>& loop) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  if (loop.empty()) return n;
  const Eigen::Vector3d& origin = vertices[loop[0]];  // about a vertex: large coordinates cancel
  for (std::size_t i = 1; i + 1 < loop.size(); ++i) {
    n += (vertices[loop[i]] - origin).cross(vertices[loop[i + 1]] - origin);
  }
  return n;
}

namespace {

// Loop in 2D, projected along the normal's dominant axis and flipped so it is counter-clockwise.
std::vector<Eigen::Vector2d> projectLoop(const std::vector<Eigen::Vector3d>& vertices,
                                         const std::vector<std::uint32_t>& loop,
                                         const Eigen::Vector3d& normal) {
  int axis = 0;
  normal.cwiseAbs().maxCoeff(&axis);
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  const bool flip = normal[axis] < 0;
  std::vector<Eigen::Vector2d> q;
  q.reserve(loop.size());
  for (std::uint32_t i : loop) q.emplace_back(vertices[i][u], flip ? -vertices[i][v] : vertices[i][v]);
  return q;
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

bool isEar(const std::vector<Eigen::Vector2d>& q, const std::vector<std::size_t>& ring, std::size_t k) {
  const std::size_t n = ring.size();
  const Eigen::Vector2d& a = q[ring[(k + n - 1) % n]];
  const Eigen::Vector2d& b = q[ring[k]];
  const Eigen::Vector2d& c = q[ring[(k + 1) % n]];
  if (!(cross2(a, b, c) > 0)) return false;
  for (std::size_t j = 0; j < n; ++j) {
    if (j == k || j == (k + 1) % n || j == (k + n - 1) % n) continue;
    const Eigen::Vector2d& p = q[ring[j]];
    if (cross2(a, b, p) >= 0 && cross2(b, c, p) >= 0 && cross2(c, a, p) >= 0) return false;
  }
  return true;
}

}  // namespace

void triangulatePolygon(const std::vector<Eigen::Vector3d>& vertices, const std::vector<std::uint32_t>& loop,
                        const Eigen::Vector3d& normal, std::vector<std::uint32_t>* triangles) {
  const std::vector<Eigen::Vector2d> q = projectLoop(vertices, loop, normal);
  std::vector<std::size_t> ring(loop.size());
  for (std::size_t i = 0; i < ring.size(); ++i) ring[i] = i;
  // Ear clipping is quadratic per ear; past this size (no real facade has it) cut a fan instead.
  constexpr std::size_t kMaxEarClipping = 512;
  const bool fan = ring.size() > kMaxEarClipping;
  std::size_t start = 0;
  while (ring.size() > 3) {
    // Resume the search where the last ear was cut: ears cluster, so this is nearly linear.
    std::size_t k = fan ? 1 : start % ring.size();
    std::size_t tried = 0;
    while (!fan && tried < ring.size() && !isEar(q, ring, k)) {
      k = (k + 1) % ring.size();
      ++tried;
    }
    if (!fan && tried == ring.size()) k = 1;  // no ear (slightly non-simple input): cut one anyway
    start = k;
    const std::size_t n = ring.size();
    for (std::size_t j : {(k + n - 1) % n, k, (k + 1) % n}) triangles->push_back(loop[ring[j]]);
    ring.erase(ring.begin() + std::ptrdiff_t(k));
  }
  if (ring.size() == 3) {
    for (std::size_t j : ring) triangles->push_back(loop[j]);
  }
}

std::uint32_t SceneBuilder::addVertex(const Eigen::Vector3d& p_model) {
  data_.vertices.push_back(p_model);
  return std::uint32_t(data_.vertices.size() - 1);
}

std::uint32_t SceneBuilder::beginFace(const std::vector<std::vector<std::uint32_t>>& loops,
                                      const Eigen::Vector3d& normal, const std::string& name,
                                      const SourceRef& where) {
  Face f;
  f.first_loop = std::uint32_t(data_.loops.size());
  f.loop_count = std::uint32_t(loops.size());
  f.normal = normal;
  f.offset = normal.dot(data_.vertices[loops[0][0]]);
  for (const auto& loop : loops) {
    data_.loops.push_back(FaceLoop{std::uint32_t(data_.loop_indices.size()), std::uint32_t(loop.size())});
    data_.loop_indices.insert(data_.loop_indices.end(), loop.begin(), loop.end());
  }
  data_.faces.push_back(f);
  data_.face_names.push_back(name);
  data_.face_sources.push_back(where);
  return std::uint32_t(data_.faces.size() - 1);
}

bool SceneBuilder::addPolygon(const std::vector<std::uint32_t>& loop_in, const std::string& name,
                              const SourceRef& where, LoadError* error) {
  // Drop repeated consecutive vertices (same index or same position): some exporters write them.
  std::vector<std::uint32_t> loop;
  for (std::uint32_t i : loop_in) {
    if (!loop.empty() && data_.vertices[loop.back()] == data_.vertices[i]) continue;
    loop.push_back(i);
  }
  while (loop.size() > 1 && data_.vertices[loop.front()] == data_.vertices[loop.back()]) loop.pop_back();
  const Eigen::Vector3d area =
      loop.size() >= 3 ? loopAreaVector(data_.vertices, loop) : Eigen::Vector3d::Zero();
  double extent = 0;
  for (std::uint32_t i : loop)
    extent = std::max(extent, (data_.vertices[i] - data_.vertices[loop[0]]).norm());
  if (loop.size() < 3 || !(area.norm() > 1e-9 * extent * extent) || !area.allFinite()) {
    *error = LoadError{where, "degenerate face (fewer than 3 distinct vertices or zero area)"};
    return false;
  }
  const Eigen::Vector3d normal = area.normalized();
  const std::uint32_t face = beginFace({loop}, normal, name, where);
  std::vector<std::uint32_t> tris;
  triangulatePolygon(data_.vertices, loop, normal, &tris);
  for (std::size_t i = 0; i + 2 < tris.size(); i += 3) {
    data_.triangles.push_back(Triangle{{tris[i], tris[i + 1], tris[i + 2]}, face});
  }
  return true;
}

bool SceneBuilder::addFaceWithTriangles(const std::vector<std::vector<std::uint32_t>>& loops,
                                        const std::vector<std::uint32_t>& triangle_vertices,
                                        const Eigen::Vector3d& normal, const std::string& name,
                                        const SourceRef& where, LoadError* error) {
  if (loops.empty() || loops[0].size() < 3 || triangle_vertices.size() % 3 != 0 || !(normal.norm() > 0.5)) {
    *error = LoadError{where, "degenerate face group"};
    return false;
  }
  const std::uint32_t face = beginFace(loops, normal.normalized(), name, where);
  for (std::size_t i = 0; i + 2 < triangle_vertices.size(); i += 3) {
    data_.triangles.push_back(
        Triangle{{triangle_vertices[i], triangle_vertices[i + 1], triangle_vertices[i + 2]}, face});
  }
  return true;
}

void SceneBuilder::addSegment(std::uint32_t a, std::uint32_t b) {
  segments_.push_back(a);
  segments_.push_back(b);
}

SceneData SceneBuilder::finish(const SceneOptions& options) {
  buildLineModel(segments_, options, &data_);
  SceneData out = std::move(data_);
  data_ = SceneData();
  segments_.clear();
  return out;
}

}  // namespace mapfix::io
