#include "mapfix/io/tin.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "mapfix/io/scene_data.hpp"

namespace mapfix::io {

namespace {

using EdgeKey = std::pair<std::uint32_t, std::uint32_t>;

struct Mesh {
  std::vector<std::array<std::uint32_t, 3>> tris;  // welded vertex indices
  std::vector<Eigen::Vector3d> normals;            // unit, zero when degenerate
  std::vector<double> areas;
  std::map<EdgeKey, std::vector<std::uint32_t>> edge_triangles;
};

Mesh buildMesh(const std::vector<Eigen::Vector3d>& v, const std::vector<std::array<std::uint32_t, 3>>& in) {
  const std::vector<std::uint32_t> weld = weldVertices(v);
  Mesh m;
  for (std::uint32_t t = 0; t < in.size(); ++t) {
    const std::array<std::uint32_t, 3> w{weld[in[t][0]], weld[in[t][1]], weld[in[t][2]]};
    const Eigen::Vector3d a = (v[w[1]] - v[w[0]]).cross(v[w[2]] - v[w[0]]);
    const double extent = std::max((v[w[1]] - v[w[0]]).squaredNorm(), (v[w[2]] - v[w[0]]).squaredNorm());
    const bool good = a.norm() > 1e-12 * extent && a.allFinite();
    m.tris.push_back(w);
    m.normals.push_back(good ? a.normalized() : Eigen::Vector3d::Zero());
    m.areas.push_back(good ? 0.5 * a.norm() : 0.0);
    if (!good) continue;
    for (int k = 0; k < 3; ++k) m.edge_triangles[std::minmax(w[k], w[(k + 1) % 3])].push_back(t);
  }
  return m;
}

// Region growing from `seed` (iterative: a recursive version overflows the stack on big TINs).
std::vector<std::uint32_t> growRegion(const Mesh& m, std::uint32_t seed, double cos_tol,
                                      std::vector<int>* group, int id) {
  std::vector<std::uint32_t> members{seed}, stack{seed};
  (*group)[seed] = id;
  while (!stack.empty()) {
    const std::uint32_t t = stack.back();
    stack.pop_back();
    for (int k = 0; k < 3; ++k) {
      const auto it = m.edge_triangles.find(std::minmax(m.tris[t][k], m.tris[t][(k + 1) % 3]));
      for (std::uint32_t n : it->second) {
        if ((*group)[n] >= 0 || std::abs(m.normals[n].dot(m.normals[seed])) < cos_tol) continue;
        (*group)[n] = id;
        members.push_back(n);
        stack.push_back(n);
      }
    }
  }
  return members;
}

// Directed boundary edges of a group: those its triangles use once, oriented about the seed.
std::multimap<std::uint32_t, std::uint32_t> boundaryEdges(const Mesh& m,
                                                          const std::vector<std::uint32_t>& members) {
  std::map<EdgeKey, int> count;
  for (std::uint32_t t : members) {
    for (int k = 0; k < 3; ++k) ++count[std::minmax(m.tris[t][k], m.tris[t][(k + 1) % 3])];
  }
  const Eigen::Vector3d& ref = m.normals[members[0]];
  std::multimap<std::uint32_t, std::uint32_t> out;
  for (std::uint32_t t : members) {
    const bool flip = m.normals[t].dot(ref) < 0;
    for (int k = 0; k < 3; ++k) {
      std::uint32_t a = m.tris[t][k], b = m.tris[t][(k + 1) % 3];
      if (count[std::minmax(a, b)] != 1) continue;
      if (flip) std::swap(a, b);
      out.emplace(a, b);
    }
  }
  return out;
}

std::vector<std::vector<std::uint32_t>> orderLoops(std::multimap<std::uint32_t, std::uint32_t> edges) {
  std::vector<std::vector<std::uint32_t>> loops;
  while (!edges.empty()) {
    auto it = edges.begin();
    const std::uint32_t start = it->first;
    std::vector<std::uint32_t> loop{start};
    std::uint32_t cur = it->second;
    edges.erase(it);
    while (cur != start) {
      loop.push_back(cur);
      it = edges.find(cur);
      if (it == edges.end()) break;  // an open chain (non-manifold input): close it here
      cur = it->second;
      edges.erase(it);
    }
    if (loop.size() >= 3) loops.push_back(loop);
  }
  return loops;
}

std::vector<std::uint32_t> dropCollinear(const std::vector<Eigen::Vector3d>& v,
                                         const std::vector<std::uint32_t>& loop) {
  std::vector<std::uint32_t> out;
  const std::size_t n = loop.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d0 = v[loop[i]] - v[loop[(i + n - 1) % n]];
    const Eigen::Vector3d d1 = v[loop[(i + 1) % n]] - v[loop[i]];
    if (d0.cross(d1).norm() > 1e-9 * d0.norm() * d1.norm() || d0.dot(d1) < 0) out.push_back(loop[i]);
  }
  return out.size() >= 3 ? out : loop;
}

TinPolygon polygonOf(const std::vector<Eigen::Vector3d>& v, const Mesh& m,
                     std::vector<std::uint32_t> members) {
  TinPolygon p;
  const Eigen::Vector3d& ref = m.normals[members[0]];
  for (std::uint32_t t : members)
    p.normal += m.normals[t] * (m.normals[t].dot(ref) < 0 ? -m.areas[t] : m.areas[t]);
  p.normal.normalize();
  for (const auto& loop : orderLoops(boundaryEdges(m, members))) p.loops.push_back(dropCollinear(v, loop));
  // The outline is the loop enclosing the largest area counter-clockwise; holes run clockwise.
  std::stable_sort(p.loops.begin(), p.loops.end(), [&](const auto& a, const auto& b) {
    return loopAreaVector(v, a).dot(p.normal) > loopAreaVector(v, b).dot(p.normal);
  });
  std::sort(members.begin(), members.end());
  p.triangles = std::move(members);
  return p;
}

}  // namespace

TinResult tinToPolygons(const std::vector<Eigen::Vector3d>& vertices,
                        const std::vector<std::array<std::uint32_t, 3>>& triangles,
                        const TinOptions& options) {
  const Mesh m = buildMesh(vertices, triangles);
  const double cos_tol = std::cos(options.angle_tolerance_rad);
  std::vector<int> group(triangles.size(), -1);
  TinResult result;
  for (std::uint32_t t = 0; t < triangles.size(); ++t) {
    if (m.areas[t] == 0.0) {
      ++result.degenerate_triangles;
      continue;
    }
    if (group[t] >= 0) continue;
    const auto members = growRegion(m, t, cos_tol, &group, int(result.polygons.size()));
    result.polygons.push_back(polygonOf(vertices, m, members));
  }
  return result;
}

}  // namespace mapfix::io
