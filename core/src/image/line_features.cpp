#include "mapfix/image/line_features.hpp"

#include <cmath>

namespace mapfix {
namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// The Bresenham walk of checkEdgeLine from a to b, adding the sub-pixel point of each edge pixel it meets
// to *m: the features' support check and their line fit in one walk.
LineSupport walkWithMoments(const EdgeDetector& detector, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                            int end_margin, LineMoments* m) {
  const ImageView<const std::uint8_t> edges = detector.edgeMap();
  const EdgePointReader reader(detector);
  return walkEdgeLine(edges, roundToPixel(a.x(), edges.width), roundToPixel(a.y(), edges.height),
                      roundToPixel(b.x(), edges.width), roundToPixel(b.y(), edges.height), end_margin,
                      [&](int px, int py) {
                        std::int64_t xq, yq;
                        reader.pointQ8(px, py, &xq, &yq);
                        m->add(xq, yq);
                      });
}

}  // namespace

const char* lineFeatureKindName(LineFeatureKind kind) {
  switch (kind) {
    case LineFeatureKind::kLeftVertical: return "left-vertical";
    case LineFeatureKind::kRightVertical: return "right-vertical";
    case LineFeatureKind::kTopHorizontal: return "top-horizontal";
    case LineFeatureKind::kBottomHorizontal: return "bottom-horizontal";
  }
  return "?";
}

LineMoments edgeMomentsAlong(const EdgeDetector& detector, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                             int end_margin) {
  LineMoments m;
  (void)walkWithMoments(detector, a, b, end_margin, &m);
  return m;
}

std::size_t LineFeatureExtractor::requiredBytes(const LineFeatureConfig& c, int width, int height) {
  return EdgeDetector::requiredBytes(width, height) + SegmentExtractor::requiredBytes(c.segments, width, height) +
         CornerDetector::requiredBytes(c.corners, c.segments.max_segments, width, height) +
         std::size_t(c.segments.max_segments) * sizeof(LineSegment) +
         std::size_t(c.corners.max_corners) * (sizeof(Corner) + sizeof(std::int32_t)) +
         std::size_t(c.features.max_features) * sizeof(LineFeature) + 320;
}

Status LineFeatureExtractor::init(const LineFeatureConfig& config, int width, int height, Arena& arena) {
  if (config.features.max_features <= 0 || !(config.features.max_slope_tan >= 0.0)) return Status::kInvalidArgument;
  Status s = edges_.init(config.canny, width, height, arena);
  if (ok(s)) s = segmenter_.init(config.segments, width, height, arena);
  if (ok(s)) s = corner_detector_.init(config.corners, config.segments.max_segments, width, height, arena);
  if (!ok(s)) return s;
  Span<LineSegment> segments = arena.allocate<LineSegment>(std::size_t(config.segments.max_segments));
  Span<Corner> corners = arena.allocate<Corner>(std::size_t(config.corners.max_corners));
  Span<LineFeature> features = arena.allocate<LineFeature>(std::size_t(config.features.max_features));
  by_type_ = arena.allocate<std::int32_t>(std::size_t(config.corners.max_corners));
  if (segments.empty() || corners.empty() || features.empty() || by_type_.empty()) return Status::kCapacityExceeded;
  segments_.bind(segments);
  corners_.bind(corners);
  features_.bind(features);
  config_ = config;
  return Status::kOk;
}

// Cheapest test first, as the seed orders them: corner order along the axis, slope, then the
// edge-pixel checks on the image.
bool LineFeatureExtractor::testPair(std::int32_t first, std::int32_t second, LineFeatureKind kind,
                                    const VerticalReference& vertical, LineFeature* out) const {
  const Eigen::Vector2d& p0 = corners_[std::size_t(first)].point;
  const Eigen::Vector2d& p1 = corners_[std::size_t(second)].point;
  const Eigen::Vector2d d = p1 - p0, mid = 0.5 * (p0 + p1);
  const Eigen::Vector2d axis = isVertical(kind) ? vertical.down(mid) : vertical.right(mid);
  const double along = d.dot(axis);
  if (!(along > 0.0)) return false;
  if (std::abs(cross2(d, axis)) > config_.features.max_slope_tan * along) return false;
  const LineCheckConfig& check = config_.features.check;
  if (!checkEdgeLinePoints(edges_.edgeMap(), p0, p1, check)) return false;
  LineMoments moments;
  if (!supportPasses(walkWithMoments(edges_, p0, p1, check.end_margin_px, &moments), check)) return false;
  const LineFit fit = fitLine(moments);
  if (!fit.valid) return false;
  out->kind = kind;
  out->p0 = p0;
  out->p1 = p1;
  out->direction = fit.direction.dot(d) >= 0.0 ? fit.direction : Eigen::Vector2d(-fit.direction);
  out->sigma_px = fit.sigma_px;
  out->corner[0] = first;
  out->corner[1] = second;
  out->support = int(moments.n);
  return true;
}

Status LineFeatureExtractor::pairCorners(const VerticalReference& vertical) {
  struct Combination {
    CornerType first, second;
    LineFeatureKind kind;
  };
  static constexpr Combination kCombinations[4] = {
      {CornerType::kTopLeft, CornerType::kBottomLeft, LineFeatureKind::kLeftVertical},
      {CornerType::kTopRight, CornerType::kBottomRight, LineFeatureKind::kRightVertical},
      {CornerType::kTopLeft, CornerType::kTopRight, LineFeatureKind::kTopHorizontal},
      {CornerType::kBottomLeft, CornerType::kBottomRight, LineFeatureKind::kBottomHorizontal}};
  // Corner indices grouped by type (a counting sort, ascending within a type): the pairs come in the
  // same order as a scan of all corners for each type would give, without testing every corner's type.
  for (std::size_t& b : type_begin_) b = 0;
  for (const Corner& c : corners_) ++type_begin_[int(c.type) + 1];
  for (int t = 0; t < 4; ++t) type_begin_[t + 1] += type_begin_[t];
  std::size_t fill[4] = {type_begin_[0], type_begin_[1], type_begin_[2], type_begin_[3]};
  for (std::size_t i = 0; i < corners_.size(); ++i) by_type_[fill[int(corners_[i].type)]++] = std::int32_t(i);
  for (const Combination& combo : kCombinations) {
    const int first = int(combo.first), second = int(combo.second);
    for (std::size_t a = type_begin_[first]; a < type_begin_[first + 1]; ++a) {
      for (std::size_t b = type_begin_[second]; b < type_begin_[second + 1]; ++b) {
        LineFeature f;
        if (!testPair(by_type_[a], by_type_[b], combo.kind, vertical, &f)) continue;
        if (features_.size() >= std::size_t(config_.features.max_features) || !features_.push_back(f))
          return Status::kCapacityExceeded;
      }
    }
  }
  return Status::kOk;
}

Status LineFeatureExtractor::extract(ConstImageU8 image, const VerticalReference& vertical) {
  segments_.clear();
  corners_.clear();
  features_.clear();
  Status s = edges_.detect(image);
  if (!ok(s)) return s;
  const Status segmented = segmenter_.extract(edges_, segments_);
  const Status cornered = corner_detector_.detect(segments_, vertical, corners_);
  const Status paired = pairCorners(vertical);
  if (!ok(segmented)) return segmented;
  return ok(cornered) ? paired : cornered;
}

}  // namespace mapfix
