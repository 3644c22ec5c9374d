#include "mapfix/fuse/ekf_state.hpp"

#include "mapfix/geometry/so3.hpp"

namespace mapfix {

Pose EkfState::cameraTModel() const {
  const Eigen::Matrix3d camera_R_model = model_R_camera.transpose();
  return Pose(camera_R_model, -camera_R_model * p_model);
}

EkfState EkfState::fromCameraTModel(const Pose& camera_T_model) {
  EkfState x;
  x.model_R_camera = camera_T_model.rotation.transpose();
  x.p_model = camera_T_model.originOfInverse();
  return x;
}

EkfState boxPlus(const EkfState& x, const EkfVector& dx) {
  EkfState y = x;
  y.p_model += dx.segment<3>(ekf::kPos);
  y.v_model += dx.segment<3>(ekf::kVel);
  y.model_R_camera = x.model_R_camera * expSO3(dx.segment<3>(ekf::kAtt));
  y.w_camera += dx.segment<3>(ekf::kRate);
  y.ahrs_yaw_offset_rad += dx(ekf::kYawOffset);
  return y;
}

}  // namespace mapfix
