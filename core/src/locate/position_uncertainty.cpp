#include "mapfix/locate/position_uncertainty.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "mapfix/resection/types.hpp"

namespace mapfix {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// d (u, v) / d p_camera of the pinhole projection (distortion is a small correction of it).
bool projectionJacobian(const Intrinsics& k, const Eigen::Vector3d& p, Eigen::Matrix<double, 2, 3>* j) {
  if (!(p.z() > 1e-6)) return false;
  const double iz = 1.0 / p.z();
  *j << k.fx * iz, 0.0, -k.fx * p.x() * iz * iz, 0.0, k.fy * iz, -k.fy * p.y() * iz * iz;
  return true;
}

// The image sigma of a point at depth z: the pixel noise and a map error across the ray, fx m / z.
double pointSigmaPx(const Intrinsics& k, double z, double sigma_px, double map_sigma_m) {
  const double map_px = k.fx * map_sigma_m / z;
  return std::sqrt(sigma_px * sigma_px + map_px * map_px);
}

// sqrt of the trace of the inverse's position block (the first three parameters), or +infinity.
template <int N>
double positionStdOf(const Eigen::Matrix<double, N, N>& information) {
  const Eigen::LDLT<Eigen::Matrix<double, N, N>> ldlt(information);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return kInfinity;
  // Rank-deficient (too few points for the parameters): some direction is not fixed at all.
  if (!(ldlt.vectorD().minCoeff() > 1e-12 * ldlt.vectorD().maxCoeff())) return kInfinity;
  const Eigen::Matrix<double, N, N> covariance = ldlt.solve(Eigen::Matrix<double, N, N>::Identity());
  if (!covariance.allFinite() || (covariance.diagonal().array() <= 0.0).any()) return kInfinity;
  return std::sqrt(covariance.template topLeftCorner<3, 3>().trace());
}

}  // namespace

double framePositionStd(const Camera& camera, const Pose& camera_T_model, Span<const PointObservation> points,
                        double sigma_px, double map_sigma_m) {
  const Intrinsics k = camera.pinhole();
  Matrix6d information = Matrix6d::Zero();
  for (const PointObservation& o : points) {
    const Eigen::Vector3d p = camera_T_model.apply(o.p_model);
    Eigen::Matrix<double, 2, 3> jp;
    if (!projectionJacobian(k, p, &jp)) return kInfinity;
    // dp_c = dt - [p_c]x dw (resection/types.hpp).
    Eigen::Matrix<double, 3, 6> jd;
    jd.leftCols<3>().setIdentity();
    jd.rightCols<3>() << 0.0, p.z(), -p.y(), -p.z(), 0.0, p.x(), p.y(), -p.x(), 0.0;
    const double s = pointSigmaPx(k, p.z(), sigma_px, map_sigma_m);
    const Eigen::Matrix<double, 2, 6> j = jp * jd / s;
    information += j.transpose() * j;
  }
  // The camera centre C = -R^T t moves by -R^T dt: the same trace as dt's.
  return positionStdOf<6>(information);
}

double sweepPositionStd(const Camera& camera, const LevelPose& pose, const Eigen::Matrix3d& level_R_model,
                        Span<const Pose> frame_poses, Span<const SweepControlPoint> points, double sigma_px,
                        double map_sigma_m, Span<const std::uint8_t> frame_posed) {
  const Intrinsics k = camera.pinhole();
  const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
  Eigen::Matrix3d rz;
  rz << c, -s, 0, s, c, 0, 0, 0, 1;
  const Eigen::Matrix3d level_of_model = rz * level_R_model;
  Eigen::Matrix4d information = Eigen::Matrix4d::Zero();
  for (const SweepControlPoint& o : points) {
    if (o.frame >= frame_poses.size()) return kInfinity;
    if (!frame_posed.empty() && (o.frame >= frame_posed.size() || frame_posed[o.frame] == 0)) continue;
    const Pose& f = frame_poses[o.frame];
    const Eigen::Vector3d p = f.apply(o.p_model);
    Eigen::Matrix<double, 2, 3> jp;
    if (!projectionJacobian(k, p, &jp)) return kInfinity;
    // x_level = Rz(yaw) level_R_model p - t; a step (dt, dyaw) of the level pose moves it by
    // -dt + e_z x x_level dyaw, and the camera point by C_f of that, C_f = R_f (Rz level_R_model)^T.
    const Eigen::Vector3d x = pose.toQuery(level_R_model, o.p_model);
    const Eigen::Matrix3d c_f = f.rotation * level_of_model.transpose();
    Eigen::Matrix<double, 3, 4> jd;
    jd.leftCols<3>() = -c_f;
    jd.col(3) = c_f * Eigen::Vector3d(-x.y(), x.x(), 0.0);
    const double sigma = pointSigmaPx(k, p.z(), sigma_px, map_sigma_m);
    const Eigen::Matrix<double, 2, 4> j = jp * jd / sigma;
    information += j.transpose() * j;
  }
  return positionStdOf<4>(information);
}

namespace {

template <typename Point>
ControlPointSpread spreadOf(Span<const Point> points) {
  ControlPointSpread s;
  if (points.size() < 2) return s;
  for (const Point& o : points) s.centroid_model += o.p_model;
  s.centroid_model /= double(points.size());
  double sum_sq = 0.0;
  for (const Point& o : points) sum_sq += (o.p_model - s.centroid_model).squaredNorm();
  s.radius_m = std::sqrt(sum_sq / double(points.size()));
  return s;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

}  // namespace

ControlPointSpread controlPointSpread(Span<const PointObservation> points) { return spreadOf(points); }
ControlPointSpread controlPointSpread(Span<const SweepControlPoint> points) { return spreadOf(points); }

Matrix6d mapCovariance(const Pose& camera_T_model, const ControlPointSpread& spread, double map_sigma_m) {
  Matrix6d covariance = Matrix6d::Zero();
  if (!(map_sigma_m > 0.0)) return covariance;
  // The translation: the same in camera axes as in model axes (isotropic).
  covariance.topLeftCorner<3, 3>().diagonal().setConstant(map_sigma_m * map_sigma_m);
  if (!(spread.radius_m > 0.0)) return covariance;
  const double turn_sigma_rad = map_sigma_m / (2.0 * spread.radius_m);
  Eigen::Matrix<double, 6, 3> g;
  g.topRows<3>() = -skew(camera_T_model.apply(spread.centroid_model));
  g.bottomRows<3>() = -Eigen::Matrix3d::Identity();
  covariance += turn_sigma_rad * turn_sigma_rad * (g * g.transpose());
  return covariance;
}

void addMapCovariance(Span<const Pose> poses, const ControlPointSpread& spread, double map_sigma_m,
                      Span<Matrix6d> covariances) {
  if (!(map_sigma_m > 0.0)) return;
  for (std::size_t f = 0; f < poses.size() && f < covariances.size(); ++f)
    covariances[f] += mapCovariance(poses[f], spread, map_sigma_m);
}

Matrix6d resectionCovarianceWithMinRms(const Matrix6d& covariance, double rms_px, double min_rms_px) {
  if (!(min_rms_px > 0.0) || !(rms_px > 0.0) || rms_px >= min_rms_px) return covariance;
  const double scale = min_rms_px / rms_px;
  return scale * scale * covariance;
}

}  // namespace mapfix
