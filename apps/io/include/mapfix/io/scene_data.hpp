#pragma once
// The owning side of the scene model: std::vectors that loaders fill and core sees as a SceneView
// of spans (mapfix/model/scene.hpp). SceneBuilder turns faces, free segments and TIN groups into
// the flat arrays, triangulates the faces for the depth buffer and derives the line model.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mapfix/model/line_model.hpp"
#include "mapfix/model/scene.hpp"

namespace mapfix::io {

// Where something in a model file is: every load error and every unsupported primitive says it.
struct SourceRef {
  std::string file;
  int line = 0;
};

struct LoadError {
  SourceRef where;
  std::string message;
  std::string toString() const;  // "file:line: message"
};

// Well-formed primitives the scene cannot represent (ViSP cylinders and circles, OBJ curves):
// kept in a list the caller must look at, never silently dropped.
struct UnsupportedPrimitive {
  std::string kind;
  std::string name;
  SourceRef where;
};

struct SceneData {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::uint32_t> loop_indices;
  std::vector<FaceLoop> loops;
  std::vector<Face> faces;
  std::vector<Triangle> triangles;
  std::vector<ModelEdge> edges;
  std::vector<std::string> face_names;  // one per face, may be empty
  std::vector<SourceRef> face_sources;  // one per face
  std::vector<UnsupportedPrimitive> unsupported;

  SceneView view() const;
};

struct SceneOptions {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // the model's up axis (upVector(UpAxis))
  LineClassConfig classes;
  // Faces meeting at an edge within this angle are one plane: the edge between them is dropped.
  double coplanar_tolerance_rad = 0.0174532925;  // 1 degree
};

class SceneBuilder {
 public:
  std::uint32_t addVertex(const Eigen::Vector3d& p_model);
  std::uint32_t vertexCount() const { return std::uint32_t(data_.vertices.size()); }
  const Eigen::Vector3d& vertex(std::uint32_t i) const { return data_.vertices[i]; }

  // A planar polygon (one loop, no holes), counter-clockwise seen from outside; triangulated by
  // ear clipping. False with an error on fewer than 3 distinct vertices or zero area.
  bool addPolygon(const std::vector<std::uint32_t>& loop, const std::string& name, const SourceRef& where,
                  LoadError* error);
  // A face whose triangulation is known (a TIN group): outline first, then holes.
  bool addFaceWithTriangles(const std::vector<std::vector<std::uint32_t>>& loops,
                            const std::vector<std::uint32_t>& triangle_vertices,
                            const Eigen::Vector3d& normal, const std::string& name, const SourceRef& where,
                            LoadError* error);
  // A free line that belongs to no face (ViSP segments, OBJ `l`).
  void addSegment(std::uint32_t a, std::uint32_t b);
  void addUnsupported(const UnsupportedPrimitive& u) { data_.unsupported.push_back(u); }

  // Derives the line model and hands the scene over; the builder is empty afterwards.
  SceneData finish(const SceneOptions& options);

 private:
  std::uint32_t beginFace(const std::vector<std::vector<std::uint32_t>>& loops, const Eigen::Vector3d& normal,
                          const std::string& name, const SourceRef& where);
  SceneData data_;
  std::vector<std::uint32_t> segments_;  // pairs of vertex indices
};

// Area vector of a closed loop (Newell): its direction is the normal of a counter-clockwise
// loop, its length twice the area.
Eigen::Vector3d loopAreaVector(const std::vector<Eigen::Vector3d>& vertices,
                               const std::vector<std::uint32_t>& loop);

// Ear-clipping triangulation of a simple planar polygon; appends vertex-index triples.
void triangulatePolygon(const std::vector<Eigen::Vector3d>& vertices, const std::vector<std::uint32_t>& loop,
                        const Eigen::Vector3d& normal, std::vector<std::uint32_t>* triangles);

}  // namespace mapfix::io

namespace mapfix::io {
// The line model of a scene's faces plus free segments (pairs of vertex indices): edges between
// non-coplanar faces and outline edges, classified against options.up. Vertices at the same
// position are one vertex here, so files that repeat vertices per face still share edges.
void buildLineModel(const std::vector<std::uint32_t>& segment_pairs, const SceneOptions& options,
                    SceneData* scene);

// Canonical index per vertex: the first vertex with exactly the same coordinates.
std::vector<std::uint32_t> weldVertices(const std::vector<Eigen::Vector3d>& vertices);
}  // namespace mapfix::io
