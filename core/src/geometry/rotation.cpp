#include "mapfix/geometry/rotation.hpp"

#include <algorithm>
#include <cmath>

#include "mapfix/geometry/so3.hpp"

namespace mapfix {

Eigen::Matrix3d frameRotX(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, c, s, 0, -s, c;
  return r;
}

Eigen::Matrix3d frameRotY(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d r;
  r << c, 0, -s, 0, 1, 0, s, 0, c;
  return r;
}

Eigen::Matrix3d frameRotZ(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d r;
  r << c, s, 0, -s, c, 0, 0, 0, 1;
  return r;
}

Eigen::Matrix3d rotationFromRollPitchYaw(const RollPitchYaw& rpy) {
  return frameRotX(rpy.roll_rad) * frameRotY(rpy.pitch_rad) * frameRotZ(rpy.yaw_rad);
}

RollPitchYaw rollPitchYawFromRotation(const Eigen::Matrix3d& r) {
  // Eq. 2.9: first row (c(t)c(y), c(t)s(y), -s(t)). Removing Rz(yaw) leaves
  // Rx(roll) Ry(pitch) = [c(t) 0 -s(t); s(r)s(t) c(r) s(r)c(t); c(r)s(t) -s(r) c(r)c(t)], whose
  // middle column gives roll without dividing by c(t).
  RollPitchYaw out;
  out.yaw_rad = std::atan2(r(0, 1), r(0, 0));
  const Eigen::Matrix3d m = r * frameRotZ(out.yaw_rad).transpose();
  out.roll_rad = std::atan2(-m(2, 1), m(1, 1));
  out.pitch_rad = std::atan2(-m(0, 2), m(0, 0));
  return out;
}

Eigen::Matrix3d rotationFromOmegaPhiKappa(const OmegaPhiKappa& opk) {
  return frameRotZ(opk.kappa_rad) * frameRotY(opk.phi_rad) * frameRotX(opk.omega_rad);
}

OmegaPhiKappa omegaPhiKappaFromRotation(const Eigen::Matrix3d& r) {
  // Eq. 2.12: third row (s(p), -s(w)c(p), c(w)c(p)). Removing Rx(omega) on the right leaves
  // Rz(k) Ry(p) = [c(k)c(p) s(k) -c(k)s(p); -s(k)c(p) c(k) s(k)s(p); s(p) 0 c(p)].
  OmegaPhiKappa out;
  out.omega_rad = std::atan2(-r(2, 1), r(2, 2));
  const Eigen::Matrix3d m = r * frameRotX(out.omega_rad).transpose();
  out.kappa_rad = std::atan2(m(0, 1), m(1, 1));
  out.phi_rad = std::atan2(m(2, 0), m(2, 2));
  return out;
}

Eigen::Quaterniond quaternionFromRotation(const Eigen::Matrix3d& r) {
  Eigen::Quaterniond q(r);  // Shepperd's method: stable for every rotation
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q;
}

Eigen::Matrix3d rotationFromQuaternion(const Eigen::Quaterniond& q) {
  return q.normalized().toRotationMatrix();
}

Eigen::Vector4d quaternionToWxyz(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

Eigen::Quaterniond quaternionFromWxyz(const Eigen::Vector4d& v) {
  return Eigen::Quaterniond(v(0), v(1), v(2), v(3));
}

Eigen::Vector4d quaternionToXyzw(const Eigen::Quaterniond& q) { return {q.x(), q.y(), q.z(), q.w()}; }

Eigen::Quaterniond quaternionFromXyzw(const Eigen::Vector4d& v) {
  return Eigen::Quaterniond(v(3), v(0), v(1), v(2));
}

Eigen::Quaterniond attitudeQuaternion(const RollPitchYaw& rpy) {
  // Product of half-angle quaternions q_z(yaw) q_y(pitch) q_x(roll) (each an active rotation,
  // the transpose of the seed's frame rotation), expanded as eq. A.4 prints it.
  const double cr = std::cos(0.5 * rpy.roll_rad), sr = std::sin(0.5 * rpy.roll_rad);
  const double cp = std::cos(0.5 * rpy.pitch_rad), sp = std::sin(0.5 * rpy.pitch_rad);
  const double cy = std::cos(0.5 * rpy.yaw_rad), sy = std::sin(0.5 * rpy.yaw_rad);
  Eigen::Quaterniond q(cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                       cr * cp * sy - sr * sp * cy);
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q;
}

RollPitchYaw rollPitchYawFromAttitudeQuaternion(const Eigen::Quaterniond& level_q_body) {
  // Through the matrix rather than eq. A.5: asin() of A.5's pitch loses half the digits near
  // +-90 deg, and the matrix path shares the gimbal-lock handling above.
  return rollPitchYawFromRotation(rotationFromQuaternion(level_q_body).transpose());
}

Eigen::Quaterniond quaternionFromRotationVector(const Eigen::Vector3d& v) {
  const double theta = v.norm();
  // sin(theta/2)/theta, with its Taylor series where the division loses precision.
  const double k = theta < 1e-6 ? 0.5 - theta * theta / 48.0 : std::sin(0.5 * theta) / theta;
  Eigen::Quaterniond q(std::cos(0.5 * theta), k * v.x(), k * v.y(), k * v.z());
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q;
}

Eigen::Vector3d rotationVectorFromQuaternion(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d xyz = q.vec();
  const double s = xyz.norm();
  // theta = 2 atan2(|xyz|, w) is well conditioned at both ends, unlike 2 acos(w) near 0.
  const double theta = 2.0 * std::atan2(s, q.w());
  if (s < 1e-12) return (2.0 / q.w()) * xyz;
  return (theta / s) * xyz;
}

double angleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return logSO3(a.transpose() * b).norm();
}

}  // namespace mapfix
