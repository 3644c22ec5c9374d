#include "mapfix/geometry/line3.hpp"

#include <algorithm>
#include <cmath>

namespace mapfix {

namespace {
constexpr double kPi = 3.14159265358979323846;
// Below this squared length two points are one point; model coordinates are metres, so 1e-9 m.
constexpr double kMinLengthSq = 1e-18;
}  // namespace

Eigen::Matrix3d lineRotation(double alpha, double theta) {
  const double ca = std::cos(alpha), sa = std::sin(alpha), ct = std::cos(theta), st = std::sin(theta);
  Eigen::Matrix3d r;
  r << ca * ct, sa * ct, -st,  //
      -sa, ca, 0.0,            //
      ca * st, sa * st, ct;
  return r;
}

Eigen::Vector3d Line3::direction() const {
  const double st = std::sin(theta_rad);
  return {std::cos(alpha_rad) * st, std::sin(alpha_rad) * st, std::cos(theta_rad)};
}

Eigen::Vector3d Line3::point(double t) const {
  return lineRotation(alpha_rad, theta_rad).transpose() * Eigen::Vector3d(xs, ys, t);
}

double Line3::parameterOf(const Eigen::Vector3d& p) const { return direction().dot(p); }

double Line3::distanceTo(const Eigen::Vector3d& p) const { return (p - point(parameterOf(p))).norm(); }

bool Line3::isFinite() const {
  return std::isfinite(xs) && std::isfinite(ys) && std::isfinite(alpha_rad) && std::isfinite(theta_rad);
}

Result<Line3> Line3::fromPointDirection(const Eigen::Vector3d& p, const Eigen::Vector3d& d_any) {
  const double len_sq = d_any.squaredNorm();
  if (!(len_sq > kMinLengthSq) || !p.allFinite() || !std::isfinite(len_sq)) return Status::kDegenerate;
  Eigen::Vector3d d = d_any / std::sqrt(len_sq);
  // Upper hemisphere; on the horizon keep alpha in [0, pi) so each line has one representation.
  const bool flip = d.z() < 0.0 || (d.z() == 0.0 && (d.y() < 0.0 || (d.y() == 0.0 && d.x() < 0.0)));
  if (flip) d = -d;
  Line3 line;
  line.theta_rad = std::acos(std::min(1.0, d.z()));
  const double horizontal = std::hypot(d.x(), d.y());
  line.alpha_rad = horizontal > 0.0 ? std::atan2(d.y(), d.x()) : 0.0;
  if (line.alpha_rad < 0.0) line.alpha_rad += 2.0 * kPi;
  const Eigen::Vector3d p_line = lineRotation(line.alpha_rad, line.theta_rad) * p;
  line.xs = p_line.x();
  line.ys = p_line.y();
  return line;
}

Result<Line3> Line3::fromTwoPoints(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double* t_a, double* t_b) {
  Result<Line3> line = fromPointDirection(a, b - a);
  if (!line.ok()) return line;
  if (t_a != nullptr) *t_a = line->parameterOf(a);
  if (t_b != nullptr) *t_b = line->parameterOf(b);
  return line;
}

void toTwoPoints(const Line3& line, double t0, double t1, Eigen::Vector3d* a, Eigen::Vector3d* b) {
  const Eigen::Matrix3d rt = lineRotation(line.alpha_rad, line.theta_rad).transpose();
  *a = rt * Eigen::Vector3d(line.xs, line.ys, t0);
  *b = rt * Eigen::Vector3d(line.xs, line.ys, t1);
}

}  // namespace mapfix
