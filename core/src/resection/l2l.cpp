#include "mapfix/resection/l2l.hpp"

#include "lm_solver.hpp"
#include "mapfix/resection/projection.hpp"

namespace mapfix {

using namespace resection_detail;

namespace {

using Segment = L2lResection::Segment;

class L2lProblem {
 public:
  L2lProblem(const Intrinsics& k, Span<const LineObservation> lines, Span<const Segment> segments, const Pose& pose,
             const ResectionOptions& o)
      : k_(k), lines_(lines), segments_(segments), o_(o), pose_(pose) {}

  bool linearize() {
    ne_.clear();
    return evaluate<true>(pose_, &ne_.cost);
  }
  double cost() const { return ne_.cost; }
  bool solveStep(double lambda, Vector6d* delta) const { return ne_.solve(lambda, delta); }
  double tryStep(const Vector6d& delta) {
    candidate_ = retract(pose_, delta);
    double c = 0.0;
    return evaluate<false>(candidate_, &c) ? c : kInfiniteCost;
  }
  void acceptStep() { pose_ = candidate_; }
  double stateScale() const { return pose_.translation.norm(); }
  const Pose& pose() const { return pose_; }
  const Matrix6d& information() const { return ne_.h; }
  double weightedSquares() const { return ne_.weighted_sq; }

 private:
  // Signed distance (over sigma) of a projected model point to the image line, and its Jacobian.
  bool endPoint(const Pose& pose, const double* p, const LineObservation& ob, double* r,
                Eigen::Matrix<double, 1, 6>* j) const {
    if (!lineDistanceResidual(k_, pose, Eigen::Vector3d(p[0], p[1], p[2]), ob.image_line, o_.min_depth_m, r, j)) {
      return false;
    }
    const double inv_sigma = 1.0 / ob.sigma_px;
    *r *= inv_sigma;
    if (j != nullptr) *j *= inv_sigma;
    return true;
  }

  template <bool kJacobians>
  bool evaluate(const Pose& pose, double* cost) {
    for (std::size_t i = 0; i < lines_.size(); ++i) {
      Eigen::Vector2d r;
      Eigen::Matrix<double, 2, 6> j;
      Eigen::Matrix<double, 1, 6> j0, j1;
      if (!endPoint(pose, segments_[i].p0, lines_[i], &r[0], kJacobians ? &j0 : nullptr) ||
          !endPoint(pose, segments_[i].p1, lines_[i], &r[1], kJacobians ? &j1 : nullptr)) {
        return false;
      }
      if constexpr (kJacobians) {
        j << j0, j1;
        ne_.add(j, r, o_.loss, o_.robust_threshold);
      } else {
        *cost += robustLoss(o_.loss, o_.robust_threshold, r.squaredNorm());
      }
    }
    return std::isfinite(kJacobians ? ne_.cost : *cost);
  }

  Intrinsics k_;
  Span<const LineObservation> lines_;
  Span<const Segment> segments_;
  const ResectionOptions& o_;
  Pose pose_, candidate_;
  DenseNormal<6> ne_;
};

bool validLines(Span<const LineObservation> lines) {
  for (const LineObservation& ob : lines) {
    const double n = ob.image_line.head<2>().norm();
    if (!ob.line_model.isFinite() || !ob.image_line.allFinite() || !validSigma(ob.sigma_px) ||
        std::abs(n - 1.0) > 1e-6 || !(std::abs(ob.t1 - ob.t0) > 1e-9) || !std::isfinite(ob.t1 - ob.t0)) {
      return false;
    }
  }
  return true;
}

}  // namespace

Status L2lResection::init(Arena& arena, std::size_t max_lines, const ResectionOptions& options) {
  if (max_lines < 3 || options.max_iterations < 1) return Status::kInvalidArgument;
  segments_ = arena.allocate<Segment>(max_lines);
  if (segments_.size() != max_lines) return Status::kCapacityExceeded;
  options_ = options;
  initialized_ = true;
  return Status::kOk;
}

ResectionResult L2lResection::solve(const Camera& camera, Span<const LineObservation> lines, const Pose& initial) {
  const Status s = checkInputs(initialized_, lines.size(), segments_.size(), 3, initial);
  if (!ok(s)) return refused(initial, s);
  if (!validLines(lines)) return refused(initial, Status::kInvalidArgument);
  if (allParallel(lines.size(), [&](std::size_t i) { return lines[i].line_model.direction(); })) {
    return refused(initial, Status::kDegenerate, Degeneracy::kParallelLines);
  }
  for (std::size_t i = 0; i < lines.size(); ++i) {
    Eigen::Vector3d a, b;
    toTwoPoints(lines[i].line_model, lines[i].t0, lines[i].t1, &a, &b);
    Eigen::Map<Eigen::Vector3d>(segments_[i].p0) = a;
    Eigen::Map<Eigen::Vector3d>(segments_[i].p1) = b;
  }
  const Intrinsics pinhole = camera.pinhole();
  ResectionOptions stage;
  L2lProblem problem(pinhole, lines, Span<const Segment>(segments_.data(), lines.size()), initial, stage);
  ResectionResult r;
  r.camera_T_model = initial;
  if (!iterate<6>(problem, stage, options_, &r)) return r;
  r.camera_T_model = problem.pose();
  completeResult<6>(problem.information(), problem.weightedSquares(), static_cast<int>(2 * lines.size()), 6,
                    options_, &r);
  return r;
}

}  // namespace mapfix
