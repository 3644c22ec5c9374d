#include "mapfix/resection/projection.hpp"

#include "mapfix/geometry/so3.hpp"

namespace mapfix {

bool projectPixel(const Intrinsics& k, const Eigen::Vector3d& p_c, double min_depth, Eigen::Vector2d* uv,
                  Matrix23d* d_uv_d_pc, Matrix26d* d_uv_d_intrinsics) {
  if (!(p_c.z() > min_depth)) return false;
  const double inv_z = 1.0 / p_c.z();
  const double x = p_c.x() * inv_z, y = p_c.y() * inv_z;
  const Distortion& d = k.distortion;
  const Eigen::Vector2d nd = distortNormalized(d, Eigen::Vector2d(x, y));
  const double xd = nd.x(), yd = nd.y();
  const double r2 = x * x + y * y;
  *uv = Eigen::Vector2d(k.fx * xd + k.cx, k.fy * yd + k.cy);
  if (d_uv_d_pc != nullptr) {
    Matrix23d d_n_d_pc;
    d_n_d_pc << inv_z, 0.0, -x * inv_z, 0.0, inv_z, -y * inv_z;
    const Eigen::Matrix2d focal = Eigen::Vector2d(k.fx, k.fy).asDiagonal();
    *d_uv_d_pc = focal * (d.isZero() ? Eigen::Matrix2d::Identity() : distortionJacobian(d, Eigen::Vector2d(x, y))) * d_n_d_pc;
  }
  if (d_uv_d_intrinsics != nullptr) {
    const double aspect = k.fy / k.fx;
    Matrix26d& j = *d_uv_d_intrinsics;
    j << xd, 1.0, 0.0, k.fx * x * r2, k.fx * x * r2 * r2, k.fx * x * r2 * r2 * r2,  //
        aspect * yd, 0.0, 1.0, k.fy * y * r2, k.fy * y * r2 * r2, k.fy * y * r2 * r2 * r2;
  }
  return true;
}

Eigen::Matrix<double, 3, 6> pointPoseJacobian(const Eigen::Vector3d& p_c) {
  Eigen::Matrix<double, 3, 6> j;
  j.leftCols<3>().setIdentity();
  j.rightCols<3>() = -skew(p_c);
  return j;
}

Vector6dIntrinsics intrinsicsVector(const Intrinsics& k) {
  Vector6dIntrinsics v;
  v << k.fx, k.cx, k.cy, k.distortion.k1, k.distortion.k2, k.distortion.k3;
  return v;
}

Intrinsics withIntrinsicsVector(const Intrinsics& k, const Vector6dIntrinsics& v) {
  Intrinsics out = k;
  out.fy = k.fy / k.fx * v[0];
  out.fx = v[0];
  out.cx = v[1];
  out.cy = v[2];
  out.distortion.k1 = v[3];
  out.distortion.k2 = v[4];
  out.distortion.k3 = v[5];
  return out;
}

bool reprojectionResidual(const Intrinsics& k, const Pose& camera_T_model, const Eigen::Vector3d& p_model,
                          const Eigen::Vector2d& uv_obs, double min_depth, Eigen::Vector2d* r, Matrix26d* d_r_d_pose,
                          Matrix26d* d_r_d_intrinsics) {
  const Eigen::Vector3d p_c = camera_T_model.apply(p_model);
  Eigen::Vector2d uv;
  Matrix23d d_uv_d_pc;
  if (!projectPixel(k, p_c, min_depth, &uv, d_r_d_pose != nullptr ? &d_uv_d_pc : nullptr, d_r_d_intrinsics)) {
    return false;
  }
  *r = uv - uv_obs;
  if (d_r_d_pose != nullptr) *d_r_d_pose = d_uv_d_pc * pointPoseJacobian(p_c);
  return true;
}

bool linePointResidual(const Intrinsics& k, const Pose& camera_T_model, const Eigen::Vector3d& p0,
                       const Eigen::Vector3d& d, double t, const Eigen::Vector2d& uv_obs, double min_depth,
                       Eigen::Vector2d* r, Matrix26d* d_r_d_pose, Eigen::Vector2d* d_r_d_t) {
  const Eigen::Vector3d p_c = camera_T_model.apply(p0 + t * d);
  Eigen::Vector2d uv;
  Matrix23d d_uv_d_pc;
  const bool jacobians = d_r_d_pose != nullptr || d_r_d_t != nullptr;
  if (!projectPixel(k, p_c, min_depth, &uv, jacobians ? &d_uv_d_pc : nullptr)) return false;
  *r = uv - uv_obs;
  if (d_r_d_pose != nullptr) *d_r_d_pose = d_uv_d_pc * pointPoseJacobian(p_c);
  if (d_r_d_t != nullptr) *d_r_d_t = d_uv_d_pc * (camera_T_model.rotation * d);
  return true;
}

bool lineDistanceResidual(const Intrinsics& k, const Pose& camera_T_model, const Eigen::Vector3d& p_model,
                          const Eigen::Vector3d& image_line, double min_depth, double* r,
                          Eigen::Matrix<double, 1, 6>* d_r_d_pose) {
  const Eigen::Vector3d p_c = camera_T_model.apply(p_model);
  Eigen::Vector2d uv;
  Matrix23d d_uv_d_pc;
  if (!projectPixel(k, p_c, min_depth, &uv, d_r_d_pose != nullptr ? &d_uv_d_pc : nullptr)) return false;
  *r = image_line.x() * uv.x() + image_line.y() * uv.y() + image_line.z();
  if (d_r_d_pose != nullptr) *d_r_d_pose = image_line.head<2>().transpose() * d_uv_d_pc * pointPoseJacobian(p_c);
  return true;
}

}  // namespace mapfix
