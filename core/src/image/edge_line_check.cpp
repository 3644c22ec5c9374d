#include "mapfix/image/edge_line_check.hpp"

#include <cmath>
#include <cstdlib>

namespace mapfix {
namespace {

// An edge pixel at (x, y) or one step to either side across the major axis.
bool hitAt(ImageView<const std::uint8_t> edges, int x, int y, bool x_major) {
  const std::uint8_t* p = edges.data + y * edges.stride + x;
  const std::ptrdiff_t across = x_major ? edges.stride : 1;
  return isEdgeCode(p[0]) || isEdgeCode(p[-across]) || isEdgeCode(p[across]);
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

bool checkEdgeLinePoints(ImageView<const std::uint8_t> edges, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                         const LineCheckConfig& config) {
  const Eigen::Vector2d d = b - a;
  if (!(d.squaredNorm() >= config.min_length_px * config.min_length_px)) return false;
  const bool x_major = std::abs(d.x()) >= std::abs(d.y());
  if (!hitAtPoint(edges, a + 0.5 * d, x_major)) return false;
  return hitAtPoint(edges, a + 0.25 * d, x_major) && hitAtPoint(edges, a + 0.75 * d, x_major);
}

bool checkEdgeLine(ImageView<const std::uint8_t> edges, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                   const LineCheckConfig& config, LineSupport* support) {
  if (!checkEdgeLinePoints(edges, a, b, config)) return false;
  const LineSupport s = walkEdgeLine(edges, roundToPixel(a.x(), edges.width), roundToPixel(a.y(), edges.height),
                                     roundToPixel(b.x(), edges.width), roundToPixel(b.y(), edges.height),
                                     config.end_margin_px);
  if (support != nullptr) *support = s;
  return supportPasses(s, config);
}

}  // namespace mapfix
