#include "mapfix/geometry/camera.hpp"

#include <cmath>

namespace mapfix {

bool Intrinsics::isValid() const {
  const double v[] = {fx,           fy, cx, cy, distortion.k1, distortion.k2, distortion.k3, distortion.p1,
                      distortion.p2};
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return fx > 0 && fy > 0 && width > 0 && height > 0;
}

Camera::Camera(const Intrinsics& k) : k_(k) {
  // d/dr [r (1 + k1 r^2 + k2 r^4 + k3 r^6)] = 1 + 3 k1 r^2 + 5 k2 r^4 + 7 k3 r^6: march outward
  // to its first zero. Init-time only (10^4 polynomial evaluations at most).
  const Distortion& d = k_.distortion;
  for (int i = 1; i <= 10000; ++i) {
    const double r2 = 1e-6 * i * i;  // r = i / 1000
    if (1.0 + r2 * (3.0 * d.k1 + r2 * (5.0 * d.k2 + r2 * 7.0 * d.k3)) <= 0.0) {
      max_r2_ = 1e-6 * (i - 1) * (i - 1);
      return;
    }
  }
}

Eigen::Vector2d Camera::distort(const Eigen::Vector2d& n) const { return distortNormalized(k_.distortion, n); }

Eigen::Vector2d distortNormalized(const Distortion& d, const Eigen::Vector2d& n) {
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  return {x * radial + 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x),
          y * radial + d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y};
}

Eigen::Matrix2d distortionJacobian(const Distortion& d, const Eigen::Vector2d& n) {
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  const double dradial_dr2 = d.k1 + r2 * (2.0 * d.k2 + 3.0 * r2 * d.k3);
  Eigen::Matrix2d jac;
  jac(0, 0) = radial + 2.0 * x * x * dradial_dr2 + 2.0 * d.p1 * y + 6.0 * d.p2 * x;
  jac(0, 1) = 2.0 * x * y * dradial_dr2 + 2.0 * d.p1 * x + 2.0 * d.p2 * y;
  jac(1, 0) = jac(0, 1);
  jac(1, 1) = radial + 2.0 * y * y * dradial_dr2 + 6.0 * d.p1 * y + 2.0 * d.p2 * x;
  return jac;
}

bool Camera::undistort(const Eigen::Vector2d& distorted, Eigen::Vector2d* undistorted) const {
  if (k_.distortion.isZero()) {
    *undistorted = distorted;
    return true;
  }
  // Newton on f(n) = distort(n) - distorted, started at the distorted point; 1e-3 px at f = 1000
  // is 1e-6 in normalized units, so iterate to 1e-10 to be well inside it.
  Eigen::Vector2d n = distorted;
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector2d r = distort(n) - distorted;
    if (r.squaredNorm() < 1e-20) {
      *undistorted = n;
      return true;
    }
    const Eigen::Matrix2d j = distortionJacobian(k_.distortion, n);
    // Solve the 2x2 by its adjugate: Eigen's inverse() needs <Eigen/LU> and, without it, the
    // expression recursed until the stack overflowed.
    const double det = j(0, 0) * j(1, 1) - j(0, 1) * j(1, 0);
    if (!(std::abs(det) > 1e-12)) break;
    n -= Eigen::Vector2d(j(1, 1) * r.x() - j(0, 1) * r.y(), j(0, 0) * r.y() - j(1, 0) * r.x()) / det;
    if (!n.allFinite()) break;
  }
  *undistorted = n;
  return (distort(n) - distorted).squaredNorm() < 1e-16;
}

Eigen::Vector2d Camera::normalizedToPixel(const Eigen::Vector2d& n) const {
  const Eigen::Vector2d d = k_.distortion.isZero() ? n : distort(n);
  return {k_.fx * d.x() + k_.cx, k_.fy * d.y() + k_.cy};
}

Eigen::Vector2d Camera::pixelToNormalized(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d d((uv.x() - k_.cx) / k_.fx, (uv.y() - k_.cy) / k_.fy);
  Eigen::Vector2d n;
  (void)undistort(d, &n);
  return n;
}

Intrinsics Camera::pinhole() const {
  Intrinsics k = k_;
  k.distortion = Distortion();
  return k;
}

Eigen::Vector2d Camera::undistortedPixel(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d n = pixelToNormalized(uv);
  return {k_.fx * n.x() + k_.cx, k_.fy * n.y() + k_.cy};
}

bool Camera::project(const Eigen::Vector3d& p, Eigen::Vector2d* uv, double min_z) const {
  if (!(p.z() > min_z)) return false;
  const Eigen::Vector2d n(p.x() / p.z(), p.y() / p.z());
  if (!(n.squaredNorm() <= max_r2_)) return false;
  *uv = normalizedToPixel(n);
  return true;
}

Eigen::Vector3d Camera::unproject(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d n = pixelToNormalized(uv);
  return {n.x(), n.y(), 1.0};
}

}  // namespace mapfix
