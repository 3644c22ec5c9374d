#pragma once
// Private to the resections: the Gauss-Newton / Levenberg-Marquardt loop they share, the
// rank test and the covariance. Fixed-size Eigen only: nothing here allocates.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <limits>

#include "mapfix/resection/types.hpp"

namespace mapfix::resection_detail {

template <int N>
using VecN = Eigen::Matrix<double, N, 1>;
template <int N>
using MatN = Eigen::Matrix<double, N, N>;

constexpr double kInfiniteCost = std::numeric_limits<double>::infinity();
constexpr double kLambdaStart = 1e-4;  // Marquardt: relative to the normal matrix's diagonal
constexpr double kLambdaMax = 1e12;    // beyond this no step can lower the cost: give up
constexpr double kLambdaOff = 1e-9;    // below this the damping is switched off (pure Gauss-Newton)

Degeneracy classifySpread(const Eigen::Matrix3d& scatter, bool need_depth);

// True when all directions(i), i < n, are parallel (or there is at most one).
template <typename DirectionAt>
bool allParallel(std::size_t n, const DirectionAt& direction) {
  for (std::size_t i = 1; i < n; ++i) {
    if (direction(0).cross(direction(i)).norm() > 1e-9) return false;
  }
  return true;
}

// Dense normal equations H = J^T W J, g = J^T W r of a problem whose unknowns are all in the
// N-vector (P2P, L2L); the problem adds one residual block at a time.
template <int N>
struct DenseNormal {
  MatN<N> h;
  VecN<N> g;
  double cost = 0.0;        // sum of robust losses
  double weighted_sq = 0.0; // sum of IRLS-weighted whitened squares (for sigma0^2)

  void clear() {
    h.setZero();
    g.setZero();
    cost = weighted_sq = 0.0;
  }
  // A block of R residuals r (already divided by their sigma) with Jacobian j (likewise).
  template <int R>
  void add(const Eigen::Matrix<double, R, N>& j, const Eigen::Matrix<double, R, 1>& r, RobustLoss loss,
           double k) {
    const double s = r.squaredNorm();
    const double w = robustWeight(loss, k, s);
    cost += robustLoss(loss, k, s);
    weighted_sq += w * s;
    h.noalias() += w * j.transpose() * j;
    g.noalias() += w * j.transpose() * r;
  }
  bool solve(double lambda, VecN<N>* delta) const {
    MatN<N> a = h;
    a.diagonal() *= 1.0 + lambda;
    const Eigen::LDLT<MatN<N>> ldlt(a);
    if (ldlt.info() != Eigen::Success) return false;
    *delta = -ldlt.solve(g);
    return delta->allFinite();
  }
};

// Inverse of an information matrix through its Jacobi scaling (translations in metres and
// rotations in radians, or focal lengths in pixels, differ by orders of magnitude); false when
// the smallest LDLT pivot of the scaled matrix is below tolerance times the largest.
template <int N>
bool invertInformation(const MatN<N>& info, double tolerance, MatN<N>* inverse) {
  const VecN<N> d = info.diagonal();
  if (!info.allFinite() || !(d.minCoeff() > 0.0)) return false;
  const VecN<N> s = d.cwiseSqrt().cwiseInverse();
  const MatN<N> scaled = s.asDiagonal() * info * s.asDiagonal();
  const Eigen::LDLT<MatN<N>> ldlt(scaled);
  const VecN<N> pivots = ldlt.vectorD().cwiseAbs();
  if (ldlt.info() != Eigen::Success || !(pivots.minCoeff() > tolerance * pivots.maxCoeff())) return false;
  *inverse = s.asDiagonal() * ldlt.solve(MatN<N>::Identity()) * s.asDiagonal();
  return inverse->allFinite();
}

template <int N>
bool rankDeficient(const MatN<N>& info, double tolerance) {
  MatN<N> unused;
  return !invertInformation<N>(info, tolerance, &unused);
}

// Sets redundancy, sigma0^2 and the covariance, or marks the summary degenerate.
template <int N>
void finishCovariance(const MatN<N>& info, double weighted_sq, int observations, int unknowns,
                      const ResectionOptions& o, ResectionSummary* s, MatN<N>* covariance) {
  s->redundancy = observations - unknowns;
  s->sigma0_sq = (o.a_priori_variance || s->redundancy <= 0) ? 1.0 : weighted_sq / s->redundancy;
  MatN<N> inverse;
  if (!invertInformation<N>(info, o.rank_tolerance, &inverse)) {
    s->status = Status::kDegenerate;
    s->degeneracy = Degeneracy::kRankDeficient;
    covariance->setZero();
    return;
  }
  *covariance = s->sigma0_sq * inverse;
}

// The problem P provides, at its current state:
//   bool linearize();                     normal equations; false if a point left the camera's view
//   double cost() const;                  robust cost at the last linearization
//   bool solveStep(double lambda, VecN<N>* delta);   (H + lambda diag H) delta = -g
//   double tryStep(const VecN<N>& delta); robust cost of the candidate state (inf if invalid)
//   void acceptStep();                    candidate becomes the state
//   double stateScale() const;            |t| and friends, for the relative step tolerance
// Gauss-Newton first (lambda = 0); a step that raises the cost switches on Marquardt damping,
// which decays again after successful steps.
template <int N, typename P>
void runLevenbergMarquardt(P& p, const ResectionOptions& o, ResectionSummary* s) {
  s->initial_cost = s->final_cost = p.cost();
  s->status = Status::kNotConverged;
  double lambda = 0.0;
  while (s->iterations < o.max_iterations) {
    ++s->iterations;
    VecN<N> delta;
    const bool solved = p.solveStep(lambda, &delta);
    const double new_cost = solved ? p.tryStep(delta) : kInfiniteCost;
    const bool small = solved && delta.norm() <= o.step_tolerance * (1.0 + p.stateScale());
    if (new_cost <= p.cost()) {
      const double decrease = p.cost() - new_cost;
      p.acceptStep();
      if (!p.linearize()) {
        s->status = Status::kDiverged;
        break;
      }
      lambda = lambda * 0.1 < kLambdaOff ? 0.0 : lambda * 0.1;
      if (small || decrease <= o.cost_tolerance * new_cost) {
        s->status = Status::kOk;
        break;
      }
    } else if (small) {  // at the minimum to rounding: the cost can no longer decrease
      s->status = Status::kOk;
      break;
    } else {
      ++s->rejected_steps;
      lambda = lambda == 0.0 ? kLambdaStart : lambda * 10.0;
      if (lambda > kLambdaMax) {
        s->status = Status::kDiverged;
        break;
      }
    }
  }
  s->final_cost = p.cost();
}

}  // namespace mapfix::resection_detail

