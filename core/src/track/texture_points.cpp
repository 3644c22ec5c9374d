#include "mapfix/track/texture_points.hpp"

#include <algorithm>
#include <cmath>

namespace mapfix {

namespace {

constexpr int kScoreBlockRadius = 1;  // Shi-Tomasi block 3 x 3, the Sobel 3 x 3 around each
constexpr int kScoreStride = 2;       // score every other pixel: any textured window tracks

int cellCount(int size, double cell_px) { return std::max(1, int(std::ceil(size / cell_px))); }

int bufferSize(int image_size, double scale) { return std::max(1, int(std::lround(image_size * scale))); }

int roundToInt(double v) { return int(std::floor(v + 0.5)); }  // std::lround is a libm call

// The depth-buffer pixel under an image pixel (the buffer is an undistorted pinhole image).
bool bufferPixel(const Camera& camera, const BufferProjection& projection, const DepthBuffer& depth,
                 const Eigen::Vector2d& uv, int* bx, int* by) {
  const Intrinsics& k = camera.intrinsics();
  const Eigen::Vector2d n = k.distortion.isZero() ? Eigen::Vector2d((uv.x() - k.cx) / k.fx, (uv.y() - k.cy) / k.fy)
                                                  : camera.pixelToNormalized(uv);
  *bx = roundToInt(projection.fx * n.x() + projection.cx);
  *by = roundToInt(projection.fy * n.y() + projection.cy);
  return *bx >= 0 && *by >= 0 && *bx < depth.width() && *by < depth.height();
}

}  // namespace

std::size_t TexturePoints::arenaBytes(const TexturePointsConfig& c, const Intrinsics& k,
                                      const VisibleLinesConfig& visible) {
  const std::size_t cells =
      std::size_t(cellCount(k.width, c.min_distance_px)) * std::size_t(cellCount(k.height, c.min_distance_px));
  const std::size_t buffer =
      std::size_t(bufferSize(k.width, visible.depth_scale)) * std::size_t(bufferSize(k.height, visible.depth_scale));
  return KltTracker::requiredBytes(c.klt, k.width, k.height) +
         std::size_t(std::max(c.max_points, 0)) * (sizeof(TexturePoint) + sizeof(PointObservation)) +
         cells * (sizeof(Cell) + sizeof(std::uint32_t)) + buffer + 8 * 64;
}

Status TexturePoints::init(const TexturePointsConfig& c, const Camera& camera, const VisibleLinesConfig& visible,
                           Arena& arena) {
  initialized_ = false;
  const Intrinsics& k = camera.intrinsics();
  if (!k.isValid() || c.max_points < 1 || c.min_points > c.max_points || !(c.min_distance_px >= 1.0) ||
      !(c.sigma_px > 0.0)) {
    return Status::kInvalidArgument;
  }
  config_ = c;
  camera_ = camera;
  const Status s = klt_.init(c.klt, k.width, k.height, arena);
  if (!ok(s)) return s;
  points_.bind(arena.allocate<TexturePoint>(std::size_t(c.max_points)));
  observations_.bind(arena.allocate<PointObservation>(std::size_t(c.max_points)));
  cells_x_ = cellCount(k.width, c.min_distance_px);
  cells_y_ = cellCount(k.height, c.min_distance_px);
  const std::size_t cells = std::size_t(cells_x_) * std::size_t(cells_y_);
  cells_ = arena.allocate<Cell>(cells);
  order_ = arena.allocate<std::uint32_t>(cells);
  interior_ = arena.allocate<std::uint8_t>(std::size_t(bufferSize(k.width, visible.depth_scale)) *
                                           std::size_t(bufferSize(k.height, visible.depth_scale)));
  if (arena.failed()) return Status::kCapacityExceeded;
  initialized_ = true;
  return Status::kOk;
}

// Below min_points, and below 80 % of what the last selection reached: a scene whose texture
// gives fewer corners than min_points would otherwise be searched again on every frame.
bool TexturePoints::needsSelection() const {
  const int n = int(points_.size());
  return n < config_.min_points && (n == 0 || 5 * n < 4 * selected_count_);
}

void TexturePoints::reset() {
  selected_count_ = 0;
  points_.clear();
  observations_.clear();
}

void TexturePoints::rebuildObservations() {
  observations_.clear();
  for (const TexturePoint& p : points_) {
    PointObservation o;
    o.p_model = p.p_model;
    o.uv_px = p.uv;
    o.sigma_px = config_.sigma_px;
    (void)observations_.push_back(o);
  }
}

void TexturePoints::track(ConstImageU8 image, const Pose& predicted, bool use_prediction,
                          const VisibleLines& visible, const SceneView& scene) {
  if (!initialized_) return;
  klt_.setFrame(image);
  const DepthBuffer& depth = visible.depthBuffer();
  const BufferProjection& projection = visible.bufferProjection();
  const double min_cos = std::cos(config_.max_face_angle_rad);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    TexturePoint p = points_[i];
    const Eigen::Vector3d p_camera = predicted.apply(p.p_model);
    if (!(p_camera.z() > 1e-6)) continue;
    // Hidden or turned away at the prediction: its face is not what the pixel will show.
    const Eigen::Vector2d b = projection.project(p_camera);
    const int bx = roundToInt(b.x()), by = roundToInt(b.y());
    if (bx < 0 || by < 0 || bx >= depth.width() || by >= depth.height() || depth.face(bx, by) != p.face) continue;
    const Eigen::Vector3d normal_camera = predicted.rotation * scene.faces[p.face].normal;
    if (std::abs(normal_camera.dot(p_camera.normalized())) < min_cos) continue;
    Eigen::Vector2d guess = p.uv;
    if (use_prediction && !camera_.project(p_camera, &guess)) continue;
    KltTrack t;
    if (!klt_.track(p.uv, guess, &t)) continue;
    p.uv = t.uv;
    points_[kept++] = p;
  }
  (void)points_.resize(kept);
  rebuildObservations();
}

