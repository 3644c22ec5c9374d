#pragma once
// The fusion filter's state: the camera's pose in the model frame (model_T_camera), its velocity,
// its body angular rate, and the AHRS yaw offset. The filter runs on an error state; this file
// fixes the error-state layout and the retraction (boxPlus) every Jacobian is defined against.
//
// Error state (13): [dp_model(3), dv_model(3), dtheta_camera(3), dw_camera(3), dyaw_offset(1)]
//   p_model  <- p_model + dp_model                 (camera centre, model frame, metres)
//   v_model  <- v_model + dv_model                 (m/s, model frame)
//   model_R_camera <- model_R_camera * exp(dtheta)  (RIGHT perturbation: dtheta in the camera frame)
//   w_camera <- w_camera + dw_camera               (rad/s, camera frame)
//   ahrs_yaw_offset_rad <- ... + dyaw_offset       (AHRS yaw minus true yaw, about level "down")
#include <Eigen/Core>

#include "mapfix/geometry/pose.hpp"

namespace mapfix {

namespace ekf {
constexpr int kPos = 0;
constexpr int kVel = 3;
constexpr int kAtt = 6;
constexpr int kRate = 9;
constexpr int kYawOffset = 12;
constexpr int kDim = 13;
}  // namespace ekf

using EkfVector = Eigen::Matrix<double, ekf::kDim, 1>;
using EkfMatrix = Eigen::Matrix<double, ekf::kDim, ekf::kDim>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

struct EkfState {
  Eigen::Vector3d p_model = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_model = Eigen::Vector3d::Zero();
  Eigen::Matrix3d model_R_camera = Eigen::Matrix3d::Identity();
  Eigen::Vector3d w_camera = Eigen::Vector3d::Zero();
  double ahrs_yaw_offset_rad = 0.0;

  // The tracker's convention: camera_T_model (ViSP's cMo).
  Pose cameraTModel() const;
  static EkfState fromCameraTModel(const Pose& camera_T_model);
};

// Retraction of the error state onto the nominal state (see the table above).
EkfState boxPlus(const EkfState& x, const EkfVector& dx);

}  // namespace mapfix
