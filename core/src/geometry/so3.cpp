#include "mapfix/geometry/so3.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace mapfix {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Eigen::Matrix3d expSO3(const Eigen::Vector3d& w) {
  const double theta2 = w.squaredNorm();
  const Eigen::Matrix3d k = skew(w);
  double a, b;  // R = I + a K + b K^2
  if (theta2 < 1e-12) {
    a = 1.0 - theta2 / 6.0;
    b = 0.5 - theta2 / 24.0;
  } else {
    const double theta = std::sqrt(theta2);
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta2;
  }
  return Eigen::Matrix3d::Identity() + a * k + b * k * k;
}

Eigen::Vector3d logSO3(const Eigen::Matrix3d& r) {
  const double cos_theta = std::max(-1.0, std::min(1.0, 0.5 * (r.trace() - 1.0)));
  const Eigen::Vector3d axis_sin(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));  // 2 sin(theta) u
  const double theta = std::acos(cos_theta);
  if (theta < 1e-6) return 0.5 * (1.0 + theta * theta / 6.0) * axis_sin;
  if (kPi - theta > 1e-6) return theta / (2.0 * std::sin(theta)) * axis_sin;
  // Near pi the antisymmetric part vanishes: take the axis from the symmetric part, R = 2uu^T - I.
  const Eigen::Matrix3d b = 0.5 * (r + Eigen::Matrix3d::Identity());
  int i = 0;
  b.diagonal().maxCoeff(&i);
  Eigen::Vector3d u = b.col(i) / std::sqrt(std::max(b(i, i), 1e-300));
  u.normalize();
  if (u.dot(axis_sin) < 0) u = -u;
  return theta * u;
}

Eigen::Matrix3d orthonormalize(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) {
    Eigen::Matrix3d u = svd.matrixU();
    u.col(2) = -u.col(2);
    r = u * svd.matrixV().transpose();
  }
  return r;
}

}  // namespace mapfix
