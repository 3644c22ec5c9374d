#pragma once
// Which model lines a camera at a pose sees, where, and where they are in 3D: the question the
// tracker and the absolute localizer ask of the model many times a second.
//
// Per edge: clip against the near plane in 3D (nothing behind the camera is ever projected; seed
// 5.6.2 shows ViSP projecting such geometry inverted), clip to the image's viewing frustum, sample
// the projected segment once per depth-buffer pixel against a depth buffer of the faces, and
// emit each visible run. Output end points are projected with the lens distortion; their 3D
// points are the exact points of the model edge (never back-projected). All memory comes from
// an arena at init(); compute() never allocates.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/model/depth_buffer.hpp"
#include "mapfix/model/scene.hpp"

namespace mapfix {

struct VisibleLinesConfig {
  double depth_scale = 0.5;    // depth-buffer resolution as a fraction of the image's (0, 1]
  double near_m = 0.01;        // near clipping plane
  double min_length_px = 3.0;  // shorter visible pieces are dropped
  // A sample is hidden only when the buffer is nearer than the edge by more than this fraction
  // of 1/z; faces adjacent to the edge never hide it (see testSample in the source).
  double depth_tolerance = 0.005;
  // Open models (ViSP's .cao often omit the faces nobody sees): an edge whose faces all turn
  // their back to the camera is hidden, as ViSP's tracker does. Free segments are unaffected.
  bool require_front_face = true;
  // Closed models (every face's outward normal known): faces that turn their back to the camera
  // are left out of the depth buffer. In a closed surface a back face is always behind a front
  // face, so nothing changes but the time (half the triangles of a building are back faces).
  // Leave it off for open models: a back face seen from behind there may hide what is behind it.
  bool cull_back_faces = false;
  // Vertices transformed and projected once per compute() instead of once per triangle (a mesh
  // vertex is shared by about six triangles): arena room for this many (24 bytes each: 3 MiB for
  // the default, enough for a 100k-triangle model); scenes with more vertices take the
  // per-triangle path, whose output is the same to the bit. 0: no cache.
  std::size_t max_cached_vertices = std::size_t(1) << 17;
  // The model's up axis: orients Top/Bottom of horizontal lines in the image.
  Eigen::Vector3d up_model = Eigen::Vector3d::UnitZ();
};

struct VisibleSegment {
  Eigen::Vector2d uv[2];       // distorted pixel coordinates
  Eigen::Vector3d p_model[2];  // the model-edge points uv[] are the images of
  std::uint32_t edge = 0;      // index into SceneView::edges
  EdgeDirection direction = EdgeDirection::kOblique;
  LineSide side = LineSide::kNone;  // as the image shows it: which side of the line its face is on
};

class VisibleLines {
 public:
  // Arena bytes init() takes for this camera and configuration.
  static std::size_t arenaBytes(const Intrinsics& intrinsics, const VisibleLinesConfig& config);

  [[nodiscard]] Status init(const Camera& camera, const VisibleLinesConfig& config, Arena* arena);

  // Clears `out` and fills it; kCapacityExceeded when it filled up (what fits is kept).
  [[nodiscard]] Status compute(const SceneView& scene, const Pose& camera_T_model,
                               IVector<VisibleSegment>* out);

  // The depth buffer of the last compute(), for drawing and tests.
  const DepthBuffer& depthBuffer() const { return depth_; }
  const BufferProjection& bufferProjection() const { return buffer_projection_; }

 private:
  struct ClipPlane {
    Eigen::Vector3d n;
    double d;  // inside: n . p + d >= 0
  };
  struct EdgeInCamera {
    const ModelEdge* edge;
    std::uint32_t id;
    Eigen::Vector3d a, b;  // end points in the camera frame
    double t0, t1;         // the part inside the frustum
  };

  // The projected vertex when it is in front of the near plane; screen.w < 0 marks one that is not
  // (a triangle using it is transformed again on the clipping path, with the same arithmetic).
  using CachedVertex = DepthBuffer::ScreenVertex;

  void renderFaces(const SceneView& scene, const Pose& camera_T_model);
  void renderCached(const SceneView& scene, const Pose& camera_T_model);
  bool frontFace(const SceneView& scene, const Triangle& t, const Eigen::Vector3d& centre_model) const;
  bool outsideFrustum(const Eigen::Vector3d p[3]) const;
  bool clipToFrustum(EdgeInCamera* e) const;
  bool facesAllowEdge(const ModelEdge& edge, const Pose& camera_T_model, const Eigen::Vector3d& a) const;
  bool testSample(const Eigen::Vector2d& s, double w, const ModelEdge& edge) const;
  Status traceEdge(const EdgeInCamera& e, LineSide side, IVector<VisibleSegment>* out) const;
  Status emitPiece(const EdgeInCamera& e, double ta, double tb, LineSide side,
                   IVector<VisibleSegment>* out) const;
  LineSide imageSide(const EdgeInCamera& e, const Pose& camera_T_model) const;

  Camera camera_;
  VisibleLinesConfig config_;
  DepthBuffer depth_;
  BufferProjection buffer_projection_;
  ClipPlane planes_[5];
  Span<CachedVertex> vertex_cache_;
  bool initialized_ = false;
};

}  // namespace mapfix
