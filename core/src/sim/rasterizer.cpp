// FMA contraction changes the last bits of a*b+c between x86-64 (no FMA by default) and aarch64
// (GCC fuses by default); turning it off for this whole translation unit keeps renders bit-exact.
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#include "mapfix/sim/rasterizer.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "mapfix/sim/texture.hpp"

namespace mapfix {

namespace {

constexpr int kSubBits = 8;  // fixed-point vertex positions: 1/256 pixel
constexpr std::int64_t kOne = std::int64_t(1) << kSubBits;
constexpr int kMaxPoly = 3 + 5;  // a triangle clipped by 5 planes

struct ClipPlane {  // keeps points with a*x + b*y + c*z + d >= 0 (camera frame)
  double a, b, c, d;
};

double planeDistance(const ClipPlane& p, const double* v) { return p.a * v[0] + p.b * v[1] + p.c * v[2] + p.d; }

// One Sutherland-Hodgman pass. The intersection is always computed from the inside end point, so
// the two triangles sharing an edge get bit-identical clipped vertices (no cracks, no overlaps).
int clipPolygon(const ClipPlane& plane, const double (*in)[3], int n, double (*out)[3]) {
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const double* a = in[i];
    const double* b = in[(i + 1) % n];
    const double da = planeDistance(plane, a), db = planeDistance(plane, b);
    if (da >= 0) {
      for (int k = 0; k < 3; ++k) out[m][k] = a[k];
      ++m;
    }
    if ((da >= 0) != (db >= 0)) {
      const double* inside = da >= 0 ? a : b;
      const double* outside = da >= 0 ? b : a;
      const double di = da >= 0 ? da : db, dout = da >= 0 ? db : da;
      const double s = di / (di - dout);
      for (int k = 0; k < 3; ++k) out[m][k] = inside[k] + (outside[k] - inside[k]) * s;
      ++m;
    }
  }
  return m;
}

std::int64_t toFixed(double v) { return std::int64_t(std::floor(v * double(kOne) + 0.5)); }

// Smallest integer pixel >= v / 256 and largest <= v / 256 (floor semantics for negatives).
std::int64_t ceilPixel(std::int64_t v) { return -((-v) >> kSubBits); }
std::int64_t floorPixel(std::int64_t v) { return v >> kSubBits; }

std::uint8_t clampU8(std::int32_t v) { return std::uint8_t(v < 0 ? 0 : (v > 255 ? 255 : v)); }

}  // namespace

struct Rasterizer::Frame {
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  Eigen::Vector3d to_light_model;
  double ambient, diffuse;
  ClipPlane planes[5];
  Span<const Eigen::Vector3d> vertices;
};

struct Rasterizer::Face {
  double a, b, c;       // inverse depth at canvas sample (x, y) = a * x + b * y + c
  double n_model[3];    // unit normal facing the camera, model frame (texture axes)
  int axis_u, axis_v;   // model coordinates spanning the face plane best
  std::int32_t shade_q8;  // light factor * 256
  std::uint8_t flat;    // shaded grey level when untextured
  const Material* material;
  const Frame* frame;
};

