#include "mapfix/model/visible_lines.hpp"

#include <algorithm>
#include <cmath>

#include "mapfix/model/line_model.hpp"

namespace mapfix {

namespace {

int bufferSize(int image_size, double scale) { return std::max(1, int(std::lround(image_size * scale))); }

// Image of a direction w at the camera-frame point p, in normalized coordinates (x/z, y/z).
Eigen::Vector2d projectDirection(const Eigen::Vector3d& p, const Eigen::Vector3d& w) {
  const double iz = 1.0 / p.z();
  return {(w.x() - p.x() * iz * w.z()) * iz, (w.y() - p.y() * iz * w.z()) * iz};
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

std::size_t VisibleLines::arenaBytes(const Intrinsics& k, const VisibleLinesConfig& config) {
  const std::size_t n = std::size_t(bufferSize(k.width, config.depth_scale)) *
                        std::size_t(bufferSize(k.height, config.depth_scale));
  return n * (sizeof(float) + sizeof(std::uint32_t)) + config.max_cached_vertices * sizeof(CachedVertex) +
         3 * alignof(std::max_align_t);
}

Status VisibleLines::init(const Camera& camera, const VisibleLinesConfig& config, Arena* arena) {
  const Intrinsics& k = camera.intrinsics();
  if (!k.isValid() || !(config.depth_scale > 0 && config.depth_scale <= 1) || !(config.near_m > 0) ||
      !(config.depth_tolerance >= 0) || arena == nullptr) {
    return Status::kInvalidArgument;
  }
  camera_ = camera;
  config_ = config;
  const int bw = bufferSize(k.width, config.depth_scale), bh = bufferSize(k.height, config.depth_scale);
  const std::size_t n = std::size_t(bw) * std::size_t(bh);
  Span<float> depth = arena->allocate<float>(n);
  Span<std::uint32_t> ids = arena->allocate<std::uint32_t>(n);
  if (depth.size() != n || ids.size() != n) return Status::kCapacityExceeded;
  vertex_cache_ = arena->allocate<CachedVertex>(config.max_cached_vertices);
  if (vertex_cache_.size() != config.max_cached_vertices) return Status::kCapacityExceeded;
  const Status s = depth_.bind(bw, bh, depth, ids);
  if (!ok(s)) return s;
  // Buffer pixel = scale * (image pixel + 0.5) - 0.5, so pixel edges map onto pixel edges.
  const double sx = double(bw) / k.width, sy = double(bh) / k.height;
  buffer_projection_ = {sx * k.fx, sy * k.fy, sx * (k.cx + 0.5) - 0.5, sy * (k.cy + 0.5) - 0.5};
  // Half-spaces of the viewing frustum of the image rectangle [-0.5, W - 0.5] x [-0.5, H - 0.5].
  planes_[0] = {Eigen::Vector3d(0, 0, 1), -config.near_m};
  planes_[1] = {Eigen::Vector3d(k.fx, 0, k.cx + 0.5).normalized(), 0};
  planes_[2] = {Eigen::Vector3d(-k.fx, 0, k.width - 0.5 - k.cx).normalized(), 0};
  planes_[3] = {Eigen::Vector3d(0, k.fy, k.cy + 0.5).normalized(), 0};
  planes_[4] = {Eigen::Vector3d(0, -k.fy, k.height - 0.5 - k.cy).normalized(), 0};
  initialized_ = true;
  return Status::kOk;
}

bool VisibleLines::frontFace(const SceneView& scene, const Triangle& t,
                             const Eigen::Vector3d& centre_model) const {
  if (!config_.cull_back_faces || t.face >= scene.faces.size()) return true;
  const Face& f = scene.faces[t.face];
  return f.normal.dot(centre_model) > f.offset;
}

// Triangles crossing the near plane are clipped; those wholly outside one side of the frustum
// need not be. (Wholly in front of the near plane, the depth buffer's bounding-box test rejects
// them more cheaply.)
bool VisibleLines::outsideFrustum(const Eigen::Vector3d p[3]) const {
  for (const ClipPlane& c : planes_) {
    if (c.n.dot(p[0]) + c.d < 0 && c.n.dot(p[1]) + c.d < 0 && c.n.dot(p[2]) + c.d < 0) return true;
  }
  return false;
}

void VisibleLines::renderFaces(const SceneView& scene, const Pose& camera_T_model) {
  depth_.clear();
  if (!vertex_cache_.empty() && scene.vertices.size() <= vertex_cache_.size()) {
    renderCached(scene, camera_T_model);
    return;
  }
  const double near_m = config_.near_m;
  // The camera centre in the model frame: a face is a back face when it is on its inner side.
  const Eigen::Vector3d centre_model = -(camera_T_model.rotation.transpose() * camera_T_model.translation);
  for (const Triangle& t : scene.triangles) {
    if (!frontFace(scene, t, centre_model)) continue;
    Eigen::Vector3d p[3];
    for (int i = 0; i < 3; ++i) p[i] = camera_T_model.apply(scene.vertices[t.v[i]]);
    const bool in_front = p[0].z() >= near_m && p[1].z() >= near_m && p[2].z() >= near_m;
    if (in_front || !outsideFrustum(p)) depth_.drawTriangle(p, t.face, buffer_projection_, near_m);
  }
}

// The same with each vertex transformed and projected once.
void VisibleLines::renderCached(const SceneView& scene, const Pose& camera_T_model) {
  const double near_m = config_.near_m;
  for (std::size_t i = 0; i < scene.vertices.size(); ++i) {
    const Eigen::Vector3d p = camera_T_model.apply(scene.vertices[i]);
    vertex_cache_[i] = p.z() >= near_m ? DepthBuffer::screenVertex(p, buffer_projection_)
                                       : CachedVertex{0.0, 0.0, -1.0};
  }
  const Eigen::Vector3d centre_model = -(camera_T_model.rotation.transpose() * camera_T_model.translation);
  for (const Triangle& t : scene.triangles) {
    if (!frontFace(scene, t, centre_model)) continue;
    const CachedVertex &a = vertex_cache_[t.v[0]], &b = vertex_cache_[t.v[1]], &c = vertex_cache_[t.v[2]];
    if (a.w >= 0.0 && b.w >= 0.0 && c.w >= 0.0) {
      depth_.fillTriangle(a, b, c, t.face);
      continue;
    }
    Eigen::Vector3d p[3];
    for (int i = 0; i < 3; ++i) p[i] = camera_T_model.apply(scene.vertices[t.v[i]]);
    if (!outsideFrustum(p)) depth_.drawTriangle(p, t.face, buffer_projection_, near_m);
  }
}

bool VisibleLines::clipToFrustum(EdgeInCamera* e) const {
  double t0 = 0, t1 = 1;
  for (const ClipPlane& c : planes_) {
    const double fa = c.n.dot(e->a) + c.d, fb = c.n.dot(e->b) + c.d;
    if (fa < 0 && fb < 0) return false;
    if (fa < 0) t0 = std::max(t0, fa / (fa - fb));
    if (fb < 0) t1 = std::min(t1, fa / (fa - fb));
  }
  e->t0 = t0;
  e->t1 = t1;
  return t1 > t0;
}

bool VisibleLines::facesAllowEdge(const ModelEdge& edge, const Pose& camera_T_model,
                                  const Eigen::Vector3d& a) const {
  if (!config_.require_front_face || edge.faceCount() == 0) return true;
  for (int i = 0; i < 2; ++i) {
    // The edge lies in the face's plane, so any edge point gives the plane's side of the camera.
    if (edge.face[i] != kNoFace && (camera_T_model.rotation * edge.normal[i]).dot(a) < 0) return true;
  }
  return false;
}

LineSide VisibleLines::imageSide(const EdgeInCamera& e, const Pose& camera_T_model) const {
  const ModelEdge& edge = *e.edge;
  if (edge.direction == EdgeDirection::kOblique || edge.faceCount() == 0) return LineSide::kNone;
  const Eigen::Vector3d d = e.b - e.a;
  const Eigen::Vector3d mid = e.a + d * (0.5 * (e.t0 + e.t1));
  const Eigen::Matrix3d& r = camera_T_model.rotation;
  const Eigen::Vector2d d2 = projectDirection(mid, d);  // top to bottom for vertical edges
  Eigen::Vector2d up2 = Eigen::Vector2d(-d2.y(), d2.x());
  if (up2.dot(projectDirection(mid, r * config_.up_model)) < 0) up2 = -up2;
  // Faces the camera sees decide; when it sees none (an open model from behind), all do.
  const bool any_front = facesAllowEdge(edge, camera_T_model, e.a);
  LineSide side = LineSide::kNone;
  for (int i = 0; i < 2; ++i) {
    if (edge.face[i] == kNoFace) continue;
    if (any_front && (r * edge.normal[i]).dot(e.a) >= 0) continue;
    const Eigen::Vector2d in2 = projectDirection(mid, r * edge.inward[i]);
    LineSide s;
    if (edge.direction == EdgeDirection::kVertical) {
      s = cross2(d2, in2) < 0 ? LineSide::kLeft : LineSide::kRight;  // face on the image right: Left
    } else {
      s = in2.dot(up2) < 0 ? LineSide::kTop : LineSide::kBottom;  // face below the line: Top
    }
    side = mergeSides(side, s);
  }
  return side;
}

bool VisibleLines::testSample(const Eigen::Vector2d& s, double w, const ModelEdge& edge) const {
  // The four buffer pixels around the sample: the edge's own faces there prove it visible
  // (an edge sits exactly on their boundary, where a depth comparison is ill-conditioned).
  const int x0 = int(std::floor(s.x())), y0 = int(std::floor(s.y()));
  const float limit = float(w * (1.0 + config_.depth_tolerance));
  for (int dy = 0; dy < 2; ++dy) {
    const int y = std::min(std::max(y0 + dy, 0), depth_.height() - 1);
    for (int dx = 0; dx < 2; ++dx) {
      const int x = std::min(std::max(x0 + dx, 0), depth_.width() - 1);
      if (depth_.inverseDepth(x, y) <= limit || edge.touchesFace(depth_.face(x, y))) return true;
    }
  }
  return false;
}

Status VisibleLines::traceEdge(const EdgeInCamera& e, LineSide side, IVector<VisibleSegment>* out) const {
  const Eigen::Vector3d pa = e.a + (e.b - e.a) * e.t0, pb = e.a + (e.b - e.a) * e.t1;
  const Eigen::Vector2d sa = buffer_projection_.project(pa), sb = buffer_projection_.project(pb);
  const double wa = 1.0 / pa.z(), wb = 1.0 / pb.z();
  // One sample per buffer pixel; both end points always sampled.
  const int n = std::max(2, int(std::ceil((sb - sa).norm())) + 1);
  const double step = 1.0 / (n - 1);
  bool in_run = false;
  double run_start = 0;
  for (int k = 0; k < n; ++k) {
    const double s = k * step;
    const bool visible = testSample(sa + (sb - sa) * s, (1 - s) * wa + s * wb, *e.edge);
    if (visible && !in_run) run_start = k == 0 ? 0.0 : (k - 0.5) * step;
    if (!visible && in_run) {
      const Status st = emitPiece(e, run_start, (k - 0.5) * step, side, out);
      if (!ok(st)) return st;
    }
    in_run = visible;
  }
  return in_run ? emitPiece(e, run_start, 1.0, side, out) : Status::kOk;
}

Status VisibleLines::emitPiece(const EdgeInCamera& e, double sa, double sb, LineSide side,
                               IVector<VisibleSegment>* out) const {
  // Screen-space parameter s to the 3D parameter of the clipped edge (1/z is affine in s).
  const Eigen::Vector3d d = e.b - e.a;
  const double wa = 1.0 / (e.a + d * e.t0).z(), wb = 1.0 / (e.a + d * e.t1).z();
  VisibleSegment seg;
  const double s[2] = {sa, sb};
  for (int i = 0; i < 2; ++i) {
    const double u = s[i] * wb / ((1 - s[i]) * wa + s[i] * wb);
    const double t = e.t0 + u * (e.t1 - e.t0);
    seg.uv[i] = camera_.normalizedToPixel(((e.a + d * t).head<2>() / (e.a + d * t).z()).eval());
    seg.p_model[i] = e.edge->p_model[0] + (e.edge->p_model[1] - e.edge->p_model[0]) * t;
  }
  if ((seg.uv[1] - seg.uv[0]).norm() < config_.min_length_px) return Status::kOk;
  seg.edge = e.id;
  seg.direction = e.edge->direction;
  seg.side = side;
  return out->append(seg);
}

Status VisibleLines::compute(const SceneView& scene, const Pose& camera_T_model,
                             IVector<VisibleSegment>* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  out->clear();
  if (!initialized_) return Status::kInvalidArgument;
  if (!camera_T_model.isFinite()) return Status::kInvalidArgument;
  renderFaces(scene, camera_T_model);
  for (std::uint32_t i = 0; i < scene.edges.size(); ++i) {
    const ModelEdge& edge = scene.edges[i];
    EdgeInCamera e{&edge, i, camera_T_model.apply(edge.p_model[0]), camera_T_model.apply(edge.p_model[1]),
                   0,     1};
    if (!clipToFrustum(&e) || !facesAllowEdge(edge, camera_T_model, e.a)) continue;
    const Status s = traceEdge(e, imageSide(e, camera_T_model), out);
    if (!ok(s)) return s;
  }
  return Status::kOk;
}

}  // namespace mapfix
