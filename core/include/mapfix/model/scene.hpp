#pragma once
// The immutable scene model that core works on: flat arrays owned by the loader (apps/io, see
// mapfix/io/scene_data.hpp) and seen here only through spans, so nothing in core allocates it.
//
//   vertices      model frame, metres
//   faces         planar polygons: a run of loops (the first is the outline, the rest are holes),
//                 each loop a run of vertex indices, counter-clockwise seen from the normal's side
//   triangles     the faces triangulated (MeshView, mesh.hpp), each tagged with its face
//   edges         the line model (line_model.hpp): the edges an image can show
#include <cstdint>

#include <Eigen/Core>

#include "mapfix/base/span.hpp"
#include "mapfix/model/mesh.hpp"

namespace mapfix {

constexpr std::uint32_t kNoFace = 0xFFFFFFFFu;

struct FaceLoop {
  std::uint32_t first = 0;  // into SceneView::loop_indices
  std::uint32_t count = 0;
};

struct Face {
  std::uint32_t first_loop = 0;  // into SceneView::loops; the first loop is the outline
  std::uint32_t loop_count = 0;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit; outward when the file orders loops so
  double offset = 0;                                 // plane: normal . p = offset
};

// Direction of an edge with respect to the model's up axis.
enum class EdgeDirection : std::uint8_t { kHorizontal, kVertical, kOblique };

// Which side of the line its face lies on, seen from outside the face (seed 6.3, 7.2.1.2): a Left
// Vertical Line Feature has its face to its right (the left border of a facade), a Top Horizontal
// Line has its face below it. kMixed: faces on both sides (a corner between two visible faces).
enum class LineSide : std::uint8_t { kNone, kLeft, kRight, kTop, kBottom, kMixed };

enum class ModelCorner : std::uint8_t { kNone, kTopLeft, kTopRight, kBottomLeft, kBottomRight };

struct ModelEdge {
  // End points in the model frame; for vertical edges p_model[0] is the top one.
  Eigen::Vector3d p_model[2];
  std::uint32_t vertex[2] = {0, 0};
  // Up to two adjacent faces (kNoFace when absent: outline edges have one, free segments none).
  std::uint32_t face[2] = {kNoFace, kNoFace};
  Eigen::Vector3d normal[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  // Unit direction from the edge into each adjacent face, in the face's plane: which side of the
  // line the face is on, for any viewpoint.
  Eigen::Vector3d inward[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  EdgeDirection direction = EdgeDirection::kOblique;
  LineSide side = LineSide::kNone;  // seen from outside the faces
  ModelCorner corner[2] = {ModelCorner::kNone, ModelCorner::kNone};

  std::uint32_t faceCount() const { return (face[0] != kNoFace ? 1u : 0u) + (face[1] != kNoFace ? 1u : 0u); }
  bool touchesFace(std::uint32_t f) const { return f != kNoFace && (face[0] == f || face[1] == f); }
};

struct SceneView {
  Span<const Eigen::Vector3d> vertices;
  Span<const std::uint32_t> loop_indices;
  Span<const FaceLoop> loops;
  Span<const Face> faces;
  Span<const Triangle> triangles;
  Span<const ModelEdge> edges;

  MeshView mesh() const { return MeshView{vertices, triangles}; }
};

}  // namespace mapfix
