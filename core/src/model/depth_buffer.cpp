#include "mapfix/model/depth_buffer.hpp"

#include <algorithm>
#include <cmath>

#include "mapfix/model/scene.hpp"

namespace mapfix {

Status DepthBuffer::bind(int width, int height, Span<float> inverse_depth, Span<std::uint32_t> face_ids) {
  if (width <= 0 || height <= 0) return Status::kInvalidArgument;
  const std::size_t n = std::size_t(width) * std::size_t(height);
  if (inverse_depth.size() < n || face_ids.size() < n) return Status::kCapacityExceeded;
  width_ = width;
  height_ = height;
  inverse_depth_ = inverse_depth.data();
  face_ids_ = face_ids.data();
  clear();
  return Status::kOk;
}

void DepthBuffer::clear() {
  const std::size_t n = std::size_t(width_) * std::size_t(height_);
  std::fill(inverse_depth_, inverse_depth_ + n, 0.0f);
  std::fill(face_ids_, face_ids_ + n, kNoFace);
}

namespace {

// Sutherland-Hodgman against the single plane z = near: a triangle becomes at most a quad.
int clipNear(const Eigen::Vector3d in[3], double near_m, Eigen::Vector3d out[4]) {
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d& a = in[i];
    const Eigen::Vector3d& b = in[(i + 1) % 3];
    const bool a_in = a.z() >= near_m;
    const bool b_in = b.z() >= near_m;
    if (a_in) out[n++] = a;
    if (a_in != b_in) out[n++] = a + (b - a) * ((near_m - a.z()) / (b.z() - a.z()));
  }
  return n;
}

}  // namespace

void DepthBuffer::drawTriangle(const Eigen::Vector3d p_camera[3], std::uint32_t face,
                               const BufferProjection& projection, double near_m) {
  ScreenVertex s[4];
  if (p_camera[0].z() >= near_m && p_camera[1].z() >= near_m && p_camera[2].z() >= near_m) {
    // The common case, wholly in front: no clipping.
    for (int i = 0; i < 3; ++i) s[i] = screenVertex(p_camera[i], projection);
    fillTriangle(s[0], s[1], s[2], face);
    return;
  }
  Eigen::Vector3d clipped[4];
  const int n = clipNear(p_camera, near_m, clipped);
  if (n < 3) return;
  for (int i = 0; i < n; ++i) s[i] = screenVertex(clipped[i], projection);
  fillTriangle(s[0], s[1], s[2], face);
  if (n == 4) fillTriangle(s[0], s[2], s[3], face);
}

DepthBuffer::ScreenVertex DepthBuffer::screenVertex(const Eigen::Vector3d& p,
                                                    const BufferProjection& projection) {
  const double w = 1.0 / p.z();
  return {projection.fx * p.x() * w + projection.cx, projection.fy * p.y() * w + projection.cy, w};
}

namespace {

// floor and ceil of a value already clamped to [0, 2^31): truncation, without the rounding-mode
// sequence std::floor / std::ceil cost on baseline x86-64.
int floorNonNegative(double v) { return int(v); }
int ceilNonNegative(double v) {
  const int i = int(v);
  return i + (double(i) < v ? 1 : 0);
}

// 1/z as the plane w = plane[0] x + plane[1] y + plane[2] through the three vertices.
void depthPlane(const DepthBuffer::ScreenVertex& a, const DepthBuffer::ScreenVertex& b,
                const DepthBuffer::ScreenVertex& c, double area, double plane[3]) {
  const double inv = 1.0 / area;
  plane[0] = ((b.w - a.w) * (c.y - a.y) - (c.w - a.w) * (b.y - a.y)) * inv;
  plane[1] = ((c.w - a.w) * (b.x - a.x) - (b.w - a.w) * (c.x - a.x)) * inv;
  plane[2] = a.w - plane[0] * a.x - plane[1] * a.y;
}

// x of the line through p and q at row y (p.y != q.y).
double edgeX(const DepthBuffer::ScreenVertex& p, double dx_dy, double y) { return p.x + (y - p.y) * dx_dy; }

}  // namespace

