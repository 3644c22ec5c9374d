#pragma once
// Measurement models of the aid sources (PX4 ekf2 aid_sources/ style: one model per sensor).
// Each returns the residual r = z (-) h(x) and, when asked, its Jacobian J = dr/d(dx) with respect
// to the error state of ekf_state.hpp, so r(x boxPlus dx) ~= r(x) + J dx. Exposed so tests can
// check every Jacobian against finite differences.
//
// Pose measurement parametrisation (what the resections output, and what insideGate() takes):
//   camera_R_model_meas = exp(e_rot) * camera_R_model_true   (LEFT perturbation, camera frame)
//   camera_t_model_meas = camera_t_model_true + e_trans
//   covariance order: [e_rot (rad, 3), e_trans (m, 3)].
// AHRS attitude: level_R_camera_meas = exp(e) * Rz(yaw_offset) * level_R_model * model_R_camera,
//   e in the local-level frame (x north, y east, z down), so e_x, e_y are tilts and e_z is yaw.
#include <Eigen/Core>

#include "mapfix/fuse/ekf_state.hpp"
#include "mapfix/geometry/pose.hpp"

namespace mapfix {

using PoseJacobian = Eigen::Matrix<double, 6, ekf::kDim>;
using Vec3Jacobian = Eigen::Matrix<double, 3, ekf::kDim>;

Vector6d poseResidual(const EkfState& x, const Pose& camera_T_model_meas, PoseJacobian* jacobian);

Eigen::Vector3d attitudeResidual(const EkfState& x, const Eigen::Matrix3d& level_R_model,
                                 const Eigen::Matrix3d& level_R_camera_meas, Vec3Jacobian* jacobian);

Eigen::Vector3d gpsResidual(const EkfState& x, const Eigen::Vector3d& p_model_meas, Vec3Jacobian* jacobian);

// Rotation about the level frame's z (down) axis: the yaw part of an AHRS attitude.
Eigen::Matrix3d yawRotation(double yaw_rad);

}  // namespace mapfix
