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
#include <cstdint>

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
// camera_T_model of frame f: the level translation's standard deviation, likewise. frame_posed
// (empty: every frame) leaves out the points of frames with 0 (sweep_unfixed_frames_unposed): their
// rotation is not fixed, so holding it would count their points as fixing the level pose alone.
double sweepPositionStd(const Camera& camera, const LevelPose& pose, const Eigen::Matrix3d& level_R_model,
                        Span<const Pose> frame_poses, Span<const SweepControlPoint> points, double sigma_px,
                        double map_sigma_m,
                        Span<const std::uint8_t> frame_posed = Span<const std::uint8_t>());

// What the map's error adds to a resected pose's covariance (LocalizerConfig::covariance_map_sigma_m).
// The resection's own covariance is scaled by its residuals (sigma0), so it already holds the part of
// the map's error that differs from point to point; what leaves no residual is the error the seen map
// shares: the block (a building, a room) moved rigidly. Modelled as real maps and the simulator's
// surveyed maps have it (io::perturbMesh): a translation of map_sigma_m per model axis and a turn of
// map_sigma_m / (2 r) per axis about the control points' centroid, r their RMS distance from it.
// Translating every model point moves the camera centre by the same and leaves its rotation; the
// turn phi (camera axes) moves the pose by dw = -phi, dt = -[c_c]x phi, c_c the centroid in the camera
// frame. Returned as a 6x6 covariance of the P2P's delta (dt, dw) (resection/types.hpp), to add.
struct ControlPointSpread {
  Eigen::Vector3d centroid_model = Eigen::Vector3d::Zero();
  double radius_m = 0.0;  // RMS distance from the centroid; 0 with fewer than two points
};
ControlPointSpread controlPointSpread(Span<const PointObservation> points);
ControlPointSpread controlPointSpread(Span<const SweepControlPoint> points);
// Zero when map_sigma_m is not > 0; only the translation when the spread has no radius.
Matrix6d mapCovariance(const Pose& camera_T_model, const ControlPointSpread& spread, double map_sigma_m);
// Adds it to every frame's covariance (covariances[f] of poses[f]: a sweep's frames see one map);
// nothing at all when map_sigma_m is not > 0, so the covariances stay bit for bit the resection's.
void addMapCovariance(Span<const Pose> poses, const ControlPointSpread& spread, double map_sigma_m,
                      Span<Matrix6d> covariances);

// A least-squares resection's covariance is sigma0^2 times its inverse information, sigma0 = rms_px
// (in units of the observations' sigma, 1 px in the localizer). With a handful of points sigma0 is
// itself a noisy estimate: a chance close fit reports a pose as many times too sure. This returns the
// covariance as if the fit's RMS were max(rms_px, min_rms_px); unchanged when min_rms_px is not > 0
// or rms_px is not > 0 (an exact fit's zero covariance cannot be rescaled).
Matrix6d resectionCovarianceWithMinRms(const Matrix6d& covariance, double rms_px, double min_rms_px);

}  // namespace mapfix
