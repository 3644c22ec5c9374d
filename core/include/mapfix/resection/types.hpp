#pragma once
// What the three space resections (P2P, P2L, L2L; seed section 6.5) share: options, the robust
// losses for IRLS, the summary of why a solve stopped, and the pose covariance with the standard
// deviations the seed's Tables 6.2 and 6.5 report.
//
// Pose parametrisation (all three solvers, CV convention camera_T_model = [R | t]): a 6-vector
// delta = (dt, dw) in the CAMERA frame updates the pose as R <- exp(dw) R, t <- exp(dw) t + dt, so a
// camera-frame point moves by dp_c = dt - [p_c]x dw. The covariance is of this delta.
#include <Eigen/Core>
#include <cstdint>

#include "mapfix/base/status.hpp"
#include "mapfix/geometry/pose.hpp"

namespace mapfix {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

enum class RobustLoss : std::uint8_t { kNone, kHuber, kTukey };

struct ResectionOptions {
  int max_iterations = 50;
  // Converged when the step's norm falls below step_tolerance * (1 + |t|) (metres and radians,
  // plus intrinsics when estimated), or the cost decreases by less than cost_tolerance relatively.
  double step_tolerance = 1e-12;
  double cost_tolerance = 1e-10;
  RobustLoss loss = RobustLoss::kNone;
  // In units of each observation's sigma: 1.345 (Huber) and 4.685 (Tukey) are 95 % efficient.
  double robust_threshold = 1.345;
  // true: sigma0^2 = 1, the observation sigmas are trusted (what a filter downstream wants);
  // false: sigma0^2 = weighted residual square sum / redundancy, the seed's least-squares report.
  bool a_priori_variance = false;
  double min_depth_m = 1e-6;       // cheirality: model points must stay in front of the camera
  double rank_tolerance = 1e-10;   // smallest eigenvalue / largest of the Jacobi-scaled normal matrix
};

// Why a solve was refused or stopped as degenerate.
enum class Degeneracy : std::uint8_t {
  kNone,
  kTooFewObservations,
  kCollinearPoints,
  kCoplanarPoints,  // interior orientation from one view needs depth spread
  kParallelLines,
  kRankDeficient,  // the (reduced) normal matrix is singular at the solution
};

struct ResectionSummary {
  // kOk: converged; kNotConverged: iteration limit; kDegenerate (see degeneracy); kDiverged: no
  // step lowers the cost although it is not at a minimum, or the state became non-finite;
  // kInvalidArgument: bad input or an initial pose that puts points behind the camera;
  // kCapacityExceeded: more observations than init() sized for.
  Status status = Status::kInvalidArgument;
  Degeneracy degeneracy = Degeneracy::kNone;
  int iterations = 0;      // accepted + rejected steps
  int rejected_steps = 0;  // steps that raised the cost (Levenberg-Marquardt damping grew)
  double initial_cost = 0.0;  // sum of robust losses of the whitened residuals
  double final_cost = 0.0;
  double sigma0_sq = 1.0;  // variance factor used for the covariance
  int redundancy = 0;      // observations minus unknowns
};

struct PoseStdDev {
  Eigen::Vector3d position_model_m = Eigen::Vector3d::Zero();  // camera centre, model axes
  double position_3d_m = 0.0;                                  // sqrt of the trace
  Eigen::Vector3d rotation_camera_rad = Eigen::Vector3d::Zero();  // small rotations about camera axes
  Eigen::Vector3d rotation_model_rad = Eigen::Vector3d::Zero();   // the same about model axes
};

struct ResectionResult {
  Pose camera_T_model;
  Matrix6d covariance = Matrix6d::Zero();  // of delta = (dt, dw), see above; zero unless kOk
  PoseStdDev std_dev;
  ResectionSummary summary;
  bool ok() const { return summary.status == Status::kOk; }
};

// The update described above, and its inverse: retract(b, poseDifference(a, b)) == a.
Pose retract(const Pose& camera_T_model, const Vector6d& delta);
Vector6d poseDifference(const Pose& a, const Pose& b);
// Camera centre C = -R^T t moves by -R^T dt (dw drops out), so Cov(C) = R^T Cov(dt) R.
PoseStdDev poseStdDev(const Pose& camera_T_model, const Matrix6d& covariance);

// IRLS: the weight rho'(s) and loss rho(s) of a squared whitened residual norm s, threshold k.
double robustWeight(RobustLoss loss, double k, double s);
double robustLoss(RobustLoss loss, double k, double s);

// Image line a u + b v + c = 0 through two pixels, scaled to a^2 + b^2 = 1 so it gives signed
// distances in pixels; zero when the points coincide.
Eigen::Vector3d imageLineThrough(const Eigen::Vector2d& uv0, const Eigen::Vector2d& uv1);

}  // namespace mapfix
