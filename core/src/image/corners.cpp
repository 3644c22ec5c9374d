#include "mapfix/image/corners.hpp"

#include <cmath>

namespace mapfix {
namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

const Eigen::Vector2d& endPoint(const LineSegment& s, int end) { return end == 0 ? s.p0 : s.p1; }

}  // namespace

VerticalReference VerticalReference::fromGravity(const Eigen::Vector3d& g, const Intrinsics& k) {
  // A world point moving along gravity, P + t g, projects to u(t); du/dt is parallel to
  // (K g)_xy - u (K g)_z, i.e. towards the vertical vanishing point K g.
  VerticalReference v;
  v.uses_gravity_ = true;
  v.ax_ = k.fx * g.x() + k.cx * g.z();
  v.ay_ = k.fy * g.y() + k.cy * g.z();
  v.bx_ = g.z();
  v.by_ = g.z();
  return v;
}

Eigen::Vector2d VerticalReference::down(const Eigen::Vector2d& p) const {
  if (!uses_gravity_) return Eigen::Vector2d::UnitY();
  const Eigen::Vector2d d(ax_ - p.x() * bx_, ay_ - p.y() * by_);
  const double n = d.norm();
  return n > 1e-12 ? Eigen::Vector2d(d / n) : Eigen::Vector2d::UnitY();  // at the vanishing point itself
}

const char* cornerTypeName(CornerType type) {
  switch (type) {
    case CornerType::kTopLeft: return "top-left";
    case CornerType::kBottomLeft: return "bottom-left";
    case CornerType::kTopRight: return "top-right";
    case CornerType::kBottomRight: return "bottom-right";
  }
  return "?";
}

std::size_t CornerDetector::requiredBytes(const CornerConfig& config, int max_segments, int width, int height) {
  const double cell = config.grid_cell_px >= 4.0 ? config.grid_cell_px : 4.0;
  const std::size_t cells = std::size_t(width / cell + 3) * std::size_t(height / cell + 3);
  return (cells + 1 + 2 * std::size_t(config.max_grid_items) + 2 * std::size_t(max_segments)) * sizeof(std::uint32_t) +
         64;
}

Status CornerDetector::init(const CornerConfig& config, int max_segments, int width, int height, Arena& arena) {
  if (width <= 0 || height <= 0 || max_segments <= 0 || config.max_corners <= 0 || config.max_grid_items <= 0 ||
      !(config.grid_cell_px >= 4.0) || !(config.max_distance_px >= 0.0) || !(config.max_extension_px >= 0.0) ||
      config.grid_cell_px < config.max_distance_px + config.max_extension_px || !(config.min_angle_sin > 0.0))
    return Status::kInvalidArgument;
  config_ = config;
  max_segments_ = max_segments;
  grid_w_ = int(width / config.grid_cell_px) + 3;
  grid_h_ = int(height / config.grid_cell_px) + 3;
  cell_start_ = arena.allocate<std::uint32_t>(std::size_t(grid_w_) * std::size_t(grid_h_) + 1);
  cell_items_ = arena.allocate<std::uint32_t>(std::size_t(config.max_grid_items));
  stamp_ = arena.allocate<std::uint32_t>(std::size_t(max_segments));
  walk_cells_ = arena.allocate<std::uint32_t>(std::size_t(config.max_grid_items));
  walk_end_ = arena.allocate<std::uint32_t>(std::size_t(max_segments));
  if (cell_start_.empty() || cell_items_.empty() || stamp_.empty() || walk_cells_.empty() || walk_end_.empty())
    return Status::kCapacityExceeded;
  return Status::kOk;
}

// The cells a segment passes through, sampled every half cell (so none is skipped), one cell
// outside the image on each side so corners just past the border still land in the grid.
template <typename F>
void forEachCell(const LineSegment& s, double cell, int grid_w, int grid_h, F&& f) {
  const double len = s.length();
  const int steps = int(len / (0.5 * cell)) + 1;
  std::int64_t last = -1;
  for (int i = 0; i <= steps; ++i) {
    const Eigen::Vector2d p = s.p0 + (s.p1 - s.p0) * (double(i) / steps);
    int cx = int((p.x() + cell) / cell), cy = int((p.y() + cell) / cell);
    cx = cx < 0 ? 0 : (cx >= grid_w ? grid_w - 1 : cx);
    cy = cy < 0 ? 0 : (cy >= grid_h ? grid_h - 1 : cy);
    const std::int64_t c = std::int64_t(cy) * grid_w + cx;
    if (c != last) f(std::size_t(c));
    last = c;
  }
}

// One walk per segment: its cells go to walk_cells_ (segment after segment), then a counting sort by cell
// fills the grid, each cell's segments in ascending order.
Status CornerDetector::buildGrid(Span<const LineSegment> segments) {
  const std::size_t cells = std::size_t(grid_w_) * std::size_t(grid_h_);
  for (std::size_t c = 0; c <= cells; ++c) cell_start_[c] = 0;
  Status status = Status::kOk;
  std::size_t total = 0, n = 0;
  const std::size_t cap = walk_cells_.size();
  for (; n < segments.size(); ++n) {  // segments past the capacity are left out
    std::size_t items = total;
    forEachCell(segments[n], config_.grid_cell_px, grid_w_, grid_h_, [&](std::size_t c) {
      if (items < cap) walk_cells_[items] = std::uint32_t(c);
      ++items;
    });
    if (items > cap) {
      status = Status::kCapacityExceeded;
      break;
    }
    total = items;
    walk_end_[n] = std::uint32_t(total);
  }
  for (std::size_t k = 0; k < total; ++k) ++cell_start_[walk_cells_[k] + 1];
  for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  for (std::size_t i = 0, k = 0; i < n; ++i)  // fill; cell_start_[c] ends up at cell c's end
    for (; k < walk_end_[i]; ++k) cell_items_[cell_start_[walk_cells_[k]]++] = std::uint32_t(i);
  for (std::size_t c = cells; c > 0; --c) cell_start_[c] = cell_start_[c - 1];
  cell_start_[0] = 0;
  return status;
}

