#pragma once
// Corners classified Top Left / Bottom Left / Top Right / Bottom Right (seed section 6.3).
//
// The seed cross-correlates corner templates with the Canny edge image: a Top Left template is an
// edge arm running right and an arm running down from one pixel. The equivalent test here works on
// the arms the segment stage already measured: where a segment ends on (or within a few pixels of)
// another segment at an angle, the two arms leaving the intersection form a corner, and the
// direction of their bisector in the local vertical frame gives its type (Top Left = the arms open
// towards down-right). The corner sits at the sub-pixel intersection of the two fitted lines, which
// also restores the end points the blur and NMS rounded off.
//
// "Vertical" is the image column axis by default (a gimbal-stabilized camera, as in the seed); given
// the gravity direction in the camera frame, the local vertical at a pixel is the direction towards
// the vertical vanishing point (the image of gravity), so a rolled or pitched camera still works.
#include <Eigen/Core>
#include <cstdint>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/image/segments.hpp"

namespace mapfix {

// Where "down" points at each pixel.
class VerticalReference {
 public:
  VerticalReference() = default;  // image column axis (+y)
  // gravity_camera: the gravity direction (pointing down) in the camera frame, x right, y down,
  // z forward; need not be unit. Lens distortion is ignored (the local vertical is a tolerance test).
  static VerticalReference fromGravity(const Eigen::Vector3d& gravity_camera, const Intrinsics& intrinsics);
  // Unit image direction of a downward world line through pixel p.
  Eigen::Vector2d down(const Eigen::Vector2d& p) const;
  // Unit direction 90 deg counter-clockwise from down on screen (y down): "right" for an upright view.
  Eigen::Vector2d right(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d d = down(p);
    return Eigen::Vector2d(d.y(), -d.x());
  }
  bool usesGravity() const { return uses_gravity_; }

 private:
  bool uses_gravity_ = false;
  double ax_ = 0, bx_ = 0, ay_ = 0, by_ = 0;  // down(p) ~ (ax - p.x * bx, ay - p.y * by)
};

enum class CornerType : std::uint8_t { kTopLeft = 0, kBottomLeft = 1, kTopRight = 2, kBottomRight = 3 };
const char* cornerTypeName(CornerType type);

struct Corner {
  Eigen::Vector2d point = Eigen::Vector2d::Zero();  // intersection of the two arms' lines (pixels)
  Eigen::Vector2d arm[2] = {Eigen::Vector2d::UnitX(), Eigen::Vector2d::UnitY()};  // unit, leaving the corner
  std::int32_t segment[2] = {-1, -1};  // indices of the arms' segments
  std::int8_t end[2] = {-1, -1};       // which end of that segment is at the corner; -1: it passes by
  CornerType type = CornerType::kTopLeft;
};

struct CornerConfig {
  double max_distance_px = 2.0;    // a segment may overshoot the other's line by this much
  double max_extension_px = 8.0;   // ... or stop this short of it (blur and NMS round corners off)
  double min_arm_px = 6.0;         // an arm shorter than this past the corner does not count
  double min_angle_sin = 0.5;      // arms between 30 and 150 degrees apart
  double grid_cell_px = 16.0;      // spatial hash of segments for the junction search
  int max_corners = 2048;
  int max_grid_items = 32768;      // segment cells registered (about length / cell + 2 each)
};

class CornerDetector {
 public:
  static std::size_t requiredBytes(const CornerConfig& config, int max_segments, int width, int height);
  Status init(const CornerConfig& config, int max_segments, int width, int height, Arena& arena);
  // Finds and classifies corners and moves the end points of the segments that meet at one onto it.
  Status detect(IVector<LineSegment>& segments, const VerticalReference& vertical, IVector<Corner>& out);

 private:
  Status buildGrid(Span<const LineSegment> segments);
  Status junctionsAt(Span<const LineSegment> segments, std::int32_t a, int end, const VerticalReference& vertical,
                     IVector<Corner>& out);
  Status addCorner(Span<const LineSegment> segments, std::int32_t a, std::int32_t b, const Eigen::Vector2d& x,
                   const Eigen::Vector2d& arm_b, const VerticalReference& vertical, IVector<Corner>& out);

  CornerConfig config_;
  int grid_w_ = 0, grid_h_ = 0;
  Span<std::uint32_t> cell_start_;
  Span<std::uint32_t> cell_items_;
  Span<std::uint32_t> stamp_;  // per segment: last query that saw it (dedupes the 3x3 cell search)
  Span<std::uint32_t> walk_cells_;  // buildGrid's scratch: every segment's cells in segment order
  Span<std::uint32_t> walk_end_;    // ... and per segment the end of its run there
  std::uint32_t query_ = 0;
  int max_segments_ = 0;
};

}  // namespace mapfix
