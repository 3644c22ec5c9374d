#include "mapfix/locate/level_pose.hpp"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace mapfix {

namespace {

Eigen::Matrix3d rotZ(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Translation for a fixed yaw: sum [d]x^T [d]x t = sum [d]x^T [d]x Rz q.
bool solveTranslation(Span<const BearingPoint> points, const Eigen::Matrix3d& level_R_model, double yaw,
                      Eigen::Vector3d* t) {
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  const Eigen::Matrix3d R = rotZ(yaw) * level_R_model;
  for (const BearingPoint& p : points) {
    const Eigen::Matrix3d S = skew(p.ray_level);
    const Eigen::Matrix3d StS = S.transpose() * S;
    N += StS;
    b += StS * (R * p.p_model);
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(N);
  if (lu.rank() < 3) return false;
  *t = lu.solve(b);
  return t->allFinite();
}

// The tilt correction's turn: about level x by tilt.x(), then about level y by tilt.y().
Eigen::Matrix3d tiltTurn(const Eigen::Vector2d& tilt) {
  const double cx = std::cos(tilt.x()), sx = std::sin(tilt.x());
  const double cy = std::cos(tilt.y()), sy = std::sin(tilt.y());
  Eigen::Matrix3d rx, ry;
  rx << 1, 0, 0, 0, cx, -sx, 0, sx, cx;
  ry << cy, 0, sy, 0, 1, 0, -sy, 0, cy;
  return ry * rx;
}

bool tilted(const Eigen::Vector2d& tilt) { return tilt.x() != 0.0 || tilt.y() != 0.0; }

}  // namespace

Eigen::Vector3d LevelPose::toQuery(const Eigen::Matrix3d& level_R_model,
                                   const Eigen::Vector3d& p_model) const {
  const Eigen::Vector3d p = rotZ(yaw_rad) * (level_R_model * p_model) - t;
  return tilted(tilt_rad) ? Eigen::Vector3d(tiltTurn(tilt_rad) * p) : p;
}

Pose LevelPose::cameraTModel(const Eigen::Matrix3d& level_R_model,
                             const Eigen::Matrix3d& camera_R_level) const {
  if (!tilted(tilt_rad)) return Pose(camera_R_level * rotZ(yaw_rad) * level_R_model, -(camera_R_level * t));
  const Eigen::Matrix3d turn = camera_R_level * tiltTurn(tilt_rad);
  return Pose(turn * rotZ(yaw_rad) * level_R_model, -(turn * t));
}

Eigen::Vector3d LevelPose::centreModel(const Eigen::Matrix3d& level_R_model) const {
  return level_R_model.transpose() * (rotZ(yaw_rad).transpose() * t);
}

bool solveLevelPose(Span<const BearingPoint> points, const Eigen::Matrix3d& level_R_model, LevelPose* out) {
  if (points.size() < 3) return false;
  // Unknowns x = (c, s, tx, ty, tz): Rz q - t = A x + (0, 0, qz).
  Eigen::Matrix<double, 5, 5> N = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 1> rhs = Eigen::Matrix<double, 5, 1>::Zero();
  for (const BearingPoint& p : points) {
    const Eigen::Vector3d q = level_R_model * p.p_model;
    Eigen::Matrix<double, 3, 5> A;
    A << q.x(), -q.y(), -1, 0, 0, q.y(), q.x(), 0, -1, 0, 0, 0, 0, 0, -1;
    const Eigen::Matrix3d S = skew(p.ray_level);
    const Eigen::Matrix<double, 3, 5> SA = S * A;
    N += SA.transpose() * SA;
    rhs -= SA.transpose() * (S * Eigen::Vector3d(0, 0, q.z()));
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, 5, 5>> lu(N);
  if (lu.rank() < 5) return false;
  const Eigen::Matrix<double, 5, 1> x = lu.solve(rhs);
  if (!x.allFinite() || std::hypot(x(0), x(1)) < 1e-9) return false;
  LevelPose pose;
  pose.yaw_rad = std::atan2(x(1), x(0));
  if (!solveTranslation(points, level_R_model, pose.yaw_rad, &pose.t)) return false;
  for (const BearingPoint& p : points) {
    if (p.ray_level.dot(pose.toQuery(level_R_model, p.p_model)) <= 0) return false;  // behind the ray
  }
  *out = pose;
  return true;
}

LevelPose levelPoseFrom(const Pose& camera_T_model, const Eigen::Matrix3d& level_R_model,
                        const Eigen::Matrix3d& camera_R_level) {
  // Rz(yaw) = camera_R_level^T camera_R_model level_R_model^T; t = -camera_R_level^T t_camera.
  const Eigen::Matrix3d rz = camera_R_level.transpose() * camera_T_model.rotation * level_R_model.transpose();
  LevelPose pose;
  pose.yaw_rad = std::atan2(rz(1, 0), rz(0, 0));
  pose.t = -(camera_R_level.transpose() * camera_T_model.translation);
  return pose;
}

LevelPose levelPoseKeepingCentre(const Pose& camera_T_model, const Eigen::Matrix3d& level_R_model,
                                 const Eigen::Matrix3d& camera_R_level) {
  LevelPose pose = levelPoseFrom(camera_T_model, level_R_model, camera_R_level);
  const Eigen::Vector3d centre = -(camera_T_model.rotation.transpose() * camera_T_model.translation);
  pose.t = rotZ(pose.yaw_rad) * (level_R_model * centre);
  return pose;
}

}  // namespace mapfix
