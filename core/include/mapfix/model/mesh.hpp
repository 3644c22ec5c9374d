#pragma once
// The shared triangle view of a scene: vertices in the model frame (metres) and triangles that
// index them. Loaders (apps/io) produce it, the depth buffer of the visible-line test and the
// simulator's rasterizer consume it; core never allocates it. The line model (model/line_model.hpp)
// and polygons sit beside it and refer to the same vertex indices.
#include <cstdint>

#include <Eigen/Core>

#include "mapfix/base/span.hpp"

namespace mapfix {

struct Triangle {
  std::uint32_t v[3];      // vertex indices, counter-clockwise seen from outside where known
  std::uint32_t face = 0;  // the planar polygon (face) the triangle came from
};

struct MeshView {
  Span<const Eigen::Vector3d> vertices;
  Span<const Triangle> triangles;
};

}  // namespace mapfix
