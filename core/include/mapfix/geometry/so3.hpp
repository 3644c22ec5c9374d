#pragma once
// Rotation-vector exponential and logarithm (Rodrigues), the parametrisation every resection
// updates with: R <- exp(delta) * R. Small-angle branches keep both exact to double precision.
#include <Eigen/Core>

namespace mapfix {

Eigen::Matrix3d skew(const Eigen::Vector3d& v);
Eigen::Matrix3d expSO3(const Eigen::Vector3d& rotation_vector);
Eigen::Vector3d logSO3(const Eigen::Matrix3d& rotation);
// Nearest rotation (SVD projection); used after accumulating many small updates.
Eigen::Matrix3d orthonormalize(const Eigen::Matrix3d& m);

}  // namespace mapfix
