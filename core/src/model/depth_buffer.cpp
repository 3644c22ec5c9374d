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
  Eigen::Vector3d clipped[4];
  const int n = clipNear(p_camera, near_m, clipped);
  if (n < 3) return;
  ScreenVertex s[4];
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d uv = projection.project(clipped[i]);
    s[i] = {uv.x(), uv.y(), 1.0 / clipped[i].z()};
  }
  fillTriangle(s[0], s[1], s[2], face);
  if (n == 4) fillTriangle(s[0], s[2], s[3], face);
}

void DepthBuffer::fillTriangle(const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c,
                               std::uint32_t face) {
  const double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  if (!(std::abs(area) > 1e-12)) return;  // degenerate or seen edge-on: covers no pixel centre
  // 1/z as the plane w = plane[0] x + plane[1] y + plane[2] through the three vertices.
  const double inv = 1.0 / area;
  double plane[3];
  plane[0] = ((b.w - a.w) * (c.y - a.y) - (c.w - a.w) * (b.y - a.y)) * inv;
  plane[1] = ((c.w - a.w) * (b.x - a.x) - (b.w - a.w) * (c.x - a.x)) * inv;
  plane[2] = a.w - plane[0] * a.x - plane[1] * a.y;
  // Clamp in double: vertices near the near plane project far outside the buffer.
  const double y_lo = std::max(0.0, std::ceil(std::min({a.y, b.y, c.y})));
  const double y_hi = std::min(double(height_ - 1), std::floor(std::max({a.y, b.y, c.y})));
  if (!(y_lo <= y_hi)) return;
  const int y_begin = int(y_lo), y_end = int(y_hi);
  const ScreenVertex* v[3] = {&a, &b, &c};
  const double sign = area > 0 ? 1.0 : -1.0;
  for (int y = y_begin; y <= y_end; ++y) {
    // Each edge's inside half-plane cut with the row is a half-line in x; intersect the three.
    double lo = 0, hi = width_ - 1;
    bool empty = false;
    for (int i = 0; i < 3 && !empty; ++i) {
      const ScreenVertex& p = *v[i];
      const ScreenVertex& q = *v[(i + 1) % 3];
      const double k = -(q.y - p.y) * sign;                   // e(x) = k x + m >= 0 inside
      const double m = ((q.x - p.x) * (y - p.y) + (q.y - p.y) * p.x) * sign;
      if (k > 0) lo = std::max(lo, -m / k);
      else if (k < 0) hi = std::min(hi, -m / k);
      else empty = m < 0;
    }
    if (empty || !(lo <= hi)) continue;
    fillRow(y, int(std::ceil(lo)), int(std::floor(hi)), plane, face);
  }
}

void DepthBuffer::fillRow(int y, int x_begin, int x_end, const double plane[3], std::uint32_t face) {
  float* depth = inverse_depth_ + index(0, y);
  std::uint32_t* ids = face_ids_ + index(0, y);
  const double row = plane[1] * y + plane[2];
  for (int x = x_begin; x <= x_end; ++x) {
    const float w = float(plane[0] * x + row);
    if (w > depth[x]) {
      depth[x] = w;
      ids[x] = face;
    }
  }
}

}  // namespace mapfix
