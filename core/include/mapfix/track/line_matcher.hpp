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

// Clears `out` and fills it, ordered by image segment. kCapacityExceeded when `out` filled up.
Status matchLines(Span<const Segment2> model, Span<const Segment2> image, const LineMatchConfig& config,
                  IVector<LineMatch>& out);
// The same with a distance per model segment (its max with config.max_distance_px; ignored when
// the span is shorter than `model`): the tracker widens it by each line's map error.
Status matchLines(Span<const Segment2> model, Span<const Segment2> image, const LineMatchConfig& config,
                  Span<const double> model_max_distance_px, IVector<LineMatch>& out);

// Mean distance of `image`'s end points to the infinite line through `model`, or a negative
// value when the pair fails the angle or overlap test (exposed for tests and for hypotheses).
double segmentLineDistance(const Segment2& model, const Segment2& image, const LineMatchConfig& config);

}  // namespace mapfix