namespace mapfix::resection_detail {

// Covariance and standard deviations once the loop has stopped (kOk or kNotConverged); a
// rank-deficient information matrix turns the result degenerate. full_covariance may be null.
template <int N>
void completeResult(const MatN<N>& info, double weighted_sq, int observations, int unknowns,
                    const ResectionOptions& o, ResectionResult* r, MatN<N>* full_covariance = nullptr) {
  ResectionSummary& s = r->summary;
  if (s.status != Status::kOk && s.status != Status::kNotConverged) return;
  MatN<N> covariance;
  finishCovariance<N>(info, weighted_sq, observations, unknowns, o, &s, &covariance);
  if (s.status == Status::kDegenerate) return;
  r->covariance = covariance.template topLeftCorner<6, 6>();
  r->std_dev = poseStdDev(r->camera_T_model, r->covariance);
  if (full_covariance != nullptr) *full_covariance = covariance;
}

// Refusals before any iteration: the summary says why and the pose stays the initial one.
inline ResectionResult refused(const Pose& initial, Status status, Degeneracy degeneracy = Degeneracy::kNone) {
  ResectionResult r;
  r.camera_T_model = initial;
  r.summary.status = status;
  r.summary.degeneracy = degeneracy;
  return r;
}

// Common input checks: initialised, capacity, a finite initial pose, enough observations.
inline Status checkInputs(bool initialized, std::size_t n, std::size_t capacity, std::size_t minimum,
                          const Pose& initial) {
  if (!initialized || !initial.isFinite()) return Status::kInvalidArgument;
  if (n > capacity) return Status::kCapacityExceeded;
  if (n < minimum) return Status::kDegenerate;
  return Status::kOk;
}

inline bool validSigma(double sigma) { return std::isfinite(sigma) && sigma > 0.0; }

}  // namespace mapfix::resection_detail

namespace mapfix::resection_detail {

constexpr double kHuberStageThreshold = 1.345;

// Linearize at the initial state, test the rank, iterate. Tukey's loss redescends to zero weight,
// so from a rough start it can drop every observation: it starts from a Huber solve instead. The
// problem must read its options through `stage`. false: r holds the refusal.
template <int N, typename P>
bool iterate(P& p, ResectionOptions& stage, const ResectionOptions& o, ResectionResult* r) {
  ResectionSummary& s = r->summary;
  stage = o;
  if (o.loss == RobustLoss::kTukey) {
    stage.loss = RobustLoss::kHuber;
    stage.robust_threshold = kHuberStageThreshold;
  }
  if (!p.linearize()) {
    s.status = Status::kInvalidArgument;
    return false;
  }
  if (rankDeficient<N>(p.information(), o.rank_tolerance)) {
    s.status = Status::kDegenerate;
    s.degeneracy = Degeneracy::kRankDeficient;
    return false;
  }
  runLevenbergMarquardt<N>(p, stage, &s);
  if (o.loss != RobustLoss::kTukey || (s.status != Status::kOk && s.status != Status::kNotConverged)) return true;
  const double first_cost = s.initial_cost;
  stage = o;
  if (!p.linearize()) {
    s.status = Status::kDiverged;
    return true;
  }
  runLevenbergMarquardt<N>(p, stage, &s);  // iterations and rejected steps keep counting
  s.initial_cost = first_cost;
  return true;
}

}  // namespace mapfix::resection_detail