int TexturePoints::prune(const Pose& accepted) {
  std::size_t kept = 0;
  const double limit_sq = config_.max_residual_px * config_.max_residual_px;
  for (const TexturePoint& p : points_) {
    Eigen::Vector2d uv;
    if (!camera_.project(accepted.apply(p.p_model), &uv) || (uv - p.uv).squaredNorm() > limit_sq) continue;
    points_[kept++] = p;
  }
  const int dropped = int(points_.size() - kept);
  (void)points_.resize(kept);
  rebuildObservations();
  return dropped;
}

// A buffer pixel is inside a face when every pixel within the margin shows the same face
// (memoised: the selection asks about neighbouring pixels many times).
bool TexturePoints::interior(const DepthBuffer& depth, int bx, int by) {
  std::uint8_t& memo = interior_[std::size_t(by) * std::size_t(depth.width()) + std::size_t(bx)];
  if (memo != 0) return memo == 1;
  const std::uint32_t face = depth.face(bx, by);
  const double scale = double(depth.width()) / camera_.intrinsics().width;
  const int r = std::max(1, int(std::ceil(config_.edge_margin_px * scale)));
  bool inside = face != kNoFace && bx >= r && by >= r && bx + r < depth.width() && by + r < depth.height();
  for (int y = by - r; inside && y <= by + r; ++y) {
    for (int x = bx - r; inside && x <= bx + r; ++x) inside = depth.face(x, y) == face;
  }
  memo = inside ? 1 : 2;
  return inside;
}

// The point where the pixel's ray meets the face's plane at `pose`; false when the ray misses it
// in front of the camera or meets it more obliquely than max_face_angle_rad.
bool TexturePoints::lift(const Pose& pose, const SceneView& scene, const Eigen::Vector2d& uv, std::uint32_t face,
                         Eigen::Vector3d* p_model) const {
  if (face >= scene.faces.size()) return false;
  const Face& f = scene.faces[face];
  const Eigen::Vector3d origin = pose.originOfInverse();
  const Eigen::Vector3d ray = (pose.rotation.transpose() * camera_.unproject(uv)).normalized();
  const double along = f.normal.dot(ray);
  if (std::abs(along) < std::cos(config_.max_face_angle_rad)) return false;
  const double s = (f.offset - f.normal.dot(origin)) / along;
  if (!(s > 0.0)) return false;
  *p_model = origin + s * ray;
  return true;
}

// The best Shi-Tomasi score of each grid cell over the pixels inside a face; cells that hold a
// live point stay empty.
void TexturePoints::scoreCells(const DepthBuffer& depth, const BufferProjection& projection) {
  for (Cell& c : cells_) c = Cell{-1.0f, 0, 0};
  std::fill(interior_.begin(), interior_.end(), std::uint8_t(0));
  const double cell = config_.min_distance_px;
  for (const TexturePoint& p : points_) {
    const int cx = int(p.uv.x() / cell), cy = int(p.uv.y() / cell);
    if (cx >= 0 && cy >= 0 && cx < cells_x_ && cy < cells_y_) cells_[std::size_t(cy * cells_x_ + cx)].score = -2.0f;
  }
  const ConstImageU8 image = klt_.current().level(0);
  const int border = std::max(kScoreBlockRadius + 2, config_.klt.window_radius + 1);
  for (int y = border; y < image.height - border; y += kScoreStride) {
    for (int x = border; x < image.width - border; x += kScoreStride) {
      Cell& c = cells_[std::size_t(int(y / cell) * cells_x_ + int(x / cell))];
      if (c.score < -1.5f) continue;
      int bx = 0, by = 0;
      if (!bufferPixel(camera_, projection, depth, Eigen::Vector2d(x, y), &bx, &by) || !interior(depth, bx, by)) {
        continue;
      }
      const float score = shiTomasiScore(image, x, y, kScoreBlockRadius);
      if (score > c.score) c = Cell{score, std::int16_t(x), std::int16_t(y)};
    }
  }
}

int TexturePoints::select(const Pose& pose, const VisibleLines& visible, const SceneView& scene) {
  if (!initialized_ || points_.full()) return 0;
  const DepthBuffer& depth = visible.depthBuffer();
  const BufferProjection& projection = visible.bufferProjection();
  scoreCells(depth, projection);
  float best = 0.0f;
  std::size_t candidates = 0;
  for (std::uint32_t i = 0; i < cells_.size(); ++i) {
    if (cells_[i].score < float(config_.min_score)) continue;
    best = std::max(best, cells_[i].score);
    order_[candidates++] = i;
  }
  const auto better = [&](std::uint32_t a, std::uint32_t b) { return cells_[a].score > cells_[b].score; };
  std::sort(order_.begin(), order_.begin() + candidates, better);
  int added = 0;
  for (std::size_t i = 0; i < candidates && !points_.full(); ++i) {
    const Cell& c = cells_[order_[i]];
    if (c.score < float(config_.quality) * best) break;
    TexturePoint p;
    p.uv = Eigen::Vector2d(c.x, c.y);
    int bx = 0, by = 0;
    if (!bufferPixel(camera_, projection, depth, p.uv, &bx, &by)) continue;
    p.face = depth.face(bx, by);
    if (!lift(pose, scene, p.uv, p.face, &p.p_model)) continue;
    (void)points_.push_back(p);
    ++added;
  }
  selected_count_ = int(points_.size());
  rebuildObservations();
  return added;
}

}  // namespace mapfix
