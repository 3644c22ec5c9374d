#pragma once
// Point-to-point resection in a chosen floating-point type (float for NEON / single-precision
// FPUs; double for comparison), the 6 exterior orientation parameters only. Same model, options,
// summary and covariance as P2pResection (p2p.hpp), which stays the double reference.
//
// What makes single precision enough:
//   - the model points are centred on their centroid in double first, so a georeferenced model
//     (coordinates of 10^5-10^6 m) loses nothing: float holds the centred points to ~1e-6 m;
//   - the observations are undistorted once per solve in double; the residual stays the
//     distorted-pixel residual to first order, through the lens Jacobian J_D at each point
//     (whitening sqrt-information J_D / sigma), so the pinhole projection in the loop is all float;
//   - the per-point linearization, the 6x6 normal equations and their LDLT solve are in Scalar;
//     the Levenberg-Marquardt control (costs, damping, convergence), the rank test and the
//     covariance are in double, on the Scalar normal matrix converted.
// Convergence tolerances are raised to what Scalar can resolve (see kScalarTolerance).
#include <Eigen/Core>
#include <cstddef>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/resection/p2p.hpp"
#include "mapfix/resection/types.hpp"

namespace mapfix {

// One observation as the Scalar loop sees it: centred model point, undistorted pixel and the
// 2x2 whitening of its residual.
template <typename Scalar>
struct ScalarPointObservation {
  Eigen::Matrix<Scalar, 3, 1> p_centred;
  Eigen::Matrix<Scalar, 2, 1> uv_undistorted_px;
  Eigen::Matrix<Scalar, 2, 2> sqrt_information;  // J_D / sigma
};

// Pinhole pixel residual uv(R p + t) - uv_obs of a camera-frame pose (R, t) and, when j is not
// null, its Jacobian with respect to the update delta = (dt, dw) of resection/types.hpp. False
// (outputs untouched) unless the point is deeper than min_depth. In Scalar throughout.
template <typename Scalar>
bool pinholeResidual(Scalar fx, Scalar fy, Scalar cx, Scalar cy, const Eigen::Matrix<Scalar, 3, 3>& r,
                     const Eigen::Matrix<Scalar, 3, 1>& t, const Eigen::Matrix<Scalar, 3, 1>& p,
                     const Eigen::Matrix<Scalar, 2, 1>& uv_obs, Scalar min_depth,
                     Eigen::Matrix<Scalar, 2, 1>* residual, Eigen::Matrix<Scalar, 2, 6>* j) {
  const Eigen::Matrix<Scalar, 3, 1> pc = r * p + t;
  if (!(pc.z() > min_depth)) return false;
  const Scalar iz = Scalar(1) / pc.z();
  const Scalar x = pc.x() * iz, y = pc.y() * iz;
  *residual = Eigen::Matrix<Scalar, 2, 1>(fx * x + cx - uv_obs.x(), fy * y + cy - uv_obs.y());
  if (j == nullptr) return true;
  // d uv / d pc = [fx/z, 0, -fx x/z; 0, fy/z, -fy y/z]; d pc / d delta = [I | -[pc]x].
  const Scalar a = fx * iz, b = fy * iz;
  Eigen::Matrix<Scalar, 2, 3> d_uv;
  d_uv << a, Scalar(0), -a * x, Scalar(0), b, -b * y;
  j->template leftCols<3>() = d_uv;
  Eigen::Matrix<Scalar, 3, 3> minus_skew;
  minus_skew << Scalar(0), pc.z(), -pc.y(), -pc.z(), Scalar(0), pc.x(), pc.y(), -pc.x(), Scalar(0);
  j->template rightCols<3>() = d_uv * minus_skew;
  return true;
}

template <typename Scalar>
class ScalarP2pResection {
 public:
  // Arena bytes init() takes for max_points.
  static std::size_t arenaBytes(std::size_t max_points);
  // Carves the per-point scratch (the Scalar observations) from the arena.
  Status init(Arena& arena, std::size_t max_points, const ResectionOptions& options = ResectionOptions());
  const ResectionOptions& options() const { return options_; }

  // As P2pResection::solve: >= 3 non-collinear points, initial pose in front of them.
  ResectionResult solve(const Camera& camera, Span<const PointObservation> points, const Pose& initial) const;

 private:
  Span<ScalarPointObservation<Scalar>> scratch_;
  ResectionOptions options_;
  bool initialized_ = false;
};

extern template class ScalarP2pResection<float>;
extern template class ScalarP2pResection<double>;

using P2pResectionF = ScalarP2pResection<float>;

}  // namespace mapfix
