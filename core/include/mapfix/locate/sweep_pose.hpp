#pragma once
// The pose of a yaw sweep from the control points of ALL its frames (issue 7, rooms).
//
// A sweep is K frames from one spot. The AHRS gives each frame's roll and pitch to about a degree
// and the yaw differences between frames to about a degree; the sweep's yaw offset is unknown. A
// one-frame P2P fits that frame's tilt and leaves the other frames on the AHRS; here one robust
// (Huber, IRLS) Gauss-Newton / Levenberg-Marquardt solve fits
//     the sweep's 4-DoF level pose (yaw, t; level_pose.hpp)  and
//     per frame a small rotation delta_f of its level frame (level axes: x, y tilt, z yaw),
//     each held to the AHRS by a prior of sigma tilt_sigma_rad / yaw_sigma_rad (an axis not
//     estimated keeps the AHRS value, and its sigma still enters the frame's covariance),
// to the corner ends of every frame: frame f sees p_model at
//     p_camera = camera_R_level_f * exp(delta_f) * (Rz(yaw) level_R_model p_model - t),
// and the residual is its projection minus the observation in undistorted pixels / sigma_px, as the
// P2P's. Optionally also to the matched lines of every frame (SweepLineObservation): the signed
// distances of the model edge's two projected end points to the detected image line (the L2L's
// residual, resection/projection.hpp), over line_sigma_px, one Huber weight per line. A vertical
// line's image position fixes its frame's yaw and its image direction the roll; a frame's pitch
// needs a corner or lines spread across the image (their convergence), or (SweepDirectionObservation)
// image segments of horizontal model structure along a known direction d: such a segment points at
// the vanishing point K camera_R_model d, which moves with the pitch. Its residual is the distance of
// one end point to the line through the segment's middle and the vanishing point (undistorted
// pixels, homogeneous: a vanishing point at infinity is a direction), over line_sigma_px, Huber; it
// fixes rotation only. The normal matrix is an arrow (4 shared unknowns, 3 per frame): the frames are
// eliminated by their Schur complement, so the solve is fixed-size whatever K, and nothing is allocated after
// init().
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/locate/level_pose.hpp"
#include "mapfix/locate/locate_types.hpp"
#include "mapfix/resection/types.hpp"

namespace mapfix {

struct SweepControlPoint {
  Eigen::Vector3d p_model = Eigen::Vector3d::Zero();
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  // distorted (raw) pixel in its frame
  std::uint32_t frame = 0;
};

// A frame's detected line (undistorted pixels: a u + b v + c = 0, a^2 + b^2 = 1, imageLineThrough)
// matched to the model edge from top_model to bottom_model.
struct SweepLineObservation {
  Eigen::Vector3d top_model = Eigen::Vector3d::Zero();
  Eigen::Vector3d bottom_model = Eigen::Vector3d::Zero();
  Eigen::Vector3d image_line = Eigen::Vector3d::Zero();
  std::uint32_t frame = 0;
};

// A frame's image segment (undistorted pixels) attributed to the horizontal model direction d (unit).
struct SweepDirectionObservation {
  Eigen::Vector3d direction_model = Eigen::Vector3d::UnitX();
  Eigen::Vector2d end_px[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  std::uint32_t frame = 0;
};

// The vanishing-point residual in pixels: end_px[1]'s signed distance to the line through the
// segment's middle and the image of direction_camera (false: the vanishing point is the middle).
bool vanishingResidual(const Intrinsics& pinhole, const Eigen::Vector3d& direction_camera,
                       const SweepDirectionObservation& o, double* residual_px);

struct SweepPoseOptions {
  double sigma_px = 1.0;        // of each image coordinate
  double line_sigma_px = 1.0;   // of each end point's distance to its image line
  double huber_threshold = 1.345;  // in sigmas, as the P2P's
  double tilt_sigma_rad = 0.01745;  // AHRS roll / pitch error (~1 deg), > 0
  double yaw_sigma_rad = 0.01745;   // AHRS yaw-difference error within the sweep, > 0
  bool estimate_tilt = true;        // false: each frame keeps its AHRS roll / pitch
  bool estimate_yaw = true;         // false: each frame keeps its AHRS yaw difference
  // Frames fixed by a line or two and the pitch prior converge slowly (rooms: 16-200 iterations).
  int max_iterations = 300;
  double min_depth_m = 1e-3;
  // The reported covariance only (frameReportedCovariance; the solve and frameCovariance ignore it):
  // each control point's and line end's own map error across the ray (metres; 0: none). A frame's
  // few corners fix its rotation exactly, whatever their error, so its residuals cannot show it.
  double report_map_point_sigma_m = 0.0;
};

struct SweepPoseResult {
  Status status = Status::kInvalidArgument;  // kOk: converged
  LevelPose pose;
  // sqrt(sigma0^2) * sigma_px, sigma0^2 = weighted squares (points, lines, directions and priors)
  // / (2 n + 2 l + d - 4)
  double rms_px = 0.0;
  int iterations = 0;
  std::size_t points = 0, lines = 0, directions = 0;
};

class SweepPose {
 public:
  static std::size_t arenaBytes(std::size_t max_frames);
  [[nodiscard]] Status init(std::size_t max_frames, Arena* arena);
  std::size_t maxFrames() const { return frames_.size(); }

