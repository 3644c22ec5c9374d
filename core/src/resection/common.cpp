#include <Eigen/Eigenvalues>
#include <cmath>

#include "lm_solver.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix/resection/types.hpp"

namespace mapfix {

Pose retract(const Pose& camera_T_model, const Vector6d& delta) {
  const Eigen::Matrix3d dr = expSO3(delta.tail<3>());
  return Pose(dr * camera_T_model.rotation, dr * camera_T_model.translation + delta.head<3>());
}

Vector6d poseDifference(const Pose& a, const Pose& b) {
  const Eigen::Matrix3d dr = a.rotation * b.rotation.transpose();
  Vector6d delta;
  delta.head<3>() = a.translation - dr * b.translation;
  delta.tail<3>() = logSO3(dr);
  return delta;
}

PoseStdDev poseStdDev(const Pose& camera_T_model, const Matrix6d& covariance) {
  const Eigen::Matrix3d& r = camera_T_model.rotation;
  const Eigen::Matrix3d cov_c = r.transpose() * covariance.topLeftCorner<3, 3>() * r;
  const Eigen::Matrix3d cov_w = covariance.bottomRightCorner<3, 3>();
  PoseStdDev s;
  s.position_model_m = cov_c.diagonal().cwiseMax(0.0).cwiseSqrt();
  s.position_3d_m = std::sqrt(std::max(0.0, cov_c.trace()));
  s.rotation_camera_rad = cov_w.diagonal().cwiseMax(0.0).cwiseSqrt();
  s.rotation_model_rad = (r.transpose() * cov_w * r).diagonal().cwiseMax(0.0).cwiseSqrt();
  return s;
}

double robustWeight(RobustLoss loss, double k, double s) {
  const double k2 = k * k;
  switch (loss) {
    case RobustLoss::kNone: return 1.0;
    case RobustLoss::kHuber: return s <= k2 ? 1.0 : k / std::sqrt(s);
    case RobustLoss::kTukey: {
      if (s >= k2) return 0.0;
      const double u = 1.0 - s / k2;
      return u * u;
    }
  }
  return 1.0;
}

// rho with rho' = robustWeight and rho(s) = s near zero, so costs compare across losses.
double robustLoss(RobustLoss loss, double k, double s) {
  const double k2 = k * k;
  switch (loss) {
    case RobustLoss::kNone: return s;
    case RobustLoss::kHuber: return s <= k2 ? s : 2.0 * k * std::sqrt(s) - k2;
    case RobustLoss::kTukey: {
      if (s >= k2) return k2 / 3.0;
      const double u = 1.0 - s / k2;
      return k2 / 3.0 * (1.0 - u * u * u);
    }
  }
  return s;
}

Eigen::Vector3d imageLineThrough(const Eigen::Vector2d& uv0, const Eigen::Vector2d& uv1) {
  const Eigen::Vector3d l = Eigen::Vector3d(uv0.x(), uv0.y(), 1.0).cross(Eigen::Vector3d(uv1.x(), uv1.y(), 1.0));
  const double n = std::hypot(l.x(), l.y());
  if (!(n > 1e-12) || !std::isfinite(n)) return Eigen::Vector3d::Zero();
  return l / n;
}

namespace resection_detail {

Degeneracy classifySpread(const Eigen::Matrix3d& scatter, bool need_depth) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(scatter, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  if (!(ev[2] > 0.0) || !ev.allFinite()) return Degeneracy::kCollinearPoints;
  // Relative to the largest spread: a 1e-6 ratio of standard deviations is a line / plane.
  if (ev[1] < 1e-12 * ev[2]) return Degeneracy::kCollinearPoints;
  if (need_depth && ev[0] < 1e-6 * ev[2]) return Degeneracy::kCoplanarPoints;
  return Degeneracy::kNone;
}

}  // namespace resection_detail
}  // namespace mapfix
