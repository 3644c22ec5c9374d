#include "mapfix/track/line_matcher.hpp"

#include <algorithm>
#include <cmath>

namespace mapfix {
namespace {

// The distance with the angle test's sine given: matchLines calls this for every model/image pair, and
// recomputing std::sin there was more than half of its time on outdoor frames.
double segmentLineDistance(const Segment2& model, const Segment2& image, const LineMatchConfig& config,
                           double sin_max_angle) {
  const Eigen::Vector2d m = model.b - model.a;
  const double model_len = m.norm();
  const Eigen::Vector2d d = image.b - image.a;
  const double image_len = d.norm();
  if (model_len < config.min_model_length_px || image_len < config.min_image_length_px) return -1.0;
  const Eigen::Vector2d u = m / model_len;
  // |sin| of the angle between the two directions, sign-free: segments have no orientation here.
  if (std::abs(u.x() * d.y() - u.y() * d.x()) > sin_max_angle * image_len) return -1.0;
  const Eigen::Vector2d n(-u.y(), u.x());
  const double d0 = std::abs(n.dot(image.a - model.a));
  const double d1 = std::abs(n.dot(image.b - model.a));
  if (d0 > config.max_distance_px || d1 > config.max_distance_px) return -1.0;
  const double s0 = u.dot(image.a - model.a), s1 = u.dot(image.b - model.a);
  const double lo = std::max(std::min(s0, s1), -config.overlap_margin_px);
  const double hi = std::min(std::max(s0, s1), model_len + config.overlap_margin_px);
  if (hi - lo < config.min_overlap * std::abs(s1 - s0)) return -1.0;
  return 0.5 * (d0 + d1);
}

// Signs known on both sides and opposite, once the image segment's sign is turned to the model
// segment's direction (a segment's normal flips with its direction).
bool polarityRefuses(const MatchPolarity& p, const Segment2& model, const Segment2& image, std::uint32_t m,
                     std::uint32_t i) {
  if (m >= p.model.size() || i >= p.image.size() || p.model[m] == 0 || p.image[i] == 0) return false;
  const double along = (model.b - model.a).dot(image.b - image.a);
  return (along >= 0.0 ? p.image[i] : -p.image[i]) != p.model[m];
}

// Largest distance of `s`'s end points to the infinite line through `line`.
double endPointOffset(const Segment2& line, const Segment2& s) {
  const Eigen::Vector2d d = line.b - line.a;
  const double len = d.norm();
  if (len <= 0.0) return 0.0;
  const Eigen::Vector2d n(-d.y() / len, d.x() / len);
  return std::max(std::abs(n.dot(s.a - line.a)), std::abs(n.dot(s.b - line.a)));
}

}  // namespace

double segmentLineDistance(const Segment2& model, const Segment2& image, const LineMatchConfig& config) {
  return segmentLineDistance(model, image, config, std::sin(config.max_angle_rad));
}

Status matchLines(Span<const Segment2> model, Span<const Segment2> image, const LineMatchConfig& config,
                  IVector<LineMatch>& out) {
  return matchLines(model, image, config, Span<const double>(), out);
}

Status matchLines(Span<const Segment2> model, Span<const Segment2> image, const LineMatchConfig& config,
                  Span<const double> model_max_distance_px, IVector<LineMatch>& out) {
  return matchLines(model, image, config, model_max_distance_px, MatchPolarity(), out);
}

Status matchLines(Span<const Segment2> model, Span<const Segment2> image, const LineMatchConfig& config,
                  Span<const double> model_max_distance_px, const MatchPolarity& polarity,
                  IVector<LineMatch>& out) {
  out.clear();
  LineMatchConfig c = config;
  const bool per_model = model_max_distance_px.size() >= model.size();
  const double sin_max_angle = std::sin(config.max_angle_rad);
  for (std::uint32_t i = 0; i < image.size(); ++i) {
    LineMatch best;
    best.distance_px = -1.0;
    for (std::uint32_t m = 0; m < model.size(); ++m) {
      if (per_model) c.max_distance_px = std::max(config.max_distance_px, model_max_distance_px[m]);
      const double dist = segmentLineDistance(model[m], image[i], c, sin_max_angle);
      if (dist >= 0.0 && (best.distance_px < 0.0 || dist < best.distance_px) &&
          !polarityRefuses(polarity, model[m], image[i], m, i)) {
        best.model = m;
        best.distance_px = dist;
      }
    }
    if (best.distance_px < 0.0) continue;
    best.image = i;
    if (!out.push_back(best)) return Status::kCapacityExceeded;
  }
  return Status::kOk;
}

Status nearestMatchOfModel(Span<const LineMatch> matches, Span<std::int32_t> nearest_of_model) {
  std::uint32_t used = 0;
  for (const LineMatch& m : matches) {
    if (m.model >= nearest_of_model.size()) return Status::kInvalidArgument;
    used = std::max(used, m.model + 1);
  }
  std::fill(nearest_of_model.begin(), nearest_of_model.begin() + used, -1);
  for (std::size_t k = 0; k < matches.size(); ++k) {
    std::int32_t& best = nearest_of_model[matches[k].model];
    if (best < 0 || matches[k].distance_px < matches[std::size_t(best)].distance_px) best = std::int32_t(k);
  }
  return Status::kOk;
}

Status keepNearestEdges(Span<const Segment2> image, double tolerance_px, Span<std::int32_t> nearest_of_model,
                        IVector<LineMatch>& matches) {
  const Status s = nearestMatchOfModel(matches.span(), nearest_of_model);
  if (!ok(s)) return s;
  // The nearest match of each model as its image segment's index: the compaction below moves the
  // matches (an image segment has one match at most, so the index names it).
  for (const LineMatch& m : matches) {
    if (m.image >= image.size()) return Status::kInvalidArgument;
    std::int32_t& nearest = nearest_of_model[m.model];
    if (nearest >= 0 && &matches[std::size_t(nearest)] == &m) nearest = -2 - std::int32_t(m.image);
  }
  std::size_t kept = 0;
  for (std::size_t k = 0; k < matches.size(); ++k) {
    const LineMatch m = matches[k];
    const std::uint32_t nearest_image = std::uint32_t(-2 - nearest_of_model[m.model]);
    if (m.image == nearest_image || endPointOffset(image[nearest_image], image[m.image]) <= tolerance_px) {
      matches[kept++] = m;
    }
  }
  return matches.resize(kept) ? Status::kOk : Status::kCapacityExceeded;
}

}  // namespace mapfix
