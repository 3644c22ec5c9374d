#include "mapfix/resection/p2l.hpp"

#include <Eigen/Cholesky>
#include <algorithm>

#include "lm_solver.hpp"
#include "mapfix/resection/projection.hpp"

namespace mapfix {

using namespace resection_detail;

namespace {

using PointState = P2lResection::PointState;
using LineState = P2lResection::LineState;
// A point whose t carries (almost) no information (zero robust weight, or a ray along its line)
// keeps its t and drops out of the elimination instead of dividing by ~0.
constexpr double kMinTInformation = 1e-18;

class P2lProblem {
 public:
  P2lProblem(const Intrinsics& k, Span<const LinePointObservation> obs, Span<const LineState> lines,
             Span<PointState> points, Span<const PointObservation> fixed, const Pose& pose, const ResectionOptions& o)
      : k_(k), obs_(obs), lines_(lines), points_(points), fixed_(fixed), o_(o), pose_(pose) {}

  bool linearize();
  double addPoseBlock(const Eigen::Vector2d& r, const Matrix26d& jp);
  double cost() const { return cost_; }
  bool solveStep(double lambda, Vector6d* delta);
  double tryStep(const Vector6d& delta);
  void acceptStep() {
    pose_ = candidate_;
    for (PointState& p : points_) p.t = p.t_candidate;
  }
  double stateScale() const { return pose_.translation.norm(); }
  const Pose& pose() const { return pose_; }
  double weightedSquares() const { return weighted_sq_; }
  Matrix6d information() const {
    Matrix6d a;
    Vector6d unused;
    reduce(0.0, &a, &unused);
    return a;
  }
  Span<const PointState> points() const { return Span<const PointState>(points_.data(), points_.size()); }

 private:
  // Pose block after eliminating every t: H_pp - sum b b^T / c, g_p - sum b g_t / c (damped).
  void reduce(double lambda, Matrix6d* a, Vector6d* rhs) const {
    *a = hpp_;
    a->diagonal() *= 1.0 + lambda;
    *rhs = gp_;
    for (const PointState& p : points_) {
      const double c = p.c * (1.0 + lambda);
      if (!(c > kMinTInformation)) continue;
      const Eigen::Map<const Vector6d> b(p.b);
      a->noalias() -= (b / c) * b.transpose();
      rhs->noalias() -= b * (p.gt / c);
    }
  }

