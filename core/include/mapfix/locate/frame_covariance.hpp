#pragma once
// The covariance of a one-frame-resection sweep's other frames (docs/LOCALIZATION.md section 1,
// "The covariance of a sweep's frames").
//
// Such a sweep resects one frame (the reference, a P2P pose with its covariance) and gives every
// other frame f the reference's level pose under f's own AHRS attitude
// (LevelPose::cameraTModel(level_R_model, camera_R_level_f)). Frame f's pose error therefore has
// three independent sources: the reference's P2P delta, the reference's AHRS attitude (through
// levelPoseFrom: its yaw and, since the level translation is the camera centre seen in the
// reference's level frame, its position), and frame f's own AHRS attitude. Each AHRS attitude is
// off by a rotation delta in its level frame, camera_R_level_true = camera_R_level exp(delta),
// delta ~ N(0, diag(sigma^2)) -- the model of SweepPose's priors (sweep_pose.hpp).
#include <Eigen/Core>

#include "mapfix/geometry/pose.hpp"
#include "mapfix/resection/types.hpp"

namespace mapfix {

struct SweepFrameAttitudes {
  Eigen::Matrix3d level_R_model = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d reference_camera_R_level = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d frame_camera_R_level = Eigen::Matrix3d::Identity();
  // Of each frame's AHRS error about its level frame's x, y (tilt) and z (yaw difference), radians.
  Eigen::Vector3d ahrs_sigma_rad = Eigen::Vector3d::Zero();
  // The level pose as the localizer takes it (LocalizerConfig::sweep_level_pose_keeps_centre):
  // levelPoseKeepingCentre, else levelPoseFrom.
  bool keeps_centre = false;
};

// Frame f's 6x6 covariance of the delta (dt, dw) of its pose (resection/types.hpp), from the
// reference's P2P pose and covariance: first order, the Jacobian by central differences (no heap).
Matrix6d sweepFrameCovariance(const Pose& reference, const Matrix6d& reference_covariance,
                              const SweepFrameAttitudes& attitudes);

}  // namespace mapfix