Status CornerDetector::addCorner(Span<const LineSegment> segments, std::int32_t a, std::int32_t b,
                                 const Eigen::Vector2d& x, const Eigen::Vector2d& arm_b,
                                 const VerticalReference& vertical, IVector<Corner>& out) {
  const LineSegment& sa = segments[std::size_t(a)];
  const LineSegment& sb = segments[std::size_t(b)];
  Corner c;
  c.point = x;
  const double d0 = (sa.p0 - x).squaredNorm(), d1 = (sa.p1 - x).squaredNorm();
  c.end[0] = std::int8_t(d0 <= d1 ? 0 : 1);
  c.arm[0] = ((d0 <= d1 ? sa.p1 : sa.p0) - x).normalized();
  c.arm[1] = arm_b;
  c.segment[0] = a;
  c.segment[1] = b;
  const double reach = config_.max_distance_px + config_.max_extension_px, r2 = reach * reach;
  const double e0 = (sb.p0 - x).squaredNorm(), e1 = (sb.p1 - x).squaredNorm();
  c.end[1] = std::int8_t(e0 <= r2 && e0 <= e1 ? 0 : (e1 <= r2 ? 1 : -1));
  const Eigen::Vector2d bisector = c.arm[0] + c.arm[1];
  const bool opens_down = bisector.dot(vertical.down(x)) > 0.0;
  const bool opens_right = bisector.dot(vertical.right(x)) > 0.0;
  c.type = opens_down ? (opens_right ? CornerType::kTopLeft : CornerType::kTopRight)
                      : (opens_right ? CornerType::kBottomLeft : CornerType::kBottomRight);
  if (out.size() >= std::size_t(config_.max_corners)) return Status::kCapacityExceeded;
  return out.append(c);
}

// Corners where end `end` of segment a meets another segment's line.
Status CornerDetector::junctionsAt(Span<const LineSegment> segments, std::int32_t a, int end,
                                   const VerticalReference& vertical, IVector<Corner>& out) {
  const LineSegment& sa = segments[std::size_t(a)];
  const Eigen::Vector2d e = endPoint(sa, end);
  const double cell = config_.grid_cell_px, r = config_.max_distance_px, ext = config_.max_extension_px;
  const Eigen::Vector2d outward = (e - endPoint(sa, 1 - end)).normalized();
  const int cx = int((e.x() + cell) / cell), cy = int((e.y() + cell) / cell);
  Status status = Status::kOk;
  ++query_;
  for (int y = cy - 1; y <= cy + 1; ++y) {
    for (int x = cx - 1; x <= cx + 1; ++x) {
      if (x < 0 || y < 0 || x >= grid_w_ || y >= grid_h_) continue;
      const std::size_t c = std::size_t(y) * std::size_t(grid_w_) + std::size_t(x);
      for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const std::int32_t b = std::int32_t(cell_items_[k]);
        if (b == a || stamp_[std::size_t(b)] == query_) continue;
        stamp_[std::size_t(b)] = query_;
        const LineSegment& sb = segments[std::size_t(b)];
        const double sin_ab = cross2(sa.direction, sb.direction);
        if (std::abs(sin_ab) < config_.min_angle_sin) continue;
        const Eigen::Vector2d xp = sa.p0 + sa.direction * (cross2(sb.p0 - sa.p0, sb.direction) / sin_ab);
        const double reach = (xp - e).dot(outward);  // > 0: a has to be extended to meet b's line
        if (reach < -r || reach > ext || (xp - e).squaredNorm() > (r + ext) * (r + ext)) continue;
        const double tb = (xp - sb.p0).dot(sb.direction), len_b = sb.length();
        if (tb < -ext || tb > len_b + ext) continue;
        const bool b_ends_here = tb <= ext || tb >= len_b - ext;
        if (b_ends_here && b < a) continue;  // the same L corner is found from b's side
        if (tb >= config_.min_arm_px && !ok(addCorner(segments, a, b, xp, -sb.direction, vertical, out)))
          status = Status::kCapacityExceeded;
        if (len_b - tb >= config_.min_arm_px && !ok(addCorner(segments, a, b, xp, sb.direction, vertical, out)))
          status = Status::kCapacityExceeded;
      }
    }
  }
  return status;
}

Status CornerDetector::detect(IVector<LineSegment>& segments, const VerticalReference& vertical,
                              IVector<Corner>& out) {
  out.clear();
  if (cell_start_.empty()) return Status::kInvalidArgument;
  if (segments.size() > std::size_t(max_segments_)) return Status::kCapacityExceeded;
  for (std::size_t i = 0; i < segments.size(); ++i) stamp_[i] = 0;
  query_ = 0;
  Status status = buildGrid(segments.span());
  for (std::size_t a = 0; a < segments.size(); ++a)
    for (int end = 0; end < 2; ++end)
      if (!ok(junctionsAt(segments.span(), std::int32_t(a), end, vertical, out))) status = Status::kCapacityExceeded;
  for (const Corner& c : out) {  // end points onto the corners, after every junction was tested
    for (int k = 0; k < 2; ++k) {
      if (c.end[k] < 0) continue;
      LineSegment& s = segments[std::size_t(c.segment[k])];
      (c.end[k] == 0 ? s.p0 : s.p1) = c.point;
    }
  }
  return status;
}

}  // namespace mapfix
