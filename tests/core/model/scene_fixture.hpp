#pragma once
// Hand-built scenes for the core model tests (core tests cannot use the apps/io loaders): boxes
// and quads from outward counter-clockwise loops, with the line model derived the simple way
// (quadratic edge matching, fine for a handful of faces).
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

#include "mapfix/model/line_model.hpp"
#include "mapfix/model/scene.hpp"
#include "mapfix/model/visible_lines.hpp"
#include "mapfix_test.hpp"

namespace mapfix::test {

struct TestScene {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::uint32_t> loop_indices;
  std::vector<FaceLoop> loops;
  std::vector<Face> faces;
  std::vector<Triangle> triangles;
  std::vector<ModelEdge> edges;

  SceneView view() const { return SceneView{vertices, loop_indices, loops, faces, triangles, edges}; }

  std::uint32_t vertex(const Eigen::Vector3d& p) {
    vertices.push_back(p);
    return std::uint32_t(vertices.size() - 1);
  }

  // A convex planar face, counter-clockwise seen from outside.
  void quad(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    const std::uint32_t f = std::uint32_t(faces.size());
    Face face;
    face.first_loop = std::uint32_t(loops.size());
    face.loop_count = 1;
    face.normal = (vertices[b] - vertices[a]).cross(vertices[c] - vertices[a]).normalized();
    face.offset = face.normal.dot(vertices[a]);
    faces.push_back(face);
    loops.push_back(FaceLoop{std::uint32_t(loop_indices.size()), 4});
    loop_indices.insert(loop_indices.end(), {a, b, c, d});
    triangles.push_back(Triangle{{a, b, c}, f});
    triangles.push_back(Triangle{{a, c, d}, f});
  }

  // Axis-aligned box with all six faces.
  void box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    std::uint32_t v[8];
    for (int i = 0; i < 8; ++i) {
      v[i] = vertex(
          Eigen::Vector3d((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z()));
    }
    quad(v[0], v[2], v[3], v[1]);  // z = lo
    quad(v[4], v[5], v[7], v[6]);  // z = hi
    quad(v[0], v[1], v[5], v[4]);  // y = lo
    quad(v[2], v[6], v[7], v[3]);  // y = hi
    quad(v[0], v[4], v[6], v[2]);  // x = lo
    quad(v[1], v[3], v[7], v[5]);  // x = hi
  }

  void freeSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    ModelEdge e;
    e.vertex[0] = vertex(a);
    e.vertex[1] = vertex(b);
    e.p_model[0] = a;
    e.p_model[1] = b;
    edges.push_back(e);
  }

  // Line model of the faces: outline edges and edges between non-coplanar faces.
  void deriveEdges(const Eigen::Vector3d& up) {
    struct Use {
      std::uint32_t face, a, b;
    };
    std::vector<Use> uses;
    for (std::uint32_t f = 0; f < faces.size(); ++f) {
      const FaceLoop& l = loops[faces[f].first_loop];
      for (std::uint32_t k = 0; k < l.count; ++k) {
        uses.push_back({f, loop_indices[l.first + k], loop_indices[l.first + (k + 1) % l.count]});
      }
    }
    std::vector<bool> done(uses.size(), false);
    for (std::size_t i = 0; i < uses.size(); ++i) {
      if (done[i]) continue;
      ModelEdge e;
      e.vertex[0] = uses[i].a;
      e.vertex[1] = uses[i].b;
      e.p_model[0] = vertices[uses[i].a];
      e.p_model[1] = vertices[uses[i].b];
      int slot = 0;
      for (std::size_t j = i; j < uses.size() && slot < 2; ++j) {
        const bool same = (uses[j].a == uses[i].a && uses[j].b == uses[i].b) ||
                          (uses[j].a == uses[i].b && uses[j].b == uses[i].a);
        if (!same) continue;
        done[j] = true;
        const Face& f = faces[uses[j].face];
        e.face[slot] = uses[j].face;
        e.normal[slot] = f.normal;
        e.inward[slot] = f.normal.cross(vertices[uses[j].b] - vertices[uses[j].a]).normalized();
        ++slot;
      }
      if (slot == 2 && std::abs(e.normal[0].dot(e.normal[1])) > 0.9999) continue;  // coplanar
      edges.push_back(e);
    }
    LineClassConfig config;
    for (ModelEdge& e : edges) classifyEdge(&e, up, config);
  }
};

// The 640x480 camera of the visible-line tests (f = 500 px, principal point at the centre).
inline Camera vgaCamera() {
  Intrinsics k;
  k.fx = k.fy = 500;
  k.cx = 320;
  k.cy = 240;
  k.width = 640;
  k.height = 480;
  return Camera(k);
}

// A VisibleLines on vgaCamera() with its own arena memory and output.
template <std::size_t kCapacity>
struct LinesFixture {
  std::vector<unsigned char> memory;
  Arena arena;
  VisibleLines lines;
  FixedVector<VisibleSegment, kCapacity> out;

  LinesFixture(VisibleLinesConfig config, const Eigen::Vector3d& up) {
    config.up_model = up;
    memory.resize(VisibleLines::arenaBytes(vgaCamera().intrinsics(), config));
    arena = Arena(memory.data(), memory.size());
    REQUIRE(lines.init(vgaCamera(), config, &arena) == Status::kOk);
  }
};

}  // namespace mapfix::test