  Intrinsics k_;
  Span<const LinePointObservation> obs_;
  Span<const LineState> lines_;
  Span<PointState> points_;
  Span<const PointObservation> fixed_;  // known model points (texture points), pose unknowns only
  const ResectionOptions& o_;
  Pose pose_, candidate_;
  Matrix6d hpp_;
  Vector6d gp_;
  double cost_ = 0.0, weighted_sq_ = 0.0, lambda_ = 0.0;
};

// One whitened residual pair into the pose block and the cost; returns its robust weight.
double P2lProblem::addPoseBlock(const Eigen::Vector2d& r, const Matrix26d& jp) {
  const double s = r.squaredNorm();
  const double w = robustWeight(o_.loss, o_.robust_threshold, s);
  cost_ += robustLoss(o_.loss, o_.robust_threshold, s);
  weighted_sq_ += w * s;
  hpp_.noalias() += w * jp.transpose() * jp;
  gp_.noalias() += w * jp.transpose() * r;
  return w;
}

bool P2lProblem::linearize() {
  hpp_.setZero();
  gp_.setZero();
  cost_ = weighted_sq_ = 0.0;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    PointState& p = points_[i];
    const LineState& l = lines_[obs_[i].line];
    Eigen::Vector2d r, jt;
    Matrix26d jp;
    if (!linePointResidual(k_, pose_, Eigen::Map<const Eigen::Vector3d>(l.p0), Eigen::Map<const Eigen::Vector3d>(l.d),
                           p.t, obs_[i].uv_px, o_.min_depth_m, &r, &jp, &jt)) {
      return false;
    }
    const double inv_sigma = 1.0 / obs_[i].sigma_px;
    r *= inv_sigma;
    jp *= inv_sigma;
    jt *= inv_sigma;
    const double w = addPoseBlock(r, jp);
    Eigen::Map<Vector6d>(p.b) = w * jp.transpose() * jt;
    p.c = w * jt.squaredNorm();
    p.gt = w * jt.dot(r);
  }
  for (const PointObservation& ob : fixed_) {
    Eigen::Vector2d r;
    Matrix26d jp;
    if (!reprojectionResidual(k_, pose_, ob.p_model, ob.uv_px, o_.min_depth_m, &r, &jp)) return false;
    (void)addPoseBlock(r / ob.sigma_px, jp / ob.sigma_px);
  }
  return std::isfinite(cost_);
}

bool P2lProblem::solveStep(double lambda, Vector6d* delta) {
  Matrix6d a;
  Vector6d rhs;
  reduce(lambda, &a, &rhs);
  const Eigen::LDLT<Matrix6d> ldlt(a);
  if (ldlt.info() != Eigen::Success) return false;
  *delta = -ldlt.solve(rhs);
  lambda_ = lambda;
  return delta->allFinite();
}

// Back-substitution dt_i = -(g_t + b^T dp) / c, then one exact Gauss-Newton step on each t alone
// at the candidate pose (a variable-projection flavour: t then nearly minimises its own residual,
// which makes a large pose step far less often rejected), then the candidate's cost. A robust
// weight is one scalar per point, so the 1D step is the same for every loss.
double P2lProblem::tryStep(const Vector6d& delta) {
  candidate_ = retract(pose_, delta);
  double cost = 0.0;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    PointState& p = points_[i];
    const double c = p.c * (1.0 + lambda_);
    p.t_candidate = c > kMinTInformation ? p.t - (p.gt + Eigen::Map<const Vector6d>(p.b).dot(delta)) / c : p.t;
    const LineState& l = lines_[obs_[i].line];
    const Eigen::Map<const Eigen::Vector3d> p0(l.p0), d(l.d);
    Eigen::Vector2d r, jt;
    if (!linePointResidual(k_, candidate_, p0, d, p.t_candidate, obs_[i].uv_px, o_.min_depth_m, &r, nullptr, &jt)) {
      return kInfiniteCost;
    }
    const double jtj = jt.squaredNorm();
    if (jtj > kMinTInformation) {
      p.t_candidate -= jt.dot(r) / jtj;
      if (!linePointResidual(k_, candidate_, p0, d, p.t_candidate, obs_[i].uv_px, o_.min_depth_m, &r, nullptr,
                             nullptr)) {
        return kInfiniteCost;
      }
    }
    r /= obs_[i].sigma_px;
    cost += robustLoss(o_.loss, o_.robust_threshold, r.squaredNorm());
  }
  for (const PointObservation& ob : fixed_) {
    Eigen::Vector2d r;
    if (!reprojectionResidual(k_, candidate_, ob.p_model, ob.uv_px, o_.min_depth_m, &r, nullptr)) return kInfiniteCost;
    cost += robustLoss(o_.loss, o_.robust_threshold, (r / ob.sigma_px).squaredNorm());
  }
  return std::isfinite(cost) ? cost : kInfiniteCost;
}

// t of the point on the line closest to the pixel's ray at the initial pose; a ray nearly along
// the line can put that point behind the camera, so it is then moved to just in front.
double initialT(const Camera& camera, const Pose& camera_T_model, const LineState& l, const Eigen::Vector2d& uv,
                double min_depth) {
  const Eigen::Vector3d origin = camera_T_model.originOfInverse();
  const Eigen::Vector3d ray = camera_T_model.rotation.transpose() * camera.unproject(uv);
  const Eigen::Vector3d p0 = Eigen::Map<const Eigen::Vector3d>(l.p0), d = Eigen::Map<const Eigen::Vector3d>(l.d);
  const Eigen::Vector3d w0 = p0 - origin;
  const double b = d.dot(ray), c = ray.dot(ray), e = d.dot(w0), f = ray.dot(w0);
  const double denom = c - b * b;
  double t = denom > 1e-12 * c ? (b * f - c * e) / denom : -e;  // parallel: nearest the camera
  // Depth along the line is linear in t: depth(t) = z0 + t z_d.
  const double z0 = camera_T_model.apply(p0).z(), z_d = camera_T_model.rotation.row(2).dot(d);
  const double wanted = std::max(10.0 * min_depth, 1e-2 * w0.norm());
  if (z0 + t * z_d < wanted && std::abs(z_d) > 1e-12) t = (wanted - z0) / z_d;
  return t;
}

}  // namespace

