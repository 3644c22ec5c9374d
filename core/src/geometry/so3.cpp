#include "mapfix/geometry/so3.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

namespace mapfix {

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
  const Eigen::Vector3d axis_sin(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));  // 2 sin(theta) u
  const double cos_theta = 0.5 * (r.trace() - 1.0);
  // atan2 instead of acos: acos loses half the digits near 0 and near pi (1e-7 rad at pi - 1e-7).
  const double theta = std::atan2(0.5 * axis_sin.norm(), cos_theta);
  if (theta < 1e-6) return 0.5 * (1.0 + theta * theta / 6.0) * axis_sin;
  if (cos_theta > 0.0) return theta / (2.0 * std::sin(theta)) * axis_sin;
  // Past pi/2 the antisymmetric part shrinks with sin(theta): take the axis from the symmetric
  // part, (R + R^T)/2 - cos(theta) I = (1 - cos(theta)) u u^T, and only its sign from axis_sin.
  const Eigen::Matrix3d b = 0.5 * (r + r.transpose()) - cos_theta * Eigen::Matrix3d::Identity();
  int i = 0;
  b.diagonal().maxCoeff(&i);
  Eigen::Vector3d u = b.col(i).normalized();
  if (u.dot(axis_sin) < 0) u = -u;
  return theta * u;
}

Eigen::Matrix3d leftJacobianSO3(const Eigen::Vector3d& w) {
  // J_l = I + (1 - cos t)/t^2 K + (t - sin t)/t^3 K^2, with Taylor series below 1e-4 rad where
  // the quotients cancel catastrophically.
  const double theta2 = w.squaredNorm();
  const Eigen::Matrix3d k = skew(w);
  double a, b;
  if (theta2 < 1e-8) {
    a = 0.5 - theta2 / 24.0;
    b = 1.0 / 6.0 - theta2 / 120.0;
  } else {
    const double theta = std::sqrt(theta2);
    a = (1.0 - std::cos(theta)) / theta2;
    b = (theta - std::sin(theta)) / (theta2 * theta);
  }
  return Eigen::Matrix3d::Identity() + a * k + b * k * k;
}

Eigen::Matrix3d leftJacobianInverseSO3(const Eigen::Vector3d& w) {
  // J_l^-1 = I - K/2 + (1/t^2 - (1 + cos t) / (2 t sin t)) K^2; the bracket tends to 1/12.
  const double theta2 = w.squaredNorm();
  const Eigen::Matrix3d k = skew(w);
  double b;
  if (theta2 < 1e-8) {
    b = 1.0 / 12.0 + theta2 / 720.0;
  } else {
    const double theta = std::sqrt(theta2);
    b = 1.0 / theta2 - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  }
  return Eigen::Matrix3d::Identity() - 0.5 * k + b * k * k;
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
