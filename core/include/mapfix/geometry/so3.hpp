#pragma once
// Rotation-vector exponential and logarithm (Rodrigues), the parametrisation every resection
// updates with: R <- exp(delta) * R. Small-angle branches keep both exact to double precision.
#include <Eigen/Core>

namespace mapfix {

Eigen::Matrix3d skew(const Eigen::Vector3d& v);
Eigen::Matrix3d expSO3(const Eigen::Vector3d& rotation_vector);
Eigen::Vector3d logSO3(const Eigen::Matrix3d& rotation);
// Jacobians of the exponential (Sophus / Barfoot conventions), for linearising R(w):
//   expSO3(w + d) ~= expSO3(leftJacobianSO3(w) d) * expSO3(w) ~= expSO3(w) * expSO3(leftJacobianSO3(-w) d)
// (the right Jacobian is J_l(-w): rightJacobianSO3 below) and
// logSO3(expSO3(d) * expSO3(w)) ~= w + leftJacobianInverseSO3(w) d. Valid for |w| < pi.
Eigen::Matrix3d leftJacobianSO3(const Eigen::Vector3d& rotation_vector);
Eigen::Matrix3d leftJacobianInverseSO3(const Eigen::Vector3d& rotation_vector);
// Right Jacobians, for right-perturbed states (the EKF's model_R_camera): Jr(w) = Jl(-w).
inline Eigen::Matrix3d rightJacobianSO3(const Eigen::Vector3d& rotation_vector) {
  return leftJacobianSO3(-rotation_vector);
}
inline Eigen::Matrix3d rightJacobianInverseSO3(const Eigen::Vector3d& rotation_vector) {
  return leftJacobianInverseSO3(-rotation_vector);
}
// Nearest rotation (SVD projection); used after accumulating many small updates.
Eigen::Matrix3d orthonormalize(const Eigen::Matrix3d& m);

}  // namespace mapfix
