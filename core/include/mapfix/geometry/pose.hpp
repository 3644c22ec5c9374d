#pragma once
// A rigid transform b_T_a maps points from frame a into frame b: p_b = R * p_a + t.
// Name variables after both frames (camera_T_model is ViSP's cMo); compose as
// c_T_a = c_T_b * b_T_a, so the inner frame names must match.
#include <Eigen/Core>

namespace mapfix {

struct Pose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Pose() = default;
  Pose(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) : rotation(r), translation(t) {}

  static Pose identity() { return Pose(); }
  // From a 4x4 homogeneous matrix [R t; 0 0 0 1].
  static Pose fromMatrix(const Eigen::Matrix4d& m);
  // From translation then theta-u rotation vector, ViSP's .pos order.
  static Pose fromTranslationRotationVector(const Eigen::Vector3d& t, const Eigen::Vector3d& theta_u);

  Eigen::Matrix4d matrix() const;
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return rotation * p + translation; }
  Pose inverse() const;
  Pose operator*(const Pose& rhs) const;
  // For camera_T_model: the camera centre in model coordinates, -R^T t.
  Eigen::Vector3d originOfInverse() const { return -rotation.transpose() * translation; }
  bool isFinite() const;
};

// Geodesic interpolation: s = 0 gives a, s = 1 gives b (rotation by slerp on SO(3), translation
// linear in the inverse's origin would differ; here translation is linear in t).
Pose interpolate(const Pose& a, const Pose& b, double s);

// Position error (metres, distance between camera centres) and rotation error (radians, angle of
// a^-1 b) between two camera_T_model poses: the metrics mapfix-eval reports.
double positionError(const Pose& camera_T_model_a, const Pose& camera_T_model_b);
double rotationErrorRad(const Pose& a, const Pose& b);

// Bit-for-bit equal: the same solver output, so anything computed from one holds for the other
// (memos of a resection or an image score); no tolerance on purpose.
inline bool samePose(const Pose& a, const Pose& b) {
  return a.rotation == b.rotation && a.translation == b.translation;
}

}  // namespace mapfix