Rasterizer::CanvasLayout Rasterizer::layoutFor(const RasterConfig& config) {
  const Intrinsics& k = config.intrinsics;
  const int s = config.supersample;
  CanvasLayout c;
  c.fx = k.fx * s;
  c.fy = k.fy * s;
  if (k.distortion.isZero()) {
    c.width = k.width * s;
    c.height = k.height * s;
    c.cx = (k.cx + 0.5) * s - 0.5;
    c.cy = (k.cy + 0.5) * s - 0.5;
    return c;
  }
  // Distorted lens: the canvas must hold the undistorted image of the whole output border.
  const Camera camera(k);
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  auto include = [&](double u, double v) {
    Eigen::Vector2d n;
    if (!camera.undistort(Eigen::Vector2d((u - k.cx) / k.fx, (v - k.cy) / k.fy), &n)) return;
    for (int i = 0; i < 2; ++i) {
      lo[i] = std::fmin(lo[i], n[i]);
      hi[i] = std::fmax(hi[i], n[i]);
    }
  };
  for (int u = 0; u <= k.width; ++u) {
    include(u - 0.5, -0.5);
    include(u - 0.5, k.height - 0.5);
  }
  for (int v = 0; v <= k.height; ++v) {
    include(-0.5, v - 0.5);
    include(k.width - 0.5, v - 0.5);
  }
  // Cap the canvas so wild distortion coefficients cannot ask for an unbounded buffer.
  const double cap_x = config.max_canvas_factor * k.width * s / c.fx * 0.5;
  const double cap_y = config.max_canvas_factor * k.height * s / c.fy * 0.5;
  lo[0] = std::fmax(lo[0], -cap_x);
  hi[0] = std::fmin(hi[0], cap_x);
  lo[1] = std::fmax(lo[1], -cap_y);
  hi[1] = std::fmin(hi[1], cap_y);
  c.cx = -lo[0] * c.fx + 1.0;
  c.cy = -lo[1] * c.fy + 1.0;
  c.width = int(std::ceil((hi[0] - lo[0]) * c.fx)) + 3;
  c.height = int(std::ceil((hi[1] - lo[1]) * c.fy)) + 3;
  c.mapped = true;
  return c;
}

std::size_t Rasterizer::arenaBytes(const RasterConfig& config) {
  if (!config.intrinsics.isValid() || config.supersample < 1 || config.supersample > 4) return 0;
  const CanvasLayout c = layoutFor(config);
  const std::size_t canvas = std::size_t(c.width) * std::size_t(c.height);
  const std::size_t s2 = std::size_t(config.supersample) * std::size_t(config.supersample);
  const std::size_t map = c.mapped ? config.intrinsics.width * std::size_t(config.intrinsics.height) * s2 : 0;
  // Alignment slack for the three carved blocks.
  return canvas + canvas * sizeof(float) + map * sizeof(std::int32_t) + 3 * alignof(std::max_align_t);
}

Status Rasterizer::init(const RasterConfig& config, Arena& arena) {
  valid_ = false;
  if (!config.intrinsics.isValid() || config.supersample < 1 || config.supersample > 4 ||
      !(config.near_m > 0) || config.max_canvas_factor < 1) {
    return Status::kInvalidArgument;
  }
  config_ = config;
  layout_ = layoutFor(config);
  canvas_w_ = layout_.width;
  canvas_h_ = layout_.height;
  const std::size_t canvas = std::size_t(canvas_w_) * std::size_t(canvas_h_);
  Span<std::uint8_t> c = arena.allocate<std::uint8_t>(canvas);
  Span<float> d = arena.allocate<float>(canvas);
  if (c.size() != canvas || d.size() != canvas) return Status::kCapacityExceeded;
  canvas_ = c.data();
  depth_ = d.data();
  map_ = nullptr;
  if (layout_.mapped) {
    const int s = config.supersample;
    const std::size_t n = std::size_t(config.intrinsics.width) * std::size_t(config.intrinsics.height) * std::size_t(s * s);
    Span<std::int32_t> m = arena.allocate<std::int32_t>(n);
    if (m.size() != n) return Status::kCapacityExceeded;
    map_ = m.data();
    buildMap();
  }
  valid_ = true;
  return Status::kOk;
}

// Nearest canvas sample for every output sub-sample, through the inverse lens model.
void Rasterizer::buildMap() {
  const Intrinsics& k = config_.intrinsics;
  const Camera camera(k);
  const int s = config_.supersample;
  std::int32_t* m = map_;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      for (int i = 0; i < s; ++i) {
        for (int j = 0; j < s; ++j) {
          const double qx = u - 0.5 + (j + 0.5) / s, qy = v - 0.5 + (i + 0.5) / s;
          Eigen::Vector2d n;
          *m = -1;
          if (camera.undistort(Eigen::Vector2d((qx - k.cx) / k.fx, (qy - k.cy) / k.fy), &n)) {
            const double x = std::floor(layout_.fx * n.x() + layout_.cx + 0.5);
            const double y = std::floor(layout_.fy * n.y() + layout_.cy + 0.5);
            if (x >= 0 && y >= 0 && x < canvas_w_ && y < canvas_h_) *m = std::int32_t(y) * canvas_w_ + std::int32_t(x);
          }
          ++m;
        }
      }
    }
  }
}

