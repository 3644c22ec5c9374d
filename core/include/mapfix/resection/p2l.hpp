#pragma once
// Point-to-line space resection (seed section 6.5.2.2, Meierhold et al. 2008): image points that
// lie somewhere on known 3D lines. Unknowns: the 6 pose parameters plus one line parameter t per
// image point (eq. 6.6: the model point is line.point(t)). Each point's t couples only to the pose,
// so the t's are eliminated by a Schur complement: every iteration costs O(points) and solves one
// 6x6 system. The estimated model points are returned (the seed's check points and P2P input).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/line3.hpp"
#include "mapfix/resection/p2p.hpp"
#include "mapfix/resection/types.hpp"

namespace mapfix {

struct LinePointObservation {
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  // distorted (raw) pixel
  std::uint32_t line = 0;                            // index into the solve's lines
  double sigma_px = 1.0;
};

// Per point: the estimated model point and the standard deviation of its t (metres along the line).
struct LinePointEstimate {
  Eigen::Vector3d p_model = Eigen::Vector3d::Zero();
  double t = 0.0;
  double sigma_t_m = 0.0;
};

class P2lResection {
 public:
  // Carves the per-point and per-line scratch from the arena (init time only).
  Status init(Arena& arena, std::size_t max_points, std::size_t max_lines,
              const ResectionOptions& options = ResectionOptions());
  const ResectionOptions& options() const { return options_; }

  // Needs >= 3 non-parallel lines and more residuals than unknowns (2 n > 6 + n, n >= 7) for a
  // redundant estimate; n = 6 points on 3 lines is the exactly determined minimum the seed cites.
  // estimates (optional, size >= points.size()) receives the model points. fixed_points (optional):
  // image points of known model points (the tracker's texture points), joined with the line
  // points in the same robust Gauss-Newton solve and covariance (a joint P2L + P2P resection).
  ResectionResult solve(const Camera& camera, Span<const Line3> lines, Span<const LinePointObservation> points,
                        const Pose& initial, Span<LinePointEstimate> estimates = Span<LinePointEstimate>(),
                        Span<const PointObservation> fixed_points = Span<const PointObservation>());

  struct PointState {  // public for the arena's trivially-destructible check only
    double t, t_candidate, c, gt;
    double b[6];
  };
  struct LineState {  // the line's t = 0 point and direction, computed once per solve
    double p0[3], d[3];
  };

 private:
  Span<PointState> points_;
  Span<LineState> lines_;
  ResectionOptions options_;
  bool initialized_ = false;
};

}  // namespace mapfix