Status P2lResection::init(Arena& arena, std::size_t max_points, std::size_t max_lines,
                          const ResectionOptions& options) {
  if (max_points < 6 || max_lines < 3 || options.max_iterations < 1) return Status::kInvalidArgument;
  points_ = arena.allocate<PointState>(max_points);
  lines_ = arena.allocate<LineState>(max_lines);
  if (points_.size() != max_points || lines_.size() != max_lines) return Status::kCapacityExceeded;
  options_ = options;
  initialized_ = true;
  return Status::kOk;
}

namespace {

Status checkP2lInputs(Span<const Line3> lines, Span<const LinePointObservation> points, Degeneracy* why) {
  for (const Line3& l : lines) {
    if (!l.isFinite()) return Status::kInvalidArgument;
  }
  std::size_t used = 0, first = 0;
  bool distinct_directions = false;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const LinePointObservation& ob = points[i];
    if (ob.line >= lines.size() || !ob.uv_px.allFinite() || !validSigma(ob.sigma_px)) return Status::kInvalidArgument;
    if (i == 0) first = ob.line;
    if (lines[ob.line].direction().cross(lines[first].direction()).norm() > 1e-9) distinct_directions = true;
    bool seen = false;
    for (std::size_t k = 0; k < i && !seen; ++k) seen = points[k].line == ob.line;
    if (!seen) ++used;
  }
  *why = used < 3 ? Degeneracy::kTooFewObservations : (distinct_directions ? Degeneracy::kNone : Degeneracy::kParallelLines);
  return *why == Degeneracy::kNone ? Status::kOk : Status::kDegenerate;
}

}  // namespace

ResectionResult P2lResection::solve(const Camera& camera, Span<const Line3> lines,
                                    Span<const LinePointObservation> points, const Pose& initial,
                                    Span<LinePointEstimate> estimates, Span<const PointObservation> fixed_points) {
  Status s = checkInputs(initialized_, points.size(), points_.size(), 6, initial);
  if (ok(s) && lines.size() > lines_.size()) s = Status::kCapacityExceeded;
  if (!ok(s)) return refused(initial, s, s == Status::kDegenerate ? Degeneracy::kTooFewObservations : Degeneracy::kNone);
  Degeneracy why = Degeneracy::kNone;
  s = checkP2lInputs(lines, points, &why);
  if (!ok(s)) return refused(initial, s, why);
  for (const PointObservation& ob : fixed_points) {
    if (!ob.p_model.allFinite() || !ob.uv_px.allFinite() || !validSigma(ob.sigma_px)) {
      return refused(initial, Status::kInvalidArgument);
    }
  }
  for (std::size_t i = 0; i < lines.size(); ++i) {
    Eigen::Map<Eigen::Vector3d>(lines_[i].p0) = lines[i].point(0.0);
    Eigen::Map<Eigen::Vector3d>(lines_[i].d) = lines[i].direction();
  }
  Span<PointState> state(points_.data(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) state[i].t = initialT(camera, initial, lines_[points[i].line], points[i].uv_px, options_.min_depth_m);
  ResectionOptions stage;
  P2lProblem problem(camera.intrinsics(), points, Span<const LineState>(lines_.data(), lines.size()), state,
                     fixed_points, initial, stage);
  ResectionResult r;
  r.camera_T_model = initial;
  if (!iterate<6>(problem, stage, options_, &r)) return r;
  r.camera_T_model = problem.pose();
  const Matrix6d info = problem.information();
  const int n = static_cast<int>(points.size());
  completeResult<6>(info, problem.weightedSquares(), 2 * (n + static_cast<int>(fixed_points.size())), 6 + n, options_, &r);
  if (estimates.size() >= points.size()) {
    const double s0 = r.summary.sigma0_sq;
    const bool have_cov = r.ok() || r.summary.status == Status::kNotConverged;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const PointState& p = state[i];
      estimates[i].t = p.t;
      estimates[i].p_model = lines[points[i].line].point(p.t);
      const Eigen::Map<const Vector6d> b(p.b);
      const double var = p.c > kMinTInformation && have_cov
                             ? 1.0 / p.c * s0 + b.dot(r.covariance * b) / (p.c * p.c)
                             : 0.0;
      estimates[i].sigma_t_m = std::sqrt(std::max(0.0, var));
    }
  }
  return r;
}

}  // namespace mapfix
