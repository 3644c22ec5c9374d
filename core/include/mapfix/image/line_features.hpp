#pragma once
// The whole per-frame image stage: Canny edges -> straight segments -> classified corners ->
// Vertical and Horizontal Line Features (seed sections 6.3 and 7.3.1).
//
// A Left (Right) Vertical Line Feature is a continuous line of edge pixels joining a Top Left (Top
// Right) corner to a Bottom Left (Bottom Right) corner, its slope within a tolerance of the local
// vertical, the top corner above the bottom one. A Top (Bottom) Horizontal Line Feature joins a Top
// (Bottom) Left corner to a Top (Bottom) Right corner along a line within the tolerance of the local
// horizontal, left corner on the left. As in the seed every pair is tested, cheapest test first:
// order, slope, length, then the Smith et al. midpoint, quarter-point and Bresenham-walk checks.
//
// Usage: size an Arena with requiredBytes(), init() once, then extract() per frame; nothing is
// allocated after init(). All results stay valid until the next extract().
#include <Eigen/Core>
#include <cstdint>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/base/image_view.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/image/corners.hpp"
#include "mapfix/image/edge_detector.hpp"
#include "mapfix/image/edge_line_check.hpp"
#include "mapfix/image/segments.hpp"

namespace mapfix {

enum class LineFeatureKind : std::uint8_t {
  kLeftVertical = 0,     // Top Left -> Bottom Left corner
  kRightVertical = 1,    // Top Right -> Bottom Right
  kTopHorizontal = 2,    // Top Left -> Top Right
  kBottomHorizontal = 3  // Bottom Left -> Bottom Right
};
const char* lineFeatureKindName(LineFeatureKind kind);
inline bool isVertical(LineFeatureKind k) { return k == LineFeatureKind::kLeftVertical || k == LineFeatureKind::kRightVertical; }

struct LineFeature {
  LineFeatureKind kind = LineFeatureKind::kLeftVertical;
  Eigen::Vector2d p0 = Eigen::Vector2d::Zero();  // top (vertical) or left (horizontal) end
  Eigen::Vector2d p1 = Eigen::Vector2d::Zero();  // bottom or right end
  Eigen::Vector2d direction = Eigen::Vector2d::UnitY();  // unit, p0 -> p1, of the fitted line
  double sigma_px = 0.0;     // normal-distance standard deviation of the edge points along it
  std::int32_t corner[2] = {-1, -1};  // indices into corners(): p0's and p1's
  int support = 0;           // edge points in the fit
  double length() const { return (p1 - p0).norm(); }
};

struct FeatureConfig {
  double max_slope_tan = 0.1763;  // tan(10 deg): allowed deviation from the local vertical/horizontal
  LineCheckConfig check{20.0, 0.85, 6, 3};  // min_length_px is the shortest feature
  int max_features = 1024;
};

struct LineFeatureConfig {
  CannyConfig canny;
  SegmentConfig segments;
  CornerConfig corners;
  FeatureConfig features;
};

class LineFeatureExtractor {
 public:
  static std::size_t requiredBytes(const LineFeatureConfig& config, int width, int height);
  Status init(const LineFeatureConfig& config, int width, int height, Arena& arena);
  // One frame. kCapacityExceeded when a configured capacity cut the results short (they are still
  // valid, just incomplete); kInvalidArgument for a frame of another size.
  Status extract(ConstImageU8 image, const VerticalReference& vertical = VerticalReference());

  const EdgeDetector& edges() const { return edges_; }
  Span<const LineSegment> segments() const { return segments_.span(); }
  Span<const Corner> corners() const { return corners_.span(); }
  Span<const LineFeature> features() const { return features_.span(); }
  const LineFeatureConfig& config() const { return config_; }

 private:
  Status pairCorners(const VerticalReference& vertical);
  bool testPair(std::int32_t first, std::int32_t second, LineFeatureKind kind, const VerticalReference& vertical,
                LineFeature* out) const;

  LineFeatureConfig config_;
  EdgeDetector edges_;
  SegmentExtractor segmenter_;
  CornerDetector corner_detector_;
  ExternalVector<LineSegment> segments_;
  ExternalVector<Corner> corners_;
  ExternalVector<LineFeature> features_;
  Span<std::int32_t> by_type_;  // corner indices grouped by type, ascending within a type
  std::size_t type_begin_[5] = {0, 0, 0, 0, 0};  // type t's indices: by_type_[type_begin_[t] .. type_begin_[t + 1])
};

// Least-squares line through the edge pixels a Bresenham walk from a to b meets (the nearest edge
// pixel within one pixel across the walk, at its sub-pixel position), skipping end_margin steps at
// each end.
LineMoments edgeMomentsAlong(const EdgeDetector& detector, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                             int end_margin);

}  // namespace mapfix
