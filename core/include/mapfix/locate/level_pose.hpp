#pragma once
// The pose of a gravity-aligned query from bearing rays to model points: 4 degrees of freedom.
//
// The AHRS gives roll and pitch (to about a degree) and, within a sweep, yaw differences; the
// sweep's yaw offset and the position are unknown. With q = level_R_model p_model the point in
// the model's true level frame, the query's level frame sees it at
//     p_query = Rz(yaw) q - t,            (t = Rz(yaw) * camera centre in the true level frame)
// and a ray d of the point satisfies d x p_query = 0. Both terms are linear in (cos yaw, sin yaw,
// t), so two Vertical Line Features (four points) give an over-determined linear system: no
// iteration, no initial guess, and the same solver serves single frames and whole sweeps.
#include <Eigen/Core>

#include "mapfix/base/span.hpp"
#include "mapfix/geometry/pose.hpp"

namespace mapfix {

struct LevelPose {
  double yaw_rad = 0.0;
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  // A tilt correction (LocalizerConfig::refit_tilt_before_ranking): small turns (rad) about the
  // query's level x and y axes applied after Rz q - t, for a hypothesis whose AHRS roll / pitch is
  // off. Zero (default): the AHRS's 4-DoF pose, the terms above unchanged bit for bit.
  Eigen::Vector2d tilt_rad = Eigen::Vector2d::Zero();
  // The model point in the query's level frame, relative to the camera centre.
  Eigen::Vector3d toQuery(const Eigen::Matrix3d& level_R_model, const Eigen::Vector3d& p_model) const;
  // camera_T_model of a frame whose camera_R_level is known (the query's level frame).
  Pose cameraTModel(const Eigen::Matrix3d& level_R_model, const Eigen::Matrix3d& camera_R_level) const;
  // The camera centre in model coordinates.
  Eigen::Vector3d centreModel(const Eigen::Matrix3d& level_R_model) const;
};

struct BearingPoint {
  Eigen::Vector3d ray_level = Eigen::Vector3d::UnitX();  // unit, in the query's level frame
  Eigen::Vector3d p_model = Eigen::Vector3d::Zero();
};

// Linear least squares over >= 3 points (rank checked); false when degenerate or when the
// solution puts a point behind its ray.
bool solveLevelPose(Span<const BearingPoint> points, const Eigen::Matrix3d& level_R_model, LevelPose* out);

// The yaw-free inverse: from a full camera_T_model, the LevelPose of a query frame.
LevelPose levelPoseFrom(const Pose& camera_T_model, const Eigen::Matrix3d& level_R_model,
                        const Eigen::Matrix3d& camera_R_level);
// The same yaw, and t from camera_T_model's own centre. levelPoseFrom takes t as the translation
// seen in the AHRS level frame: where the pose's tilt and camera_R_level's differ by d, its centre
// is camera_T_model's turned by d about the model's origin (1 deg at 60 m: 1 m).
LevelPose levelPoseKeepingCentre(const Pose& camera_T_model, const Eigen::Matrix3d& level_R_model,
                                 const Eigen::Matrix3d& camera_R_level);

}  // namespace mapfix