  // Refines `initial` (the linear 4-DoF pose) on >= 4 control points and any lines; frames[f].camera_R_level
  // is frame f's AHRS attitude. After kOk, framePose() and frameCovariance() hold every frame's result.
  SweepPoseResult solve(
      const Camera& camera, Span<const SweepControlPoint> points, Span<const QueryFrame> frames,
      const Eigen::Matrix3d& level_R_model, const LevelPose& initial, const SweepPoseOptions& options,
      Span<const SweepLineObservation> lines = Span<const SweepLineObservation>(),
      Span<const SweepDirectionObservation> directions = Span<const SweepDirectionObservation>());
  // camera_T_model of frame f, with its fitted rotation correction.
  const Pose& framePose(std::size_t f) const { return frames_[f].pose; }
  // Its covariance, parametrised as the P2P's (resection/types.hpp: delta = (dt, dw), camera frame),
  // i.e. what Tracker::start takes. Both the images' and the AHRS priors' parts scaled by the fit's
  // sigma0^2 (what the frame-attitude refusal read until session 11).
  const Matrix6d& frameCovariance(std::size_t f) const { return frames_[f].covariance; }
  // The same with only the images' part scaled by sigma0^2 (and each point's map error,
  // report_map_point_sigma_m, added to its sigma) and the AHRS priors at their own sigma
  // (tilt_sigma_rad, yaw_sigma_rad): the AHRS error does not shrink when the images fit well, and a
  // frame whose pitch only the prior fixes keeps the AHRS's sigma. What a filter should be told.
  const Matrix6d& frameReportedCovariance(std::size_t f) const { return frames_[f].reported_covariance; }
  // The same without report_map_point_sigma_m (that one tunes the report, not a test): what the
  // localizer's frame-attitude refusal reads. frameReportedCovariance() when that is 0; infinite when
  // it cannot be solved (sigma0 0), where the report falls back to frameCovariance().
  const Matrix6d& frameAttitudeCovariance(std::size_t f) const { return frames_[f].attitude_covariance; }
  // The fitted rotation correction of frame f (level axes, radians).
  const Eigen::Vector3d& frameCorrection(std::size_t f) const { return frames_[f].delta; }

 private:
  using Vector4d = Eigen::Matrix<double, 4, 1>;
  using Matrix4d = Eigen::Matrix<double, 4, 4>;
  using Matrix43d = Eigen::Matrix<double, 4, 3>;
  using Matrix34d = Eigen::Matrix<double, 3, 4>;
  struct FrameState {
    Eigen::Vector3d delta = Eigen::Vector3d::Zero(), saved = Eigen::Vector3d::Zero();
    Eigen::Matrix3d b = Eigen::Matrix3d::Zero();  // per-frame block of the normal matrix
    Matrix43d w = Matrix43d::Zero();              // coupling with (yaw, t)
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    Eigen::Matrix3d b_inverse = Eigen::Matrix3d::Zero();  // of the (damped) block, for back-substitution
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    Pose pose;
    Matrix6d covariance = Matrix6d::Zero(), reported_covariance = Matrix6d::Zero();
    Matrix6d attitude_covariance = Matrix6d::Zero();
  };
  struct Problem;

  bool linearize(const Problem& p);
  bool addPoint(const Problem& p, const SweepControlPoint& c);
  bool addLine(const Problem& p, const SweepLineObservation& l);
  bool addDirection(const Problem& p, const SweepDirectionObservation& d);
  // d p_c / d (yaw, t) and d p_c / d delta_f of frame f's camera-frame point (rq = Rz(yaw) q, u = rq - t).
  void pointJacobians(const Problem& p, std::uint32_t f, const Eigen::Vector3d& rq, const Eigen::Vector3d& u,
                      Matrix34d* d_pc_d_x, Eigen::Matrix3d* d_pc_d_delta) const;
  // R whitened residuals of frame f, one Huber weight, into the arrow normal equations.
  template <int R>
  void accumulate(const Problem& p, std::uint32_t f, const Eigen::Matrix<double, R, 1>& r,
                  const Eigen::Matrix<double, R, 4>& jx, const Eigen::Matrix<double, R, 3>& jd,
                  double map_variance);
  double mapVariance(const Problem& p, double depth_m, double inv_sigma) const;
  void addPriors(const Problem& p);
  // The frames eliminated: S = A - sum W B^-1 W^T (damped by lambda) into *s, the step of (yaw, t)
  // into *dx and every frame's step; false when S is singular.
  bool reducedSystem(const Problem& p, double lambda, Matrix4d* s, Vector4d* dx);
  void saveState(const Problem& p, LevelPose* saved);
  void applyStep(const Problem& p, const Vector4d& dx, double sign);
  void finishFrames(const Problem& p, const Matrix4d& cov_x, double sigma0_sq);
  Matrix6d frameCovarianceOf(const Problem& p, std::size_t f, const Matrix4d& cov_x, double sigma0_sq) const;
  // Linearises again with the images' information over sigma0_sq: frameReportedCovariance() and
  // frameAttitudeCovariance() (once more without the points' map error when it is set).
  void reportFrames(const Problem& p, double sigma0_sq);
  bool reportInto(const Problem& p, double sigma0_sq, Matrix6d FrameState::*covariance);  // false: not solved

  Span<FrameState> frames_;
  Matrix4d a_ = Matrix4d::Zero();  // (yaw, t) block
  Vector4d b_ = Vector4d::Zero();
  double cost_ = 0.0, weighted_sq_ = 0.0;
  bool reporting_ = false;  // reportFrames(): the images' residuals weighted as reported
  bool report_map_points_ = true;  // reportFrames(): with report_map_point_sigma_m
  double report_sigma0_sq_ = 1.0;
  LevelPose pose_;
};

}  // namespace mapfix
