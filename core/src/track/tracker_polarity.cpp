// The tracker's clutter refusal in matching: the nearest-edge filter and edge polarity (sizing,
// the per-frame signs, learning at accepted poses). Kept apart from tracker.cpp so that file stays
// the pipeline.
#include "mapfix/track/tracker.hpp"

namespace mapfix {
namespace {

// +1 when a visible piece runs along its model edge's direction p_model[0] -> p_model[1], else -1.
std::int8_t alongEdge(const VisibleSegment& v, const ModelEdge& e) {
  return (v.p_model[1] - v.p_model[0]).dot(e.p_model[1] - e.p_model[0]) >= 0.0 ? 1 : -1;
}

std::int8_t sign(double v) { return v >= 0.0 ? 1 : -1; }

}  // namespace

std::size_t Tracker::polarityArenaBytes(const TrackerConfig& c) {
  const std::size_t scratch = c.max_visible * sizeof(std::int32_t) + 64;
  if (!c.polarity.enabled) return scratch;
  return scratch + c.polarity.max_edges + std::size_t(c.features.segments.max_segments) + c.max_visible +
         c.max_matches * sizeof(LineMatch) + 4 * 64;
}

Status Tracker::initPolarity(Arena& arena) {
  nearest_of_model_ = arena.allocate<std::int32_t>(config_.max_visible);
  if (config_.polarity.enabled) {
    const Status s = polarity_.init(scene_.edges.size(), config_.polarity, arena);
    if (!ok(s)) return s;
    image_polarity_ = arena.allocate<std::int8_t>(std::size_t(config_.features.segments.max_segments));
    model_polarity_ = arena.allocate<std::int8_t>(config_.max_visible);
    learn_matches_.bind(arena.allocate<LineMatch>(config_.max_matches));
  }
  return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
}

// This frame's signs: each extracted segment's in the image, each visible segment's as its
// model edge learned it (turned to the piece's direction).
void Tracker::framePolarities(ConstImageU8 image) {
  if (!config_.polarity.enabled) return;
  for (std::size_t i = 0; i < image_2d_.size(); ++i)
    image_polarity_[i] = segmentPolarity(image, image_2d_[i], config_.polarity);
  for (std::size_t i = 0; i < visible_.size(); ++i) {
    const VisibleSegment& v = visible_[i];
    model_polarity_[i] = v.edge < scene_.edges.size()
                             ? std::int8_t(polarity_.known(v.edge) * alongEdge(v, scene_.edges[v.edge]))
                             : 0;
  }
}

MatchPolarity Tracker::matchPolarity() const {
  if (!config_.polarity.enabled) return MatchPolarity();
  return MatchPolarity{Span<const std::int8_t>(model_polarity_.data(), visible_.size()),
                       Span<const std::int8_t>(image_polarity_.data(), image_2d_.size())};
}

// At an accepted pose (the model projected there): each model line's nearest segment within the
// finest pass distance or polarity.learn_distance_px (and its map-error distance) gives one observation of
// its sign, unless a segment of the opposite sign is as near too (a clutter edge beside it: which one is the
// line's is not known). Matched without the signs, so a sign learned from clutter can be unlearned.
void Tracker::learnPolarities(const Pose& camera_T_model) {
  if (!config_.polarity.enabled) return;
  LineMatchConfig match = config_.match;
  match.max_distance_px = config_.polarity.learn_distance_px > 0.0 ? config_.polarity.learn_distance_px
                                                                   : config_.pass_distance_px[2];
  (void)matchLines(model_2d_.span(), image_2d_.span(), match, mapMatchDistances(camera_T_model),
                   learn_matches_);
  if (!ok(nearestMatchOfModel(learn_matches_.span(), nearest_of_model_))) return;
  // The sign of each match along its model segment's direction; an opposite one (both
  // known) marks the model ambiguous.
  const auto observed = [&](const LineMatch& m) {
    const Segment2& ms = model_2d_[m.model];
    const Segment2& is = image_2d_[m.image];
    return std::int8_t(image_polarity_[m.image] * sign((ms.b - ms.a).dot(is.b - is.a)));
  };
  for (const LineMatch& m : learn_matches_) {
    const std::int32_t nearest = nearest_of_model_[m.model];
    if (nearest < 0) continue;
    const int a = observed(m), b = observed(learn_matches_[std::size_t(nearest)]);
    if (a * b < 0) nearest_of_model_[m.model] = -1;
  }
  for (std::size_t k = 0; k < learn_matches_.size(); ++k) {
    const LineMatch& m = learn_matches_[k];
    if (nearest_of_model_[m.model] != std::int32_t(k)) continue;
    const VisibleSegment& v = visible_[m.model];
    if (v.edge < scene_.edges.size())
      polarity_.learn(v.edge, std::int8_t(observed(m) * alongEdge(v, scene_.edges[v.edge])));
  }
}

void Tracker::keepNearest() {
  if (config_.match_nearest_edge_px <= 0.0) return;
  (void)keepNearestEdges(image_2d_.span(), config_.match_nearest_edge_px, nearest_of_model_, matches_);
}

}  // namespace mapfix
