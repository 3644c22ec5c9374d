#pragma once
// Right Jacobian of SO(3) and its inverse: log(R exp(d)) = log(R) + Jr^-1(log R) d + O(d^2).
// The filter's measurement Jacobians need them because residuals are rotation vectors of
// R_meas R_pred^T, which are not small when a measurement is gated as an outlier.
#include <Eigen/Core>

namespace mapfix {

Eigen::Matrix3d rightJacobianSO3(const Eigen::Vector3d& phi);
Eigen::Matrix3d rightJacobianInverseSO3(const Eigen::Vector3d& phi);

}  // namespace mapfix
