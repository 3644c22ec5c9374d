#pragma once
// Pixel projection with its analytic Jacobians, shared by the resections (and checked against
// finite differences in tests/core/resection). Brown distortion as in geometry/camera.hpp; the
// interior orientation unknowns are (f, cx, cy, k1, k2, k3) with fx = f and fy = f * fy0 / fx0
// (the aspect ratio and the tangential p1, p2 stay fixed).
#include <Eigen/Core>

#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/pose.hpp"

namespace mapfix {

using Matrix23d = Eigen::Matrix<double, 2, 3>;
using Matrix26d = Eigen::Matrix<double, 2, 6>;
using Vector6dIntrinsics = Eigen::Matrix<double, 6, 1>;

// uv of a camera-frame point; false (outputs untouched) unless p_c.z() > min_depth.
// d_uv_d_pc and d_uv_d_intrinsics may be null.
bool projectPixel(const Intrinsics& k, const Eigen::Vector3d& p_c, double min_depth, Eigen::Vector2d* uv,
                  Matrix23d* d_uv_d_pc, Matrix26d* d_uv_d_intrinsics = nullptr);

// d p_c / d delta for the update of resection/types.hpp: [I | -[p_c]x].
Eigen::Matrix<double, 3, 6> pointPoseJacobian(const Eigen::Vector3d& p_c);

// (f, cx, cy, k1, k2, k3) of k, and k with them replaced (fy follows f at the fixed aspect ratio).
Vector6dIntrinsics intrinsicsVector(const Intrinsics& k);
Intrinsics withIntrinsicsVector(const Intrinsics& k, const Vector6dIntrinsics& v);

}  // namespace mapfix

namespace mapfix {

// The residuals the three resections minimise, with the Jacobians they use (in pixels; the
// solvers divide by each observation's sigma). d_*_d_pose is with respect to the update delta of
// resection/types.hpp. Each returns false (outputs untouched) when the point is not in front of
// the camera (depth <= min_depth). Jacobian outputs may be null.

// P2P: uv(camera_T_model * p_model) - uv_obs.
bool reprojectionResidual(const Intrinsics& k, const Pose& camera_T_model, const Eigen::Vector3d& p_model,
                          const Eigen::Vector2d& uv_obs, double min_depth, Eigen::Vector2d* r, Matrix26d* d_r_d_pose,
                          Matrix26d* d_r_d_intrinsics = nullptr);

// P2L: the same for the model point p0 + t d on a line (eq. 6.6), plus d r / d t.
bool linePointResidual(const Intrinsics& k, const Pose& camera_T_model, const Eigen::Vector3d& p0,
                       const Eigen::Vector3d& d, double t, const Eigen::Vector2d& uv_obs, double min_depth,
                       Eigen::Vector2d* r, Matrix26d* d_r_d_pose, Eigen::Vector2d* d_r_d_t);

// L2L: signed distance of the projected p_model to the image line l (a u + b v + c, a^2 + b^2 = 1).
bool lineDistanceResidual(const Intrinsics& k, const Pose& camera_T_model, const Eigen::Vector3d& p_model,
                          const Eigen::Vector3d& image_line, double min_depth, double* r,
                          Eigen::Matrix<double, 1, 6>* d_r_d_pose);

}  // namespace mapfix
