#include "mapfix/fuse/aid_sources.hpp"

#include <cmath>

#include "mapfix/geometry/so3.hpp"
#include "mapfix/geometry/so3.hpp"

namespace mapfix {

Eigen::Matrix3d yawRotation(double yaw_rad) {
  const double c = std::cos(yaw_rad);
  const double s = std::sin(yaw_rad);
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

// r_rot = log(C_meas C^T) with C = camera_R_model; since C(dx) = exp(-dtheta) C, the rotation
// residual moves by Jr^-1(r_rot) dtheta. t = -C p gives dt = -C dp + [t]x dtheta.
Vector6d poseResidual(const EkfState& x, const Pose& camera_T_model_meas, PoseJacobian* jacobian) {
  const Pose predicted = x.cameraTModel();
  Vector6d r;
  r.head<3>() = logSO3(camera_T_model_meas.rotation * predicted.rotation.transpose());
  r.tail<3>() = camera_T_model_meas.translation - predicted.translation;
  if (jacobian != nullptr) {
    jacobian->setZero();
    jacobian->block<3, 3>(0, ekf::kAtt) = rightJacobianInverseSO3(r.head<3>());
    jacobian->block<3, 3>(3, ekf::kPos) = predicted.rotation;
    jacobian->block<3, 3>(3, ekf::kAtt) = -skew(predicted.translation);
  }
  return r;
}

// Predicted level_R_camera = Rz(o) L M; a right perturbation of M and a change of o both become
// left perturbations in the level frame (A dtheta and do e_z), hence -Jr^-1(r) times them.
Eigen::Vector3d attitudeResidual(const EkfState& x, const Eigen::Matrix3d& level_R_model,
                                 const Eigen::Matrix3d& level_R_camera_meas, Vec3Jacobian* jacobian) {
  const Eigen::Matrix3d predicted = yawRotation(x.ahrs_yaw_offset_rad) * level_R_model * x.model_R_camera;
  const Eigen::Vector3d r = logSO3(level_R_camera_meas * predicted.transpose());
  if (jacobian != nullptr) {
    const Eigen::Matrix3d jr_inv = rightJacobianInverseSO3(r);
    jacobian->setZero();
    jacobian->block<3, 3>(0, ekf::kAtt) = -jr_inv * predicted;
    jacobian->col(ekf::kYawOffset) = -jr_inv.col(2);
  }
  return r;
}

Eigen::Vector3d gpsResidual(const EkfState& x, const Eigen::Vector3d& p_model_meas, Vec3Jacobian* jacobian) {
  if (jacobian != nullptr) {
    jacobian->setZero();
    jacobian->block<3, 3>(0, ekf::kPos) = -Eigen::Matrix3d::Identity();
  }
  return p_model_meas - x.p_model;
}

}  // namespace mapfix
