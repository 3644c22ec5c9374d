#pragma once
// Line-to-line space resection (seed section 6.5.2.3): observed image lines against known 3D
// lines. The seed's residual is the image line's slope and intercept (eq. 6.8-6.10), which needs
// the inverse form for vertical image lines (eq. 6.11). Here the residuals are the signed pixel
// distances of the projected model segment's two end points to the observed line: zero exactly
// when the projected 3D line is the image line (the same two conditions), with no special case.
// Lens distortion is not modelled (a projected straight line is no longer straight): give the
// lines in undistorted pixels, as the seed does.
#include <Eigen/Core>
#include <cstddef>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/line3.hpp"
#include "mapfix/resection/types.hpp"

namespace mapfix {

struct LineObservation {
  Line3 line_model;
  double t0 = 0.0, t1 = 1.0;  // the model segment: its end points line_model.point(t0), point(t1)
  // a u + b v + c = 0 with a^2 + b^2 = 1 (imageLineThrough), undistorted pixels.
  Eigen::Vector3d image_line = Eigen::Vector3d::Zero();
  // Standard deviation of the line's distance at the two end points (from the line fit), pixels.
  double sigma_px = 1.0;
};

class L2lResection {
 public:
  // Carves the per-line scratch (the model end points, computed once per solve) from the arena.
  Status init(Arena& arena, std::size_t max_lines, const ResectionOptions& options = ResectionOptions());
  const ResectionOptions& options() const { return options_; }

  // Needs >= 3 lines, not all parallel in 3D; only fx, fy, cx, cy of the camera are used.
  ResectionResult solve(const Camera& camera, Span<const LineObservation> lines, const Pose& initial);

  struct Segment {  // public for the arena's trivially-destructible check only
    double p0[3], p1[3];
  };

 private:
  Span<Segment> segments_;
  ResectionOptions options_;
  bool initialized_ = false;
};

}  // namespace mapfix
