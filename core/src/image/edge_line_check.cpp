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

// gradeEdgeLine's distance across the major axis from (x, y) to the nearest edge pixel, looked for
// within `radius` but never less than 1 (walkEdgeLine's hit band); one past the reach when none.
int nearestEdgeAcross(ImageView<const std::uint8_t> edges, int x, int y, bool x_major, int radius) {
  const int at = x_major ? y : x, size = x_major ? edges.height : edges.width;
  const int reach = radius > 1 ? radius : 1;
  for (int d = 0; d <= reach; ++d) {
    for (const int across : {at - d, at + d}) {
      if (across < 0 || across >= size) continue;
      const int px = x_major ? x : across, py = x_major ? across : y;
      if (isEdgeCode(edges.data[py * edges.stride + px])) return d;
    }
  }
  return reach + 1;
}
}  // namespace

GradedLineSupport gradeEdgeLine(ImageView<const std::uint8_t> edges, int x0, int y0, int x1, int y1,
                                int end_margin, int radius) {
  const bool x_major = std::abs(x1 - x0) >= std::abs(y1 - y0);
  GradedLineSupport s;
  forEachBresenhamPixel(x0, y0, x1, y1, [&](int x, int y, int i, int steps) {
    if (i < end_margin || i > steps - end_margin) return;
    const int d = nearestEdgeAcross(edges, x, y, x_major, radius);
    ++s.samples;
    s.hits += d <= 1 ? 1 : 0;
    if (d <= radius) s.closeness += std::uint32_t(radius + 1 - d);
  });
  return s;
}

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