void Rasterizer::clear(std::uint8_t sky) {
  const std::size_t n = std::size_t(canvas_w_) * std::size_t(canvas_h_);
  for (std::size_t i = 0; i < n; ++i) {
    canvas_[i] = sky;
    depth_[i] = 0.0f;
  }
}

Status Rasterizer::render(const MeshView& mesh, const MaterialView& materials, const Pose& camera_T_model,
                          const Lighting& lighting, ImageU8 out) {
  if (!valid_ || !out.valid() || out.width != config_.intrinsics.width || out.height != config_.intrinsics.height ||
      !camera_T_model.isFinite() || materials.triangle_material.size() != mesh.triangles.size()) {
    return Status::kInvalidArgument;
  }
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Triangle& t = mesh.triangles[i];
    if (materials.triangle_material[i] >= materials.materials.size()) return Status::kInvalidArgument;
    for (std::uint32_t v : t.v) {
      if (v >= mesh.vertices.size()) return Status::kInvalidArgument;
    }
  }
  Frame f;
  f.rotation = camera_T_model.rotation;
  f.translation = camera_T_model.translation;
  const double light_norm = lighting.to_light_model.norm();
  f.to_light_model = light_norm > 0 ? Eigen::Vector3d(lighting.to_light_model / light_norm) : Eigen::Vector3d::Zero();
  f.ambient = lighting.ambient;
  f.diffuse = lighting.diffuse;
  f.vertices = mesh.vertices;
  // Clip volume: z >= near, and a guard band one canvas size beyond each image border, which keeps
  // fixed-point coordinates small without clipping anything that could be seen.
  const double x_lo = (-canvas_w_ - layout_.cx) / layout_.fx, x_hi = (2.0 * canvas_w_ - layout_.cx) / layout_.fx;
  const double y_lo = (-canvas_h_ - layout_.cy) / layout_.fy, y_hi = (2.0 * canvas_h_ - layout_.cy) / layout_.fy;
  f.planes[0] = {0, 0, 1, -config_.near_m};
  f.planes[1] = {1, 0, -x_lo, 0};
  f.planes[2] = {-1, 0, x_hi, 0};
  f.planes[3] = {0, 1, -y_lo, 0};
  f.planes[4] = {0, -1, y_hi, 0};
  stats_ = RenderStats();
  stats_.triangles_in = std::uint32_t(mesh.triangles.size());
  clear(lighting.sky);
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    drawTriangle(f, mesh.triangles[i], materials.materials[materials.triangle_material[i]]);
  }
  resolve(lighting.sky, out);
  return Status::kOk;
}

