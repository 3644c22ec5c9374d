#pragma once
// Plumb-line scan: long, faint world-vertical edges found by a 1-D accumulation of image gradient
// over the azimuth around the camera (the AHRS gravity gives the vertical vanishing point, so
// every world-vertical line of a frame is an image line through that point, one per azimuth).
//
// Why: a generic detector (Canny hysteresis, chains, Douglas-Peucker, then the vertical-line
// extractor's min_segment_px) loses a low-contrast wall corner or pillar edge whose pixels only
// now and then pass the high threshold, or whose chain is broken by texture into pieces shorter
// than min_segment_px. Summed along the whole line, the same weak step stands out: each pixel's
// gradient component across the plumb line through it is added to that line's azimuth bin (one
// bin per polarity, so the two sides of a thin stripe do not cancel). Peaks are then walked
// along their image line for the runs where the step holds, and each run is a LineSegment for the
// vertical-line extractor (vertical_lines.hpp), which joins it with the Canny pieces of the same
// line, classifies it by its arms and applies its length test.
//
// Usage: init() once with an arena, then scan() per frame; nothing is allocated after init().
// Arithmetic: double, + - * / and sqrt only (no transcendental functions).
#include <cstdint>

#include <Eigen/Core>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/base/image_view.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/image/segments.hpp"

namespace mapfix {

struct PlumbScanConfig {
  double bin_px = 1.0;           // azimuth bin width, in pixels at the image centre (tan-azimuth x fx)
  int min_step = 6;              // grey-level difference across a pixel (x+1 minus x-1) that counts
  double min_alignment = 0.9;    // |cos| of the pixel's gradient with the plumb line's normal
  double min_score_px = 25.0;    // a peak's aligned pixels (weighted by step / min_step), at least
  double min_length_px = 30.0;   // runs shorter than this (image) are not emitted
  double max_gap_px = 8.0;       // a run continues over this many rows without the step
  std::uint32_t max_bins = 4096;
  std::uint32_t max_segments = 96;  // per frame, strongest peaks first
};

class PlumbLineScanner {
 public:
  static std::size_t arenaBytes(const PlumbScanConfig& config);
  [[nodiscard]] Status init(const PlumbScanConfig& config, const Intrinsics& intrinsics, Arena* arena);
  // Appends the frame's plumb segments to `out` (pixels, top to bottom). kInvalidArgument for a
  // frame of another size or a camera looking (almost) straight up or down; kCapacityExceeded when
  // `out` filled up (what fits is kept).
  [[nodiscard]] Status scan(ConstImageU8 image, const Camera& camera, const Eigen::Matrix3d& camera_R_level,
                            IVector<LineSegment>* out);

 private:
  struct Geometry;
  struct Run {  // consecutive rows (gaps up to max_gap_px) with the step
    int first = 0, last = 0, on = 0;
    Eigen::Vector2d first_px = Eigen::Vector2d::Zero(), last_px = Eigen::Vector2d::Zero();
    LineMoments moments;
  };
  void accumulate(ConstImageU8 image, const Geometry& g);
  int findPeaks();
  double acrossStep(ConstImageU8 image, const Geometry& g, int x, int y, double sign) const;
  bool rowEdge(ConstImageU8 image, const Geometry& g, double x, int y, double sign, double* x_edge) const;
  bool emitRun(const Run& run, IVector<LineSegment>* out) const;
  Status walkPeaks(ConstImageU8 image, const Geometry& g, int peaks, IVector<LineSegment>* out) const;

  PlumbScanConfig config_;
  Intrinsics intrinsics_;
  std::uint32_t bins_ = 0;
  Span<float> score_;           // 2 x bins_: bright-right polarity, then bright-left
  Span<std::uint32_t> peaks_;   // bin index + polarity x bins_, strongest first
};

}  // namespace mapfix
