#include "mapfix/geometry/pose.hpp"

#include <cmath>

#include "mapfix/geometry/so3.hpp"

namespace mapfix {

Pose Pose::fromMatrix(const Eigen::Matrix4d& m) { return Pose(m.topLeftCorner<3, 3>(), m.topRightCorner<3, 1>()); }

Pose Pose::fromTranslationRotationVector(const Eigen::Vector3d& t, const Eigen::Vector3d& theta_u) {
  return Pose(expSO3(theta_u), t);
}

Eigen::Matrix4d Pose::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation;
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Pose Pose::inverse() const {
  const Eigen::Matrix3d rt = rotation.transpose();
  return Pose(rt, -rt * translation);
}

Pose Pose::operator*(const Pose& rhs) const {
  return Pose(rotation * rhs.rotation, rotation * rhs.translation + translation);
}

bool Pose::isFinite() const { return rotation.allFinite() && translation.allFinite(); }

Pose interpolate(const Pose& a, const Pose& b, double s) {
  const Eigen::Vector3d w = logSO3(a.rotation.transpose() * b.rotation);
  return Pose(a.rotation * expSO3(s * w), (1.0 - s) * a.translation + s * b.translation);
}

double positionError(const Pose& a, const Pose& b) { return (a.originOfInverse() - b.originOfInverse()).norm(); }

double rotationErrorRad(const Pose& a, const Pose& b) { return logSO3(a.rotation.transpose() * b.rotation).norm(); }

}  // namespace mapfix
