// Derivation of the line model from faces (see buildLineModel in scene_data.hpp).
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <map>
#include <utility>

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

std::map<EdgeKey, std::vector<EdgeUse>> collectEdgeUses(const SceneData& s, const std::vector<std::uint32_t>& weld) {
  std::map<EdgeKey, std::vector<EdgeUse>> uses;
  for (std::uint32_t f = 0; f < s.faces.size(); ++f) {
    const Face& face = s.faces[f];
    for (std::uint32_t l = face.first_loop; l < face.first_loop + face.loop_count; ++l) {
      const FaceLoop& loop = s.loops[l];
      for (std::uint32_t k = 0; k < loop.count; ++k) {
        const std::uint32_t a = s.loop_indices[loop.first + k];
        const std::uint32_t b = s.loop_indices[loop.first + (k + 1) % loop.count];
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

void buildLineModel(const std::vector<std::uint32_t>& segment_pairs, const SceneOptions& options, SceneData* scene) {
  SceneData& s = *scene;
  s.edges.clear();
  const std::vector<std::uint32_t> weld = weldVertices(s.vertices);
  const std::map<EdgeKey, std::vector<EdgeUse>> uses = collectEdgeUses(s, weld);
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
