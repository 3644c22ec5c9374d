#include "mapfix/resection/p2p.hpp"

#include "lm_solver.hpp"
#include "mapfix/resection/p2p_float.hpp"
#include "mapfix/resection/projection.hpp"
#include "point_checks.hpp"

namespace mapfix {

using namespace resection_detail;

namespace {

// N = 6: pose only; N = 12: pose then (f, cx, cy, k1, k2, k3).
template <int N>
class P2pProblem {
 public:
  P2pProblem(const Intrinsics& k, Span<const PointObservation> points, const Pose& pose,
             const ResectionOptions& o)
      : base_(k), points_(points), o_(o), pose_(pose), intrinsics_(intrinsicsVector(k)) {}

  // Gauss-Newton steps are nearly always accepted, so a candidate is evaluated with its Jacobians
  // at once and the linearization after acceptStep() reuses them (unless the stage's loss changed
  // in between): one pass over the points per step instead of two.
  bool linearize() {
    if (candidate_linearized_ && candidate_loss_ == o_.loss && candidate_threshold_ == o_.robust_threshold) {
      candidate_linearized_ = false;
      return true;
    }
    candidate_linearized_ = false;
    ne_.clear();
    return evaluate<true>(pose_, intrinsics_, &ne_, nullptr);
  }
  double cost() const { return ne_.cost; }
  bool solveStep(double lambda, VecN<N>* delta) const { return ne_.solve(lambda, delta); }
  double tryStep(const VecN<N>& delta) {
    candidate_ = retract(pose_, delta.template head<6>());
    candidate_intrinsics_ = intrinsics_;
    if constexpr (N == 12) candidate_intrinsics_ += delta.template tail<6>();
    candidate_ne_.clear();
    candidate_loss_ = o_.loss;
    candidate_threshold_ = o_.robust_threshold;
    return evaluate<true>(candidate_, candidate_intrinsics_, &candidate_ne_, nullptr) ? candidate_ne_.cost
                                                                                      : kInfiniteCost;
  }
  void acceptStep() {
    pose_ = candidate_;
    intrinsics_ = candidate_intrinsics_;
    ne_ = candidate_ne_;
    candidate_linearized_ = true;
  }
  double stateScale() const { return pose_.translation.norm() + (N == 12 ? intrinsics_.norm() : 0.0); }
  const Pose& pose() const { return pose_; }
  const MatN<N>& information() const { return ne_.h; }
  double weightedSquares() const { return ne_.weighted_sq; }
  Intrinsics intrinsics() const { return withIntrinsicsVector(base_, intrinsics_); }

 private:
  // With kJacobians the normal equations (and their robust cost) into *ne, else the robust cost
  // into *cost, at (pose, intrinsics).
  template <bool kJacobians>
  bool evaluate(const Pose& pose, const Vector6dIntrinsics& iv, DenseNormal<N>* ne, double* cost) {
    const Intrinsics k = N == 12 ? withIntrinsicsVector(base_, iv) : base_;
    if (!(k.fx > 0.0) || !(k.fy > 0.0)) return false;
    // Pose only without distortion (the common case): the pinhole residual, same values, a
    // third cheaper than the general projection with its distortion Jacobians.
    const bool pinhole = N == 6 && k.distortion.isZero();
    for (const PointObservation& ob : points_) {
      Eigen::Vector2d r;
      Matrix26d j_pose, j_k;
      const bool in_front = pinhole ? pinholeResidual<double>(
                                          k.fx, k.fy, k.cx, k.cy, pose.rotation, pose.translation, ob.p_model,
                                          ob.uv_px, o_.min_depth_m, &r, kJacobians ? &j_pose : nullptr)
                                    : reprojectionResidual(k, pose, ob.p_model, ob.uv_px, o_.min_depth_m, &r,
                                                           kJacobians ? &j_pose : nullptr,
                                                           (kJacobians && N == 12) ? &j_k : nullptr);
      if (!in_front) return false;
      const double inv_sigma = 1.0 / ob.sigma_px;
      r *= inv_sigma;
      if constexpr (kJacobians) {
        Eigen::Matrix<double, 2, N> j;
        j.template leftCols<6>() = inv_sigma * j_pose;
        if constexpr (N == 12) j.template rightCols<6>() = inv_sigma * j_k;
        ne->add(j, r, o_.loss, o_.robust_threshold);
      } else {
        *cost += robustLoss(o_.loss, o_.robust_threshold, r.squaredNorm());
      }
    }
    return std::isfinite(kJacobians ? ne->cost : *cost);
  }

  Intrinsics base_;
  Span<const PointObservation> points_;
  const ResectionOptions& o_;
  Pose pose_, candidate_;
  Vector6dIntrinsics intrinsics_, candidate_intrinsics_;
  DenseNormal<N> ne_, candidate_ne_;
  bool candidate_linearized_ = false;
  RobustLoss candidate_loss_ = RobustLoss::kNone;
  double candidate_threshold_ = 0.0;
};

template <int N>
ResectionResult solveP2p(const Intrinsics& k, Span<const PointObservation> points, const Pose& initial,
                         const ResectionOptions& o, Intrinsics* estimated, MatN<N>* full_covariance) {
  if (!validPoints(points) || !k.isValid()) return refused(initial, Status::kInvalidArgument);
  const Degeneracy spread = pointSpread(points, N == 12);
  if (spread != Degeneracy::kNone) return refused(initial, Status::kDegenerate, spread);
  ResectionOptions stage;
  P2pProblem<N> problem(k, points, initial, stage);
  ResectionResult r;
  r.camera_T_model = initial;
  if (!iterate<N>(problem, stage, o, &r)) return r;
  r.camera_T_model = problem.pose();
  if (estimated != nullptr) *estimated = problem.intrinsics();
  completeResult<N>(problem.information(), problem.weightedSquares(), static_cast<int>(2 * points.size()), N,
                    o, &r, full_covariance);
  return r;
}

}  // namespace

Status P2pResection::init(std::size_t max_points, const ResectionOptions& options) {
  if (max_points < 3 || options.max_iterations < 1) return Status::kInvalidArgument;
  max_points_ = max_points;
  options_ = options;
  initialized_ = true;
  return Status::kOk;
}

ResectionResult P2pResection::solve(const Camera& camera, Span<const PointObservation> points,
                                    const Pose& initial) const {
  const Status s = checkInputs(initialized_, points.size(), max_points_, 3, initial);
  if (!ok(s))
    return refused(initial, s,
                   s == Status::kDegenerate ? Degeneracy::kTooFewObservations : Degeneracy::kNone);
  return solveP2p<6>(camera.intrinsics(), points, initial, options_, nullptr, nullptr);
}

ResectionResult P2pResection::solveWithIntrinsics(const Intrinsics& initial_intrinsics,
                                                  Span<const PointObservation> points, const Pose& initial,
                                                  IntrinsicsEstimate* estimate) const {
  const Status s = checkInputs(initialized_, points.size(), max_points_, 7, initial);
  if (!ok(s))
    return refused(initial, s,
                   s == Status::kDegenerate ? Degeneracy::kTooFewObservations : Degeneracy::kNone);
  MatN<12> covariance = MatN<12>::Zero();
  Intrinsics k = initial_intrinsics;
  ResectionResult r = solveP2p<12>(initial_intrinsics, points, initial, options_, &k, &covariance);
  if (estimate != nullptr) {
    estimate->intrinsics = k;
    estimate->std_dev = covariance.bottomRightCorner<6, 6>().diagonal().cwiseMax(0.0).cwiseSqrt();
  }
  return r;
}

}  // namespace mapfix
