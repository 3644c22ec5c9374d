#include "mapfix/resection/p2p_float.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>

#include "lm_solver.hpp"
#include "mapfix/geometry/so3.hpp"
#include "point_checks.hpp"

namespace mapfix {

using namespace resection_detail;

namespace {

// The smallest relative step, cost change and pivot Scalar resolves, with a margin: float's
// epsilon is 1.2e-7, and the double defaults (1e-12, 1e-10) would keep a float solve rejecting
// rounding-noise steps until the damping gave up, or take a singular system for a regular one.
template <typename Scalar>
constexpr double kScalarTolerance = 64.0 * double(std::numeric_limits<Scalar>::epsilon());

// The loop's problem (see runLevenbergMarquardt): the Scalar pose of the centred model, the
// Scalar normal equations, a double interface to the shared LM control.
template <typename Scalar>
class ScalarP2pProblem {
 public:
  using V3 = Eigen::Matrix<Scalar, 3, 1>;
  using M3 = Eigen::Matrix<Scalar, 3, 3>;
  using M6 = Eigen::Matrix<Scalar, 6, 6>;
  using V6 = Eigen::Matrix<Scalar, 6, 1>;

  ScalarP2pProblem(const Intrinsics& k, Span<const ScalarPointObservation<Scalar>> points,
                   const Pose& centred, const ResectionOptions& o)
      : fx_(Scalar(k.fx)),
        fy_(Scalar(k.fy)),
        cx_(Scalar(k.cx)),
        cy_(Scalar(k.cy)),
        points_(points),
        o_(o),
        r_(centred.rotation.cast<Scalar>()),
        t_(centred.translation.cast<Scalar>()) {}

  // As P2pProblem (p2p.cpp): a candidate is linearized at once, and reused after acceptStep()
  // unless the stage's loss changed in between.
  bool linearize() {
    const bool reuse =
        candidate_linearized_ && candidate_loss_ == o_.loss && candidate_threshold_ == o_.robust_threshold;
    candidate_linearized_ = false;
    return reuse || evaluate(r_, t_, &ne_);
  }
  double cost() const { return ne_.cost; }
  bool solveStep(double lambda, VecN<6>* delta) const {
    M6 a = ne_.h;
    a.diagonal() *= Scalar(1.0 + lambda);
    const Eigen::LDLT<M6> ldlt(a);
    if (ldlt.info() != Eigen::Success) return false;
    *delta = -ldlt.solve(ne_.g).template cast<double>();
    return delta->allFinite();
  }
  double tryStep(const VecN<6>& delta) {
    // The small rotation in double, then rounded: exp is not worth a Scalar copy.
    const M3 dr = expSO3(delta.tail<3>()).cast<Scalar>();
    candidate_r_ = dr * r_;
    candidate_t_ = dr * t_ + delta.head<3>().cast<Scalar>();
    candidate_loss_ = o_.loss;
    candidate_threshold_ = o_.robust_threshold;
    return evaluate(candidate_r_, candidate_t_, &candidate_ne_) ? candidate_ne_.cost : kInfiniteCost;
  }
  void acceptStep() {
    r_ = candidate_r_;
    t_ = candidate_t_;
    ne_ = candidate_ne_;
    candidate_linearized_ = true;
  }
  double stateScale() const { return double(t_.norm()); }
  // The pose of the centred model, re-orthonormalized (Scalar products drift off SO(3)).
  Pose pose() const {
    const Eigen::Quaterniond q(r_.template cast<double>());
    return Pose(q.normalized().toRotationMatrix(), t_.template cast<double>());
  }
  MatN<6> information() const { return ne_.h.template cast<double>(); }
  double weightedSquares() const { return ne_.weighted_sq; }

 private:
  // The Scalar normal equations at (r, t), their robust cost and IRLS-weighted squares in double.
  struct Normal {
    M6 h;
    V6 g;
    double cost, weighted_sq;
  };

  bool evaluate(const M3& r, const V3& t, Normal* ne) const {
    ne->h.setZero();
    ne->g.setZero();
    ne->cost = ne->weighted_sq = 0.0;
    const Scalar min_depth = Scalar(o_.min_depth_m);
    for (const ScalarPointObservation<Scalar>& ob : points_) {
      Eigen::Matrix<Scalar, 2, 1> res;
      Eigen::Matrix<Scalar, 2, 6> j;
      if (!pinholeResidual<Scalar>(fx_, fy_, cx_, cy_, r, t, ob.p_centred, ob.uv_undistorted_px, min_depth,
                                   &res, &j)) {
        return false;
      }
      res = ob.sqrt_information * res;
      j = ob.sqrt_information * j;
      const double s = double(res.squaredNorm());
      const double w = robustWeight(o_.loss, o_.robust_threshold, s);
      ne->cost += robustLoss(o_.loss, o_.robust_threshold, s);
      ne->weighted_sq += w * s;
      ne->h.noalias() += Scalar(w) * j.transpose() * j;
      ne->g.noalias() += Scalar(w) * j.transpose() * res;
    }
    return std::isfinite(ne->cost);
  }

