#pragma once
// Which projected model line each extracted image segment shows, under a pose hypothesis.
//
// An image segment may belong to a projected model segment when it is nearly parallel to it,
// both of its end points lie close to the model line, and most of it overlaps the model segment
// along the line. Among the candidates the nearest wins. Each image segment gets at most one
// model line; a model line may collect several image segments (edges break into pieces). The
// tracker runs this several times with shrinking distances as its pose estimate improves.
#include <cstdint>

#include <Eigen/Core>

#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"

namespace mapfix {

struct LineMatchConfig {
  double max_distance_px = 12.0;     // end points' distance to the model line
  double max_angle_rad = 0.1047;     // 6 degrees
  double min_overlap = 0.6;          // share of the image segment inside the model segment...
  double overlap_margin_px = 4.0;    // ...extended by this at both ends
  double min_model_length_px = 12.0;
  double min_image_length_px = 10.0;
};

// A 2D line segment in pixels, whichever stage it came from.
struct Segment2 {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
};

struct LineMatch {
  std::uint32_t model = 0;  // index into the model segments
  std::uint32_t image = 0;  // index into the image segments
  double distance_px = 0;   // mean distance of the image segment's end points to the model line
};

// Optional contrast signs (edge_polarity.hpp): +1 when the side left of a segment's a->b (the
// normal (-d.y, d.x), image axes) is brighter, -1 when darker, 0 unknown. A pair whose signs are
// both known and disagree (after turning the image segment's sign to the model segment's
// direction) is refused, so a door leaf's edge beside its frame's loses to the frame's own.
// Spans shorter than their segments are ignored.
struct MatchPolarity {
  Span<const std::int8_t> model;
  Span<const std::int8_t> image;
};

// Clears `out` and fills it, ordered by image segment. kCapacityExceeded when `out` filled up.
Status matchLines(Span<const Segment2> model, Span<const Segment2> image, const LineMatchConfig& config,
                  IVector<LineMatch>& out);
// The same with a distance per model segment (its max with config.max_distance_px; ignored when
// the span is shorter than `model`): the tracker widens it by each line's map error.
Status matchLines(Span<const Segment2> model, Span<const Segment2> image, const LineMatchConfig& config,
                  Span<const double> model_max_distance_px, IVector<LineMatch>& out);
// The same with polarities.
Status matchLines(Span<const Segment2> model, Span<const Segment2> image, const LineMatchConfig& config,
                  Span<const double> model_max_distance_px, const MatchPolarity& polarity,
                  IVector<LineMatch>& out);

// The nearest-edge filter: of the image segments matched to one model segment, keeps the nearest
// (smallest distance_px) and those whose end points both lie within tolerance_px of the line
// through it: the pieces of one broken edge stay, a parallel clutter edge a few pixels beside
// it (a door leaf, a cabinet beside a door frame) goes. `nearest_of_model` is scratch, one entry
// per model segment (kInvalidArgument when a match's model index does not fit); the order of
// `matches` is kept.
Status keepNearestEdges(Span<const Segment2> image, double tolerance_px, Span<std::int32_t> nearest_of_model,
                        IVector<LineMatch>& matches);
// Fills nearest_of_model[m] with the index in `matches` of model segment m's nearest match, -1
// where it has none (entries past the largest model index matched are cleared too).
Status nearestMatchOfModel(Span<const LineMatch> matches, Span<std::int32_t> nearest_of_model);

// Mean distance of `image`'s end points to the infinite line through `model`, or a negative
// value when the pair fails the angle or overlap test (exposed for tests and for hypotheses).
double segmentLineDistance(const Segment2& model, const Segment2& image, const LineMatchConfig& config);

}  // namespace mapfix