void DepthBuffer::fillTriangle(const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c,
                               std::uint32_t face) {
  // The pixel centres of the bounding box first: most triangles of a large model are off the
  // buffer or fall between pixel centres, and leave here before any division. Clamp in double:
  // vertices near the near plane project far outside the buffer.
  const double y_lo = std::max(0.0, std::min({a.y, b.y, c.y}));
  const double y_hi = std::min(double(height_ - 1), std::max({a.y, b.y, c.y}));
  const double x_lo = std::max(0.0, std::min({a.x, b.x, c.x}));
  const double x_hi = std::min(double(width_ - 1), std::max({a.x, b.x, c.x}));
  if (!(y_lo <= y_hi) || !(x_lo <= x_hi)) return;
  const int y_begin = ceilNonNegative(y_lo), y_end = floorNonNegative(y_hi);
  if (y_begin > y_end || ceilNonNegative(x_lo) > floorNonNegative(x_hi)) return;
  const double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  if (!(std::abs(area) > 1e-12)) return;  // degenerate or seen edge-on: covers no pixel centre
  const int x_begin = ceilNonNegative(x_lo), x_end = floorNonNegative(x_hi);
  if ((x_end - x_begin + 1) * (y_end - y_begin + 1) <= kSmallBoxPixels) {
    fillSmall(a, b, c, area, x_begin, x_end, y_begin, y_end, face);
    return;
  }
  double plane[3];
  depthPlane(a, b, c, area, plane);
  // Scanlines: vertices sorted by y; each row spans from the long edge (top to bottom) to the
  // short edge above or below the middle vertex.
  const ScreenVertex* v[3] = {&a, &b, &c};
  if (v[1]->y < v[0]->y) std::swap(v[0], v[1]);
  if (v[2]->y < v[1]->y) std::swap(v[1], v[2]);
  if (v[1]->y < v[0]->y) std::swap(v[0], v[1]);
  const ScreenVertex &top = *v[0], &mid = *v[1], &bottom = *v[2];
  const double long_slope = (bottom.x - top.x) / (bottom.y - top.y);  // area != 0: bottom.y > top.y
  const double upper_slope = mid.y > top.y ? (mid.x - top.x) / (mid.y - top.y) : 0.0;
  const double lower_slope = bottom.y > mid.y ? (bottom.x - mid.x) / (bottom.y - mid.y) : 0.0;
  for (int y = y_begin; y <= y_end; ++y) {
    const double xa = edgeX(top, long_slope, y);
    const double xb = y < mid.y ? edgeX(top, upper_slope, y) : edgeX(mid, lower_slope, y);
    const double lo = std::max(x_lo, std::min(xa, xb)), hi = std::min(x_hi, std::max(xa, xb));
    if (!(lo <= hi)) continue;
    fillRow(y, ceilNonNegative(lo), floorNonNegative(hi), plane, face);
  }
}

// Small triangles (most of a large model's, a few buffer pixels each): the three edge functions
// at each pixel centre of the bounding box, with no per-row setup; then the depth plane (a division)
// only when a centre is inside, since many of a large model's triangles fall between the centres.
// Both passes are branch-free: whether a centre is inside, or nearer, is a coin toss per pixel.
void DepthBuffer::fillSmall(const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c, double area,
                            int x_begin, int x_end, int y_begin, int y_end, std::uint32_t face) {
  const ScreenVertex* v[3] = {&a, &b, &c};
  const double sign = area > 0 ? 1.0 : -1.0;
  double ex[3], ey[3];
  for (int i = 0; i < 3; ++i) {
    ex[i] = (v[(i + 1) % 3]->x - v[i]->x) * sign;
    ey[i] = (v[(i + 1) % 3]->y - v[i]->y) * sign;
  }
  bool inside[kSmallBoxPixels];
  bool any = false;
  int k = 0;
  for (int y = y_begin; y <= y_end; ++y) {
    double row[3];
    for (int i = 0; i < 3; ++i) row[i] = ex[i] * (y - v[i]->y);
    for (int x = x_begin; x <= x_end; ++x) {
      // e_i = (q - p) x (pixel - p) >= 0 on the inner side of edge i (written as !(e < 0): a NaN
      // counts as inside, as it always did).
      const bool in = !(row[0] - ey[0] * (x - a.x) < 0) & !(row[1] - ey[1] * (x - b.x) < 0) &
                      !(row[2] - ey[2] * (x - c.x) < 0);
      inside[k++] = in;
      any |= in;
    }
  }
  if (!any) return;
  double plane[3];
  depthPlane(a, b, c, area, plane);
  k = 0;
  for (int y = y_begin; y <= y_end; ++y) {
    float* depth = inverse_depth_ + index(0, y);
    std::uint32_t* ids = face_ids_ + index(0, y);
    for (int x = x_begin; x <= x_end; ++x) {
      const float w = float(plane[0] * x + (plane[1] * y + plane[2]));
      const float old = depth[x];
      const std::uint32_t nearer = 0u - std::uint32_t(inside[k++] & (w > old));  // all ones where w wins
      depth[x] = nearer != 0 ? w : old;
      ids[x] = (face & nearer) | (ids[x] & ~nearer);
    }
  }
}

void DepthBuffer::fillRow(int y, int x_begin, int x_end, const double plane[3], std::uint32_t face) {
  float* depth = inverse_depth_ + index(0, y);
  std::uint32_t* ids = face_ids_ + index(0, y);
  const double row = plane[1] * y + plane[2];
  const double slope = plane[0];
  // Branch-free so the compiler vectorizes it: whether a pixel is nearer is a coin toss where
  // surfaces overlap, and a mispredicted branch per pixel cost more than the arithmetic.
  for (int x = x_begin; x <= x_end; ++x) {
    const float w = float(slope * x + row);
    const float old = depth[x];
    const std::uint32_t nearer = 0u - std::uint32_t(w > old);  // all ones where w wins
    depth[x] = std::max(w, old);
    ids[x] = (face & nearer) | (ids[x] & ~nearer);
  }
}

}  // namespace mapfix
