#pragma once
// TIN (triangulated irregular network) to planar polygons, seed section 5.1.4: region growing
// over triangles that share an edge and have parallel normals, then each group's outline from
// the edges used by only one of its triangles, ordered into closed loops (holes included).
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace mapfix::io {

struct TinOptions {
  // Triangles join a group when their normal is within this angle of the group's first
  // triangle (not of the neighbour: comparing neighbours would let a gently curved surface
  // grow into one "plane"). Anti-parallel normals count as parallel (inconsistent winding).
  double angle_tolerance_rad = 0.0174532925;  // 1 degree
};

struct TinPolygon {
  // Closed loops of vertex indices: the outline first (counter-clockwise about `normal`), then
  // holes (clockwise). Collinear vertices along the outline are removed.
  std::vector<std::vector<std::uint32_t>> loops;
  std::vector<std::uint32_t> triangles;  // indices into the input triangle list
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

struct TinResult {
  std::vector<TinPolygon> polygons;
  std::size_t degenerate_triangles = 0;  // zero-area triangles, in no polygon
};

// Vertices at identical positions are treated as one (TIN exports often repeat them).
TinResult tinToPolygons(const std::vector<Eigen::Vector3d>& vertices,
                        const std::vector<std::array<std::uint32_t, 3>>& triangles,
                        const TinOptions& options);

}  // namespace mapfix::io
