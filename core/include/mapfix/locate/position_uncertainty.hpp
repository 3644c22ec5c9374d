#pragma once
// How well a resected pose's POSITION is fixed by the geometry of its control points, with a map
// that is itself only accurate to map_sigma_m (issue 7, the outdoor block: the map is off by ~0.2 m).
//
// The resection's own covariance scales with its residuals: a pose that absorbs the map's error fits
// its points well and reports a small covariance. Here each control point's image sigma is the
// resection's pixel sigma combined with what a model point off by map_sigma_m (across the ray)
// moves it at its depth, fx x map_sigma_m / z, and the covariance is the inverse of the
// Gauss-Newton information of the pose at the solution. A frame whose corners are few, far and
// close together in the image (a sweep's one-frame P2P on a street) has a large position standard
// deviation even when its residuals are small: its pose can slide along the street.
//
// Pure functions: fixed-size Eigen only, nothing allocated.
#include "mapfix/base/span.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/locate/level_pose.hpp"
#include "mapfix/locate/sweep_pose.hpp"
#include "mapfix/resection/p2p.hpp"

namespace mapfix {

// One frame's 6-DoF pose (the P2P parametrisation, resection/types.hpp) from `points` (their sigma
// is ignored: sigma_px is used): the camera centre's standard deviation, sqrt of the trace of its
// 3x3 covariance; +infinity when the information is singular or a point is behind the camera.
double framePositionStd(const Camera& camera, const Pose& camera_T_model, Span<const PointObservation> points,
                        double sigma_px, double map_sigma_m);

// A sweep's 4-DoF level pose (yaw, t; each frame's rotation held where the all-frames resection
// put it, an optimistic bound) from the control points of all its frames, frame_poses[f] the
// camera_T_model of frame f: the level translation's standard deviation, likewise.
double sweepPositionStd(const Camera& camera, const LevelPose& pose, const Eigen::Matrix3d& level_R_model,
                        Span<const Pose> frame_poses, Span<const SweepControlPoint> points, double sigma_px,
                        double map_sigma_m);

}  // namespace mapfix
