#pragma once
// Point-to-point space resection (seed section 6.5.1): the collinearity equations, eq. 6.1 with its
// denominators fixed to r13, r23, r33, written in the CV convention of mapfix::Pose
// (camera_T_model) and pixel residuals; docs/RESECTION.md maps it onto the seed's photogrammetric
// form. Refines a pose from an initial guess (the tracker's prediction or the localizer's).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

#include "mapfix/base/span.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/resection/types.hpp"

namespace mapfix {

struct PointObservation {
  Eigen::Vector3d p_model = Eigen::Vector3d::Zero();
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  // distorted (raw) pixel
  double sigma_px = 1.0;                             // standard deviation of each coordinate
};

// Interior orientation estimated with the pose: (f, cx, cy, k1, k2, k3); fy / fx, p1, p2 fixed.
struct IntrinsicsEstimate {
  Intrinsics intrinsics;
  Eigen::Matrix<double, 6, 1> std_dev = Eigen::Matrix<double, 6, 1>::Zero();
};

class P2pResection {
 public:
  // Fixes the capacity and the options; solve() refuses more points than max_points.
  Status init(std::size_t max_points, const ResectionOptions& options = ResectionOptions());
  const ResectionOptions& options() const { return options_; }

  // The 6 exterior orientation parameters; needs >= 3 non-collinear points (4+ for a unique pose).
  ResectionResult solve(const Camera& camera, Span<const PointObservation> points, const Pose& initial) const;
  // Pose plus interior orientation; needs >= 7 points spread in depth (not coplanar), else
  // kDegenerate. The camera's fy / fx ratio and tangential distortion are kept.
  ResectionResult solveWithIntrinsics(const Intrinsics& initial_intrinsics, Span<const PointObservation> points,
                                      const Pose& initial, IntrinsicsEstimate* estimate) const;

 private:
  std::size_t max_points_ = 0;
  ResectionOptions options_;
  bool initialized_ = false;
};

}  // namespace mapfix
