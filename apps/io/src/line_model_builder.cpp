// Derivation of the line model from faces (see buildLineModel in scene_data.hpp).
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "mapfix/io/scene_data.hpp"

namespace mapfix::io {

namespace {

// One face's use of an undirected edge, in the face's loop direction a -> b.
struct EdgeUse {
  std::uint32_t face;
  std::uint32_t a, b;
  Eigen::Vector3d inward;
};

using EdgeKey = std::pair<std::uint32_t, std::uint32_t>;

EdgeKey keyOf(const std::vector<std::uint32_t>& weld, std::uint32_t a, std::uint32_t b) {
  return std::minmax(weld[a], weld[b]);
}

// A loop as a ring of welded-distinct vertices.
std::vector<std::uint32_t> loopRing(const SceneData& s, const FaceLoop& loop,
                                    const std::vector<std::uint32_t>& weld) {
  std::vector<std::uint32_t> ring;
  for (std::uint32_t k = 0; k < loop.count; ++k) {
    const std::uint32_t v = s.loop_indices[loop.first + k];
    if (ring.empty() || weld[ring.back()] != weld[v]) ring.push_back(v);
  }
  while (ring.size() > 1 && weld[ring.front()] == weld[ring.back()]) ring.pop_back();
  return ring;
}

// Corners: (welded) vertices where some face's outline turns by more than the tolerance. A vertex
// on a straight run in every loop through it (a grid split, a tessellation's boundary vertex,
// or one that survey noise or rounding moved a hair off the line) is not a corner, so the faces
// along a run see one edge between the same two corners. Corners are decided over all loops, so
// two faces along a run always split it at the same vertices.
std::vector<bool> cornerVertices(const SceneData& s, const std::vector<std::uint32_t>& weld,
                                 double sin_tolerance) {
  std::vector<bool> corner(s.vertices.size(), false);
  for (const FaceLoop& loop : s.loops) {
    const std::vector<std::uint32_t> ring = loopRing(s, loop, weld);
    const std::size_t n = ring.size();
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d d0 = s.vertices[ring[k]] - s.vertices[ring[(k + n - 1) % n]];
      const Eigen::Vector3d d1 = s.vertices[ring[(k + 1) % n]] - s.vertices[ring[k]];
      const bool straight = d0.dot(d1) > 0 && d0.cross(d1).norm() <= sin_tolerance * d0.norm() * d1.norm();
      if (!straight || n <= 3) corner[weld[ring[k]]] = true;
    }
  }
  return corner;
}

std::map<EdgeKey, std::vector<EdgeUse>> collectEdgeUses(const SceneData& s,
                                                        const std::vector<std::uint32_t>& weld,
                                                        double sin_tolerance) {
  const std::vector<bool> corner = cornerVertices(s, weld, sin_tolerance);
  std::map<EdgeKey, std::vector<EdgeUse>> uses;
  for (std::uint32_t f = 0; f < s.faces.size(); ++f) {
    const Face& face = s.faces[f];
    for (std::uint32_t l = face.first_loop; l < face.first_loop + face.loop_count; ++l) {
      std::vector<std::uint32_t> corners;
      for (std::uint32_t v : loopRing(s, s.loops[l], weld)) {
        if (corner[weld[v]]) corners.push_back(v);
      }
      for (std::size_t k = 0; k < corners.size() && corners.size() >= 2; ++k) {
        const std::uint32_t a = corners[k], b = corners[(k + 1) % corners.size()];
        if (weld[a] == weld[b]) continue;
        // Loops run counter-clockwise about the normal (holes clockwise), so the face is on the
        // left of a -> b: normal x direction points into it.
        const Eigen::Vector3d inward = face.normal.cross(s.vertices[b] - s.vertices[a]).normalized();
        uses[keyOf(weld, a, b)].push_back(EdgeUse{f, a, b, inward});
      }
    }
  }
  return uses;
}

ModelEdge edgeBetween(const SceneData& s, std::uint32_t a, std::uint32_t b) {
  ModelEdge e;
  e.vertex[0] = a;
  e.vertex[1] = b;
  e.p_model[0] = s.vertices[a];
  e.p_model[1] = s.vertices[b];
  return e;
}

void setFace(const SceneData& s, const EdgeUse& use, int slot, ModelEdge* e) {
  e->face[slot] = use.face;
  e->normal[slot] = s.faces[use.face].normal;
  e->inward[slot] = use.inward;
}

// The edge of a list of face uses: an outline edge for one use, the first non-coplanar pair for
// more; false when every pair is coplanar (an edge inside one planar face).
bool edgeFromUses(const SceneData& s, const std::vector<EdgeUse>& uses, double cos_tolerance, ModelEdge* e) {
  *e = edgeBetween(s, uses[0].a, uses[0].b);
  if (uses.size() == 1) {
    setFace(s, uses[0], 0, e);
    return true;
  }
  for (std::size_t i = 0; i < uses.size(); ++i) {
    for (std::size_t j = i + 1; j < uses.size(); ++j) {
      // Anti-parallel normals count as coplanar too: inconsistently wound TIN exports.
      const double c = std::abs(s.faces[uses[i].face].normal.dot(s.faces[uses[j].face].normal));
      if (uses[i].face == uses[j].face || c >= cos_tolerance) continue;
      *e = edgeBetween(s, uses[i].a, uses[i].b);
      setFace(s, uses[i], 0, e);
      setFace(s, uses[j], 1, e);
      return true;
    }
  }
  return false;
}

}  // namespace

std::vector<std::uint32_t> weldVertices(const std::vector<Eigen::Vector3d>& vertices) {
  std::map<std::array<double, 3>, std::uint32_t> first;
  std::vector<std::uint32_t> canonical(vertices.size());
  for (std::uint32_t i = 0; i < vertices.size(); ++i) {
    const std::array<double, 3> key{vertices[i].x(), vertices[i].y(), vertices[i].z()};
    canonical[i] = first.emplace(key, i).first->second;
  }
  return canonical;
}

void buildLineModel(const std::vector<std::uint32_t>& segment_pairs, const SceneOptions& options,
                    SceneData* scene) {
  SceneData& s = *scene;
  s.edges.clear();
  const std::vector<std::uint32_t> weld = weldVertices(s.vertices);
  const std::map<EdgeKey, std::vector<EdgeUse>> uses =
      collectEdgeUses(s, weld, std::sin(options.coplanar_tolerance_rad));
  const double cos_tolerance = std::cos(options.coplanar_tolerance_rad);
  for (const auto& entry : uses) {
    ModelEdge e;
    if (edgeFromUses(s, entry.second, cos_tolerance, &e)) s.edges.push_back(e);
  }
  for (std::size_t i = 0; i + 1 < segment_pairs.size(); i += 2) {
    const std::uint32_t a = segment_pairs[i], b = segment_pairs[i + 1];
    // A segment along a face edge is that edge (ViSP does not add such segments twice either).
    if (weld[a] == weld[b] || uses.count(keyOf(weld, a, b)) != 0) continue;
    s.edges.push_back(edgeBetween(s, a, b));
  }
  for (ModelEdge& e : s.edges) classifyEdge(&e, options.up, options.classes);
}

}  // namespace mapfix::io
