// The aid-source updates of PoseEkf: validate, build residual + Jacobian + noise, fuse.
#include <Eigen/Cholesky>
#include <algorithm>

#include "mapfix/fuse/aid_sources.hpp"
#include "mapfix/fuse/ekf.hpp"

namespace mapfix {

namespace {

template <int M>
bool validCovariance(const Eigen::Matrix<double, M, M>& c) {
  return c.allFinite() && c.llt().info() == Eigen::Success;
}

}  // namespace

Status PoseEkf::updatePose(const Pose& camera_T_model, const Matrix6d& covariance) {
  if (!initialized_ || !camera_T_model.isFinite() || !validCovariance<6>(covariance)) {
    return Status::kInvalidArgument;
  }
  PoseJacobian j;
  const Vector6d r = poseResidual(state_, camera_T_model, &j);
  return fuse<6>(r, j, covariance, &pose_aid_);
}

// The first sample defines the yaw offset as "AHRS yaw minus the filter's yaw", so its error is
// the AHRS yaw noise minus the filter's yaw error, and it is correlated with the attitude.
void PoseEkf::initYawOffset(const Eigen::Matrix3d& level_R_camera_ahrs) {
  state_.ahrs_yaw_offset_rad = 0.0;
  const Eigen::Vector3d r = attitudeResidual(state_, config_.level_R_model, level_R_camera_ahrs, nullptr);
  state_.ahrs_yaw_offset_rad = r.z();
  // Yaw error of the filter's attitude in the level frame: e_z^T (level_R_camera dtheta).
  const Eigen::Vector3d g = (config_.level_R_model * state_.model_R_camera).row(2).transpose();
  Eigen::Matrix<double, 1, ekf::kDim> row = Eigen::Matrix<double, 1, ekf::kDim>::Zero();
  row.segment<3>(ekf::kAtt) = -g.transpose();
  const int o = ekf::kYawOffset;
  p_.row(o).setZero();
  p_.col(o).setZero();
  const Eigen::Matrix<double, 1, ekf::kDim> cross = row * p_;
  p_.row(o) = cross;
  p_.col(o) = cross.transpose();
  p_(o, o) = (row * p_ * row.transpose())(0, 0) + config_.ahrs_yaw_std_rad * config_.ahrs_yaw_std_rad;
  have_yaw_offset_ = true;
}

Status PoseEkf::updateAttitude(const Eigen::Matrix3d& level_R_camera_ahrs) {
  if (!initialized_ || !level_R_camera_ahrs.allFinite()) return Status::kInvalidArgument;
  // A correlated error: samples closer than its correlation time repeat each other's information.
  const double scale =
      have_yaw_offset_ ? correlationScale(config_.ahrs_correlation_s, last_attitude_t_us_) : 1.0;
  last_attitude_t_us_ = t_us_;
  Eigen::Matrix3d noise = Eigen::Matrix3d::Zero();
  noise(0, 0) = noise(1, 1) = scale * config_.ahrs_tilt_std_rad * config_.ahrs_tilt_std_rad;
  noise(2, 2) = scale * config_.ahrs_yaw_std_rad * config_.ahrs_yaw_std_rad;
  if (!have_yaw_offset_) {
    initYawOffset(level_R_camera_ahrs);
    noise(2, 2) = kUnusedVariance;  // this sample's yaw is spent on the offset: fuse its tilt only
  }
  Vec3Jacobian j;
  const Eigen::Vector3d r = attitudeResidual(state_, config_.level_R_model, level_R_camera_ahrs, &j);
  return fuse<3>(r, j, noise, &attitude_aid_);
}

// The variance factor of a correlated source's sample: samples closer than the correlation time
// repeat each other's information, so one correlation time of them weighs as one sample.
double PoseEkf::correlationScale(double correlation_s, std::int64_t last_t_us) const {
  if (correlation_s <= 0.0) return 1.0;
  const double since_s = double(t_us_ - last_t_us) * 1e-6;
  return std::max(1.0, correlation_s / std::max(since_s, 1e-3));
}

Status PoseEkf::updateGps(const Eigen::Vector3d& p_model, const Eigen::Matrix3d& covariance) {
  if (!initialized_ || !p_model.allFinite() || !validCovariance<3>(covariance))
    return Status::kInvalidArgument;
  // Weighed per correlation time from the start on, the first fix too: a start pose (given, or
  // the localizer's) is usually far better than its covariance says, and a first fix at full
  // weight pulled the campus start 0.3 m toward a 1.5 m-biased fix, which lost the exact-map
  // track (4 of 60 frames tracked). The gate tests each fix against its own noise.
  const double scale = correlationScale(config_.gps_correlation_s, last_gps_t_us_);
  last_gps_t_us_ = t_us_;
  Vec3Jacobian j;
  const Eigen::Vector3d r = gpsResidual(state_, p_model, &j);
  return fuse<3>(r, j, scale * covariance, &gps_aid_, scale);
}

GpsFix gpsFixFromLevel(const Eigen::Vector3d& p_level, double sigma_h_m, double sigma_v_m,
                       const Eigen::Matrix3d& level_R_model) {
  GpsFix fix;
  fix.p_model = level_R_model.transpose() * p_level;
  const Eigen::Vector3d var(sigma_h_m * sigma_h_m, sigma_h_m * sigma_h_m, sigma_v_m * sigma_v_m);
  fix.covariance = level_R_model.transpose() * var.asDiagonal() * level_R_model;
  return fix;
}

}  // namespace mapfix
