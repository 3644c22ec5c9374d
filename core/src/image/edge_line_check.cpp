#include "mapfix/image/edge_line_check.hpp"

#include <cmath>
#include <cstdlib>

#include "mapfix/image/edge_detector.hpp"

namespace mapfix {
namespace {

bool isEdge(std::uint8_t code) { return (code & edge_code::kMask) == edge_code::kEdge; }

// An edge pixel at (x, y) or one step to either side across the major axis.
bool hitAt(ImageView<const std::uint8_t> edges, int x, int y, bool x_major) {
  const std::uint8_t* p = edges.data + y * edges.stride + x;
  const std::ptrdiff_t across = x_major ? edges.stride : 1;
  return isEdge(p[0]) || isEdge(p[-across]) || isEdge(p[across]);
}

int clampInt(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

// Rounds half up; deterministic and independent of the FPU rounding mode.
}  // namespace

int roundToPixel(double v, int size) {
  if (!(v >= 0.0)) return 0;  // also NaN
  if (v >= double(size - 1)) return size - 1;
  return clampInt(int(std::floor(v + 0.5)), 0, size - 1);
}

namespace {

bool hitAtPoint(ImageView<const std::uint8_t> edges, const Eigen::Vector2d& p, bool x_major) {
  return hitAt(edges, roundToPixel(p.x(), edges.width), roundToPixel(p.y(), edges.height), x_major);
}

}  // namespace

LineSupport walkEdgeLine(ImageView<const std::uint8_t> edges, int x0, int y0, int x1, int y1, int end_margin) {
  LineSupport s;
  const bool x_major = std::abs(x1 - x0) >= std::abs(y1 - y0);
  int gap = 0;
  forEachBresenhamPixel(x0, y0, x1, y1, [&](int x, int y, int i, int steps) {
    if (i < end_margin || i > steps - end_margin) return;
    ++s.samples;
    if (hitAt(edges, x, y, x_major)) {
      ++s.hits;
      gap = 0;
    } else if (++gap > s.max_gap) {
      s.max_gap = gap;
    }
  });
  return s;
}

bool checkEdgeLine(ImageView<const std::uint8_t> edges, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                   const LineCheckConfig& config, LineSupport* support) {
  const Eigen::Vector2d d = b - a;
  if (!(d.squaredNorm() >= config.min_length_px * config.min_length_px)) return false;
  const bool x_major = std::abs(d.x()) >= std::abs(d.y());
  if (!hitAtPoint(edges, a + 0.5 * d, x_major)) return false;
  if (!hitAtPoint(edges, a + 0.25 * d, x_major) || !hitAtPoint(edges, a + 0.75 * d, x_major)) return false;
  const LineSupport s = walkEdgeLine(edges, roundToPixel(a.x(), edges.width), roundToPixel(a.y(), edges.height),
                                     roundToPixel(b.x(), edges.width), roundToPixel(b.y(), edges.height),
                                     config.end_margin_px);
  if (support != nullptr) *support = s;
  return s.samples > 0 && s.fraction() >= config.min_support && s.max_gap <= config.max_gap_px;
}

}  // namespace mapfix
