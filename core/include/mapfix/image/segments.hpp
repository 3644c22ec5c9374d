#pragma once
// Straight segments from a Canny edge map: 8-connected chains are traced (iteratively), split
// into straight pieces (Douglas-Peucker on an explicit range stack), close collinear pieces are
// merged by proximity and parallelism and every result passes the Smith et al. (2006) length,
// midpoint, quarter-point and Bresenham-walk checks (edge_line_check.hpp). Each segment is a
// least-squares line through its sub-pixel edge points with its end points and the standard
// deviation of the normal distances (the weight the resections give it).
//
// Arithmetic: tracing, splitting and the moment sums are integer (coordinates in Q8, 1/256 px,
// sums in int64), so they are bit-identical on every target. The per-segment fit uses double with
// + - * / and sqrt only (IEEE-exact; no libm transcendental on the result path).
#include <Eigen/Core>
#include <cstdint>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/base/image_view.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/image/edge_detector.hpp"
#include "mapfix/image/edge_line_check.hpp"

namespace mapfix {

struct SegmentConfig {
  int min_piece_pixels = 8;          // straight chain pieces shorter than this are dropped
  double split_tolerance_px = 1.25;  // max distance of a chain pixel from its piece's chord
  double merge_angle_sin = 0.105;    // sin(6 deg): pieces merged only when this parallel (short pieces are noisy)
  double merge_offset_px = 1.5;      // ... their end points this close to the other's line
  double merge_gap_px = 10.0;        // ... and this close along it
  double max_sigma_px = 1.0;         // merged groups straighter than this
  LineCheckConfig check{15.0, 0.8, 8, 2};  // the final Smith check; min_length_px = shortest output
  int max_pieces = 8192;
  int max_segments = 2048;
};

// Integer moments of a point set, coordinates in Q8 (1/256 px).
struct LineMoments {
  std::int64_t n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  void add(std::int64_t x_q8, std::int64_t y_q8) {
    ++n;
    sx += x_q8;
    sy += y_q8;
    sxx += x_q8 * x_q8;
    sxy += x_q8 * y_q8;
    syy += y_q8 * y_q8;
  }
  void add(const LineMoments& o) {
    n += o.n;
    sx += o.sx;
    sy += o.sy;
    sxx += o.sxx;
    sxy += o.sxy;
    syy += o.syy;
  }
};

// A total-least-squares line: centroid, unit direction, and the RMS normal distance.
struct LineFit {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();
  double sigma_px = 0.0;
  bool valid = false;
  double along(const Eigen::Vector2d& p) const { return direction.dot(p - centroid); }
  double normalDistance(const Eigen::Vector2d& p) const;
  Eigen::Vector2d project(const Eigen::Vector2d& p) const { return centroid + along(p) * direction; }
};
LineFit fitLine(const LineMoments& m);

struct LineSegment {
  Eigen::Vector2d p0 = Eigen::Vector2d::Zero();  // end points on the fitted line (pixels)
  Eigen::Vector2d p1 = Eigen::Vector2d::Zero();
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();  // unit, from p0 to p1
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();    // of the supporting edge points
  double sigma_px = 0.0;  // standard deviation of their normal distances to the line
  int support = 0;        // edge points in the fit
  double length() const { return (p1 - p0).norm(); }
};

class SegmentExtractor {
 public:
  static std::size_t requiredBytes(const SegmentConfig& config, int width, int height);
  Status init(const SegmentConfig& config, int width, int height, Arena& arena);
  // Segments of the edges the detector found last; `detector` keeps its edge map (the tracer only
  // sets kVisited bits) and lends its scratch stack. kCapacityExceeded when a capacity cut the
  // result short (what was found is still in `out`).
  Status extract(const EdgeDetector& detector, IVector<LineSegment>& out);
  std::size_t pieceCount() const { return pieces_.size(); }

 private:
  struct Piece {
    LineMoments m;
    LineFit fit;  // of m, kept current: merging tests refit only the union
    Eigen::Vector2d end[2];  // sub-pixel first and last chain points (extremes once merged)
    std::int32_t parent;
  };
  Status traceAll(const EdgeDetector& detector);
  std::size_t traceChain(ImageView<std::uint8_t> edges, int x, int y, Span<std::uint32_t> chain) const;
  Status splitChain(const EdgeDetector& detector, Span<const std::uint32_t> chain);
  Status addPiece(const EdgeDetector& detector, Span<const std::uint32_t> chain, std::size_t i0, std::size_t i1);
  void mergePieces();
  bool tryMerge(std::int32_t a, std::int32_t b);
  std::int32_t root(std::int32_t i);
  Status emitSegments(const EdgeDetector& detector, IVector<LineSegment>& out);

  SegmentConfig config_;
  int width_ = 0, height_ = 0;
  int grid_w_ = 0, grid_h_ = 0;
  double cell_px_ = 1.0;
  ExternalVector<Piece> pieces_;
  Span<std::uint32_t> cell_start_;  // endpoint grid (counting sort): cells + 1 offsets, then each cell's end
  Span<std::uint32_t> cell_next_;   // per cell: its first item whose piece the merge loop has not passed yet
  Span<std::uint32_t> cell_items_;  // piece index * 2 + end
  Span<std::uint32_t> end_cell_;    // per piece end: its grid cell when the grid was built
  Span<std::uint64_t> failed_;      // per piece j: (i + 1) << 32 | merges, the last failed tryMerge(i, j)
  std::int64_t split_tol_q8sq_ = 0;  // split tolerance^2 in Q16 (px^2 * 65536)
};

}  // namespace mapfix
