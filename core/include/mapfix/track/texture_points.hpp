#pragma once
// Texture points on the model faces (beyond the seed, as ViSP's edge+KLT tracker): corners
// selected inside the projected visible faces, away from their borders, lifted to 3D on their
// face (the pixel's ray meets the face plane at the pose they were selected at), followed from
// frame to frame by pyramidal Lucas-Kanade (image/klt.hpp), and handed to the refinement as
// point-to-point observations that join the line points (resection/p2l.hpp, fixed_points).
//
// Edges alone under-constrain a small object: on mbt/cube the rotation about the 8.4 cm cube is
// 15-20 mm uncertain from its 9 lines, and from frame ~130 its top edges have no Canny pixels.
// The face texture constrains both.
//
// Memory is carved at init() from the configuration (point count, image size); nothing in
// track(), prune() or select() allocates.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/base/image_view.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/image/klt.hpp"
#include "mapfix/model/scene.hpp"
#include "mapfix/model/visible_lines.hpp"
#include "mapfix/resection/p2p.hpp"

namespace mapfix {

struct TexturePointsConfig {
  bool enabled = true;  // the tracker follows points only where the lines are weak (klt.max_lines)
  int max_points = 120;             // capacity, and the count a selection tops up to
  int min_points = 60;              // select again when fewer survive
  double min_distance_px = 8.0;     // selection grid cell: at most one new point per cell
  double edge_margin_px = 6.0;      // points keep this far from the projected face borders
  double quality = 0.02;            // corner score at least this share of the selection's best
  double min_score = 30.0;          // and at least this (Shi-Tomasi, grey^2 per pixel)
  double max_face_angle_rad = 1.2217304763960306;  // 70 deg: faces seen more obliquely get none
  double sigma_px = 1.0;            // image sigma of a tracked point in the resections
  double max_residual_px = 3.0;     // at an accepted pose, points farther from their projection go
  KltConfig klt;
};

struct TexturePoint {
  Eigen::Vector3d p_model = Eigen::Vector3d::Zero();
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // in the latest frame
  std::uint32_t face = kNoFace;
};

class TexturePoints {
 public:
  static std::size_t arenaBytes(const TexturePointsConfig& config, const Intrinsics& intrinsics,
                                const VisibleLinesConfig& visible);
  [[nodiscard]] Status init(const TexturePointsConfig& config, const Camera& camera,
                            const VisibleLinesConfig& visible, Arena& arena);
  void reset();  // forgets every point (a new start, or the track was lost)
  // Adds the frame to the pyramids without following points (track() does both): for a
  // selection on a frame that track() was not called for.
  void setFrame(ConstImageU8 image) { klt_.setFrame(image); }

  // Adds the frame to the pyramids and follows the points into it. With use_prediction the guess
  // is each point's projection at `predicted`, else its last position. A point is dropped when
  // the KLT fails, or when at the prediction its face turns away or is hidden (`visible`'s depth
  // buffer must be rendered at `predicted`).
  void track(ConstImageU8 image, const Pose& predicted, bool use_prediction, const VisibleLines& visible,
             const SceneView& scene);
  // The live points as observations for the resections (same order as points()).
  Span<const PointObservation> observations() const { return observations_.span(); }
  Span<const TexturePoint> points() const { return points_.span(); }

  // At an accepted pose: drops the points farther than max_residual_px from their projection;
  // returns how many were dropped.
  int prune(const Pose& accepted);
  bool needsSelection() const;
  // New points in the latest frame at `pose` (the depth buffer of `visible` rendered there), in
  // grid cells no live point occupies; returns how many were added.
  int select(const Pose& pose, const VisibleLines& visible, const SceneView& scene);

 private:
  struct Cell {
    float score;
    std::int16_t x, y;
  };
  bool interior(const DepthBuffer& depth, int bx, int by);
  bool lift(const Pose& pose, const SceneView& scene, const Eigen::Vector2d& uv, std::uint32_t face,
            Eigen::Vector3d* p_model) const;
  void scoreCells(const DepthBuffer& depth, const BufferProjection& projection);
  void rebuildObservations();

  TexturePointsConfig config_;
  Camera camera_;
  KltTracker klt_;
  ExternalVector<TexturePoint> points_;
  ExternalVector<PointObservation> observations_;
  Span<Cell> cells_;
  Span<std::uint32_t> order_;      // cell indices, best first
  Span<std::uint8_t> interior_;    // per depth-buffer pixel: 0 unknown, 1 interior, 2 not
  int cells_x_ = 0, cells_y_ = 0;
  int selected_count_ = 0;  // live points right after the last selection
  bool initialized_ = false;
};

}  // namespace mapfix