void Rasterizer::drawTriangle(const Frame& f, const Triangle& tri, const Material& material) {
  double poly[kMaxPoly][3], scratch[kMaxPoly][3];
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d p = f.rotation * f.vertices[tri.v[i]] + f.translation;
    for (int k = 0; k < 3; ++k) poly[i][k] = p[k];
  }
  // Plane of the triangle in the camera frame, oriented toward the camera (two-sided surfaces).
  const Eigen::Vector3d p0(poly[0][0], poly[0][1], poly[0][2]);
  const Eigen::Vector3d e1 = Eigen::Vector3d(poly[1][0], poly[1][1], poly[1][2]) - p0;
  const Eigen::Vector3d e2 = Eigen::Vector3d(poly[2][0], poly[2][1], poly[2][2]) - p0;
  Eigen::Vector3d n = e1.cross(e2);
  const double len = n.norm();
  if (!(len > 0)) return;
  n /= len;
  double d = n.dot(p0);
  if (d > 0) {
    n = -n;
    d = -d;
  }
  if (!(d < 0)) return;  // the plane passes through the camera centre: seen edge-on
  int count = 3;
  for (const ClipPlane& plane : f.planes) {
    count = clipPolygon(plane, poly, count, scratch);
    for (int i = 0; i < count; ++i)
      for (int k = 0; k < 3; ++k) poly[i][k] = scratch[i][k];
    if (count < 3) return;
  }
  ++stats_.triangles_drawn;
  Face face;
  face.frame = &f;
  face.material = &material;
  face.a = n.x() / (layout_.fx * d);
  face.b = n.y() / (layout_.fy * d);
  face.c = (n.z() - n.x() * layout_.cx / layout_.fx - n.y() * layout_.cy / layout_.fy) / d;
  const Eigen::Vector3d n_model = f.rotation.transpose() * n;
  for (int k = 0; k < 3; ++k) face.n_model[k] = n_model[k];
  const Eigen::Vector3d abs_n = n_model.cwiseAbs();
  const int dominant = abs_n.x() >= abs_n.y() ? (abs_n.x() >= abs_n.z() ? 0 : 2) : (abs_n.y() >= abs_n.z() ? 1 : 2);
  face.axis_u = dominant == 0 ? 1 : 0;
  face.axis_v = dominant == 2 ? 1 : 2;
  const double lambert = std::fmax(0.0, n_model.dot(f.to_light_model));
  face.shade_q8 = std::int32_t(std::floor((f.ambient + f.diffuse * lambert) * 256.0 + 0.5));
  face.flat = clampU8((std::int32_t(material.albedo) * face.shade_q8 + 128) >> 8);
  std::int64_t xy[kMaxPoly][2];
  for (int i = 0; i < count; ++i) {
    xy[i][0] = toFixed(layout_.fx * poly[i][0] / poly[i][2] + layout_.cx);
    xy[i][1] = toFixed(layout_.fy * poly[i][1] / poly[i][2] + layout_.cy);
  }
  for (int i = 1; i + 1 < count; ++i) {
    const std::int64_t fan[3][2] = {{xy[0][0], xy[0][1]}, {xy[i][0], xy[i][1]}, {xy[i + 1][0], xy[i + 1][1]}};
    fillTriangle(face, fan);
  }
}

