#include "mapfix/locate/frame_covariance.hpp"

#include "mapfix/geometry/so3.hpp"
#include "mapfix/locate/level_pose.hpp"

namespace mapfix {

namespace {

using Vector12d = Eigen::Matrix<double, 12, 1>;
using Matrix12d = Eigen::Matrix<double, 12, 12>;

// Frame f's pose when the reference's P2P pose is off by x[0:6] and the reference's and frame f's
// AHRS attitudes by x[6:9] and x[9:12]: what framePose() computes from them.
Pose framePoseUnder(const Pose& reference, const SweepFrameAttitudes& a, const Vector12d& x) {
  const Pose resected = retract(reference, x.head<6>());
  const Eigen::Matrix3d reference_level = a.reference_camera_R_level * expSO3(x.segment<3>(6));
  const Eigen::Matrix3d frame_level = a.frame_camera_R_level * expSO3(x.segment<3>(9));
  const LevelPose level = a.keeps_centre ? levelPoseKeepingCentre(resected, a.level_R_model, reference_level)
                                         : levelPoseFrom(resected, a.level_R_model, reference_level);
  return level.cameraTModel(a.level_R_model, frame_level);
}

}  // namespace

Matrix6d sweepFrameCovariance(const Pose& reference, const Matrix6d& reference_covariance,
                              const SweepFrameAttitudes& attitudes) {
  // Small against the errors (mm, mrad) and large against double's rounding of poses ~1 km out.
  constexpr double kStep = 1e-6;
  const Pose nominal = framePoseUnder(reference, attitudes, Vector12d::Zero());
  Eigen::Matrix<double, 6, 12> jacobian;
  for (int k = 0; k < 12; ++k) {
    Vector12d x = Vector12d::Zero();
    x[k] = kStep;
    const Vector6d plus = poseDifference(framePoseUnder(reference, attitudes, x), nominal);
    x[k] = -kStep;
    const Vector6d minus = poseDifference(framePoseUnder(reference, attitudes, x), nominal);
    jacobian.col(k) = (plus - minus) / (2.0 * kStep);
  }
  // The three sources are independent: the P2P fits image points, the AHRS errs per frame.
  Matrix12d sources = Matrix12d::Zero();
  sources.topLeftCorner<6, 6>() = reference_covariance;
  const Eigen::Vector3d ahrs_variance = attitudes.ahrs_sigma_rad.cwiseProduct(attitudes.ahrs_sigma_rad);
  sources.block<3, 3>(6, 6) = ahrs_variance.asDiagonal();
  sources.block<3, 3>(9, 9) = ahrs_variance.asDiagonal();
  const Matrix6d covariance = jacobian * sources * jacobian.transpose();
  return 0.5 * (covariance + covariance.transpose());
}

}  // namespace mapfix
