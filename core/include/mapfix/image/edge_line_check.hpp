#pragma once
// Does a straight line between two image points run along edge pixels? The tests of Smith, Reid
// and Davison (2006, "Real-time monocular SLAM with straight lines"), cheapest first: length,
// midpoint, the two quarter points, then a full Bresenham walk. A sample "hits" when an edge pixel
// lies on it or one pixel to either side across the walk's major axis, which absorbs the +-1 px
// staircase of a Canny edge.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "mapfix/base/image_view.hpp"
#include "mapfix/image/edge_detector.hpp"

namespace mapfix {

struct LineCheckConfig {
  double min_length_px = 10.0;  // shorter lines are rejected without touching the image
  double min_support = 0.85;    // fraction of walk samples that must hit
  int max_gap_px = 6;           // longest run of missing samples
  int end_margin_px = 2;        // samples skipped at each end (corners round Canny edges off)
};

struct LineSupport {
  int samples = 0;  // Bresenham steps walked (without the end margins)
  int hits = 0;
  int max_gap = 0;  // longest run of misses
  double fraction() const { return samples > 0 ? double(hits) / samples : 0.0; }
};

// `edges` must be an EdgeDetector::edgeMap() (readable one pixel outside its bounds); points are
// clamped into the image. Returns true when every test passes; `support` (optional) is filled by
// the walk when it ran.
bool checkEdgeLine(ImageView<const std::uint8_t> edges, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                   const LineCheckConfig& config, LineSupport* support = nullptr);
// The tests before the walk (length, midpoint, quarter points), and the verdict on a walk's support:
// checkEdgeLine is both around walkEdgeLine from the rounded end points.
bool checkEdgeLinePoints(ImageView<const std::uint8_t> edges, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                         const LineCheckConfig& config);
inline bool supportPasses(const LineSupport& s, const LineCheckConfig& config) {
  return s.samples > 0 && s.fraction() >= config.min_support && s.max_gap <= config.max_gap_px;
}

// A final Canny edge pixel's code.
inline bool isEdgeCode(std::uint8_t code) { return (code & edge_code::kMask) == edge_code::kEdge; }

// Nearest pixel index to a coordinate, clamped into [0, size): rounds half up, independent of the
// FPU rounding mode.
int roundToPixel(double v, int size);

// Calls f(x, y, i, steps) for the 8-connected Bresenham line from (x0, y0) to (x1, y1), i = 0..steps,
// steps = max(|dx|, |dy|).
template <typename F>
void forEachBresenhamPixel(int x0, int y0, int x1, int y1, F&& f) {
  const int dx = x1 > x0 ? x1 - x0 : x0 - x1, dy = -(y1 > y0 ? y1 - y0 : y0 - y1);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  const int steps = dx >= -dy ? dx : -dy;
  int err = dx + dy, x = x0, y = y0;
  for (int i = 0; i <= steps; ++i) {
    f(x, y, i, steps);
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
    }
  }
}

// The Bresenham walk alone, over integer end points inside the image. hit(px, py) (optional) gets the edge
// pixel of each hitting sample: the one on the walk, else one step to the - side, else the + side across the
// major axis.
template <typename F>
LineSupport walkEdgeLine(ImageView<const std::uint8_t> edges, int x0, int y0, int x1, int y1, int end_margin,
                         F&& hit) {
  LineSupport s;
  const bool x_major = std::abs(x1 - x0) >= std::abs(y1 - y0);
  const std::ptrdiff_t across = x_major ? edges.stride : 1;
  int gap = 0;
  forEachBresenhamPixel(x0, y0, x1, y1, [&](int x, int y, int i, int steps) {
    if (i < end_margin || i > steps - end_margin) return;
    ++s.samples;
    const std::uint8_t* p = edges.data + y * edges.stride + x;
    const int o = isEdgeCode(p[0]) ? 0 : (isEdgeCode(p[-across]) ? -1 : (isEdgeCode(p[across]) ? 1 : 2));
    if (o != 2) {
      ++s.hits;
      gap = 0;
      hit(x_major ? x : x + o, x_major ? y + o : y);
    } else if (++gap > s.max_gap) {
      s.max_gap = gap;
    }
  });
  return s;
}
inline LineSupport walkEdgeLine(ImageView<const std::uint8_t> edges, int x0, int y0, int x1, int y1, int end_margin) {
  return walkEdgeLine(edges, x0, y0, x1, y1, end_margin, [](int, int) {});
}

// The same walk graded by distance: each sample scores radius + 1 - d for the nearest edge pixel d
// pixels across the major axis (d <= radius; 0 beyond), summed into `closeness`; d <= 1 is a hit
// as walkEdgeLine's. A pose a few pixels off its edges hits nothing in the 1-pixel band yet scores
// here, more the nearer it gets: a slope to climb (locate/edge_support.hpp, climbOutline). Pixels
// beyond the image's border are not read.
struct GradedLineSupport {
  int samples = 0;
  int hits = 0;
  std::uint32_t closeness = 0;
};
GradedLineSupport gradeEdgeLine(ImageView<const std::uint8_t> edges, int x0, int y0, int x1, int y1,
                                int end_margin, int radius);

}  // namespace mapfix