// Half-space rasterization at canvas sample centres (integer coordinates). A sample exactly on an
// edge belongs to the triangle for which the edge's direction passes this tie-break, which is
// true for exactly one of the two triangles sharing it (they run the edge in opposite directions).
void Rasterizer::fillTriangle(const Face& face, const std::int64_t (*in)[2]) {
  std::int64_t v[3][2] = {{in[0][0], in[0][1]}, {in[1][0], in[1][1]}, {in[2][0], in[2][1]}};
  const std::int64_t area = (v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[1][1] - v[0][1]) * (v[2][0] - v[0][0]);
  if (area == 0) return;
  if (area < 0) {
    for (int k = 0; k < 2; ++k) {
      const std::int64_t t = v[1][k];
      v[1][k] = v[2][k];
      v[2][k] = t;
    }
  }
  std::int64_t lo_x = v[0][0], hi_x = v[0][0], lo_y = v[0][1], hi_y = v[0][1];
  for (int i = 1; i < 3; ++i) {
    lo_x = v[i][0] < lo_x ? v[i][0] : lo_x;
    hi_x = v[i][0] > hi_x ? v[i][0] : hi_x;
    lo_y = v[i][1] < lo_y ? v[i][1] : lo_y;
    hi_y = v[i][1] > hi_y ? v[i][1] : hi_y;
  }
  const std::int64_t x0 = ceilPixel(lo_x) < 0 ? 0 : ceilPixel(lo_x);
  const std::int64_t y0 = ceilPixel(lo_y) < 0 ? 0 : ceilPixel(lo_y);
  const std::int64_t x1 = floorPixel(hi_x) >= canvas_w_ ? canvas_w_ - 1 : floorPixel(hi_x);
  const std::int64_t y1 = floorPixel(hi_y) >= canvas_h_ ? canvas_h_ - 1 : floorPixel(hi_y);
  if (x0 > x1 || y0 > y1) return;
  std::int64_t e_row[3], step_x[3], step_y[3], bias[3];
  for (int i = 0; i < 3; ++i) {
    const std::int64_t* a = v[i];
    const std::int64_t* b = v[(i + 1) % 3];
    const std::int64_t dx = b[0] - a[0], dy = b[1] - a[1];
    e_row[i] = dx * (y0 * kOne - a[1]) - dy * (x0 * kOne - a[0]);
    step_x[i] = -dy * kOne;
    step_y[i] = dx * kOne;
    bias[i] = (dy > 0 || (dy == 0 && dx < 0)) ? 0 : 1;
  }
  for (std::int64_t y = y0; y <= y1; ++y) {
    std::int64_t e[3] = {e_row[0], e_row[1], e_row[2]};
    std::uint8_t* row = canvas_ + y * canvas_w_;
    float* drow = depth_ + y * canvas_w_;
    for (std::int64_t x = x0; x <= x1; ++x) {
      if (e[0] >= bias[0] && e[1] >= bias[1] && e[2] >= bias[2]) {
        ++stats_.fragments;
        const double iz = face.a * double(x) + face.b * double(y) + face.c;
        const float izf = float(iz);
        if (iz > 0 && izf > drow[x]) {
          ++stats_.depth_passes;
          drow[x] = izf;
          row[x] = face.material->texture == TextureKind::kNone ? face.flat : shadeSample(face, int(x), int(y), iz);
        }
      }
      for (int i = 0; i < 3; ++i) e[i] += step_x[i];
    }
    for (int i = 0; i < 3; ++i) e_row[i] += step_y[i];
  }
}

// Texture on the model-frame surface point seen through canvas sample (x, y).
std::uint8_t Rasterizer::shadeSample(const Face& face, int x, int y, double inverse_depth) const {
  const double z = 1.0 / inverse_depth;
  const double pc[3] = {(x - layout_.cx) / layout_.fx * z, (y - layout_.cy) / layout_.fy * z, z};
  const Frame& f = *face.frame;
  double pm[3];
  for (int k = 0; k < 3; ++k) {
    // p_model = R^T (p_camera - t), written out so the evaluation order is fixed.
    pm[k] = f.rotation(0, k) * (pc[0] - f.translation[0]) + f.rotation(1, k) * (pc[1] - f.translation[1]) +
            f.rotation(2, k) * (pc[2] - f.translation[2]);
  }
  const double to_q8 = 256.0 / face.material->scale_m;
  const std::int64_t a = std::int64_t(std::floor(pm[face.axis_u] * to_q8));
  const std::int64_t b = std::int64_t(std::floor(pm[face.axis_v] * to_q8));
  const std::int32_t base = clampU8(std::int32_t(face.material->albedo) + textureOffset(*face.material, a, b));
  return clampU8((base * face.shade_q8 + 128) >> 8);
}

void Rasterizer::resolve(std::uint8_t sky, ImageU8 out) const {
  const int s = config_.supersample;
  const std::int32_t n = s * s;
  const std::int32_t* m = map_;
  for (int v = 0; v < out.height; ++v) {
    std::uint8_t* row = out.row(v);
    for (int u = 0; u < out.width; ++u) {
      std::int32_t sum = 0;
      for (int i = 0; i < s; ++i) {
        for (int j = 0; j < s; ++j) {
          if (m != nullptr) {
            const std::int32_t idx = *m++;
            sum += idx < 0 ? sky : canvas_[idx];
          } else {
            sum += canvas_[(v * s + i) * canvas_w_ + u * s + j];
          }
        }
      }
      row[u] = std::uint8_t((sum + n / 2) / n);
    }
  }
}

}  // namespace mapfix