  Scalar fx_, fy_, cx_, cy_;
  Span<const ScalarPointObservation<Scalar>> points_;
  const ResectionOptions& o_;
  M3 r_, candidate_r_;
  V3 t_, candidate_t_;
  Normal ne_{}, candidate_ne_{};
  bool candidate_linearized_ = false;
  RobustLoss candidate_loss_ = RobustLoss::kNone;
  double candidate_threshold_ = 0.0;
};

// Double to Scalar once per solve: centroid, undistortion, lens Jacobian. False when a pixel
// cannot be undistorted.
template <typename Scalar>
bool prepare(const Camera& camera, Span<const PointObservation> points,
             Span<ScalarPointObservation<Scalar>> out, Eigen::Vector3d* centroid) {
  const Intrinsics& k = camera.intrinsics();
  *centroid = Eigen::Vector3d::Zero();
  for (const PointObservation& ob : points) *centroid += ob.p_model;
  *centroid /= double(points.size());
  const bool distorted = !k.distortion.isZero();
  const Eigen::Matrix2d focal = Eigen::Vector2d(k.fx, k.fy).asDiagonal();
  const Eigen::Matrix2d focal_inv = Eigen::Vector2d(1.0 / k.fx, 1.0 / k.fy).asDiagonal();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const PointObservation& ob = points[i];
    Eigen::Vector2d n((ob.uv_px.x() - k.cx) / k.fx, (ob.uv_px.y() - k.cy) / k.fy), undistorted = n;
    Eigen::Matrix2d lens = Eigen::Matrix2d::Identity();
    if (distorted) {
      if (!camera.undistort(n, &undistorted)) return false;
      lens = focal * distortionJacobian(k.distortion, undistorted) * focal_inv;  // J_D in pixels
    }
    ScalarPointObservation<Scalar>& s = out[i];
    s.p_centred = (ob.p_model - *centroid).cast<Scalar>();
    s.uv_undistorted_px =
        Eigen::Vector2d(k.fx * undistorted.x() + k.cx, k.fy * undistorted.y() + k.cy).cast<Scalar>();
    s.sqrt_information = (lens / ob.sigma_px).cast<Scalar>();
  }
  return true;
}

}  // namespace

template <typename Scalar>
std::size_t ScalarP2pResection<Scalar>::arenaBytes(std::size_t max_points) {
  return max_points * sizeof(ScalarPointObservation<Scalar>) + alignof(std::max_align_t);
}

template <typename Scalar>
Status ScalarP2pResection<Scalar>::init(Arena& arena, std::size_t max_points,
                                        const ResectionOptions& options) {
  if (max_points < 3 || options.max_iterations < 1) return Status::kInvalidArgument;
  scratch_ = arena.allocate<ScalarPointObservation<Scalar>>(max_points);
  if (scratch_.size() != max_points) return Status::kCapacityExceeded;
  options_ = options;
  options_.step_tolerance = std::max(options.step_tolerance, kScalarTolerance<Scalar>);
  options_.cost_tolerance = std::max(options.cost_tolerance, kScalarTolerance<Scalar>);
  // A singular normal matrix accumulated in Scalar keeps pivots of Scalar's rounding size.
  options_.rank_tolerance = std::max(options.rank_tolerance, kScalarTolerance<Scalar>);
  initialized_ = true;
  return Status::kOk;
}

template <typename Scalar>
ResectionResult ScalarP2pResection<Scalar>::solve(const Camera& camera, Span<const PointObservation> points,
                                                  const Pose& initial) const {
  const Status s = checkInputs(initialized_, points.size(), scratch_.size(), 3, initial);
  if (!ok(s))
    return refused(initial, s,
                   s == Status::kDegenerate ? Degeneracy::kTooFewObservations : Degeneracy::kNone);
  if (!validPoints(points) || !camera.intrinsics().isValid())
    return refused(initial, Status::kInvalidArgument);
  const Degeneracy spread = pointSpread(points, false);
  if (spread != Degeneracy::kNone) return refused(initial, Status::kDegenerate, spread);
  Eigen::Vector3d c;
  const Span<ScalarPointObservation<Scalar>> obs(scratch_.data(), points.size());
  if (!prepare<Scalar>(camera, points, obs, &c)) return refused(initial, Status::kInvalidArgument);
  // camera_T_centred = camera_T_model * translate(c): t' = t + R c.
  const Pose centred(initial.rotation, initial.translation + initial.rotation * c);
  ResectionOptions stage;
  ScalarP2pProblem<Scalar> problem(camera.intrinsics(), Span<const ScalarPointObservation<Scalar>>(obs),
                                   centred, stage);
  ResectionResult r;
  r.camera_T_model = initial;
  if (!iterate<6>(problem, stage, options_, &r)) return r;
  const Pose solved = problem.pose();
  r.camera_T_model = Pose(solved.rotation, solved.translation - solved.rotation * c);
  // The covariance of delta is the same for both frames: the update acts in the camera frame.
  completeResult<6>(problem.information(), problem.weightedSquares(), int(2 * points.size()), 6, options_,
                    &r);
  return r;
}

template class ScalarP2pResection<float>;
template class ScalarP2pResection<double>;

}  // namespace mapfix
