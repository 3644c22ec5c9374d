// LocalizerConfig::refit_tilt_before_ranking: a single frame's best and runner-up hypotheses re-fit
// the roll / pitch the AHRS gave them before their line counts are compared (see localizer.hpp).
//
// Every hypothesis shares the query's AHRS tilt: the query's lines are turned into the level frame
// by it. A draw whose tilt is off by 1.3-3 deg costs the true pose's hypothesis the lines whose
// ends or azimuths it moves out of the tolerance, and a turned twin with fewer such lines can win
// (docs/LOCALIZATION.md section 7 "Castle-simu", session 12). Here each of the two hypotheses turns
// the model by a small tilt (LevelPose::tilt_rad) fitted to its own consistent lines, with yaw and
// position, under a prior of the AHRS's sigma, and counts again.
#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/Cholesky>

#include "mapfix/locate/localizer.hpp"
#include "mapfix/locate/hashing.hpp"

namespace mapfix {

namespace {

constexpr double kStep = 1e-6;  // the numeric Jacobian's step (rad, m)
constexpr int kIterations = 8;
constexpr std::size_t kMaxResiduals = 8;  // two plane residuals and two corner ends' three
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

Eigen::Vector3d vec3(const double (&p)[3]) { return Eigen::Vector3d(p[0], p[1], p[2]); }

// The pose moved by x = (tilt x, tilt y, yaw, t x, t y, t z).
LevelPose moved(const LevelPose& pose, const Vector6d& x) {
  LevelPose out = pose;
  out.tilt_rad += x.head<2>();
  out.yaw_rad += x(2);
  out.t += x.tail<3>();
  return out;
}

LevelPose movedAlong(const LevelPose& pose, int axis, double step) {
  Vector6d x = Vector6d::Zero();
  x(axis) = step;
  return moved(pose, x);
}

}  // namespace

void Localizer::refitTiltsBeforeRanking(const LocateQuery& query) {
  refit_tilt_ambiguous_ = false;
  if (!config_.refit_tilt_before_ranking || query.kind != ViewKind::kPerspective) return;
  const Hypothesis best = best_, runner = runner_;
  refitTilt(query, &best_);
  if (runner_.valid) refitTilt(query, &runner_);
  const bool swapped = runner_.valid && runner_.inliers > best_.inliers;
  if (swapped) std::swap(best_, runner_);
  if (config_.refit_tilt_counts_lines) return;
  // A decision a tilt within the AHRS's error would turn is no decision: refuse it; otherwise go
  // on exactly as without the re-fit (its extra freedom also lifts chance lines: see localizer.hpp).
  refit_tilt_ambiguous_ =
      swapped || (runner_.valid && double(runner_.inliers) >= ambiguityRatio(query.kind) * double(best_.inliers));
  best_ = best;
  runner_ = runner;
}

// Fit, recount, once more on the lines the re-fitted pose finds; a fit that loses lines is dropped
// (the tilt then stays the AHRS's), so a hypothesis's count never falls.
void Localizer::refitTilt(const LocateQuery& query, Hypothesis* h) {
  const double tolerance = scaled(query, config_.refined_tolerance);
  for (int round = 0; round < 2; ++round) {
    std::uint32_t expected = 0;
    (void)consistency(query, h->view, h->pose, tolerance, &expected, true);
    LevelPose fitted = h->pose;
    if (!fitTilt(query, &fitted)) return;
    const std::uint32_t count = consistency(query, h->view, fitted, tolerance, &expected, false);
    if (count < h->inliers) return;
    h->pose = fitted;
    h->inliers = count;
    h->expected = expected;
  }
}

// One consistent line's residuals under `pose`: both query ends' rays against the plane of the
// camera and the model line (its direction and azimuth: what the tilt moves most), and each corner
// end within end_tolerance of its model corner under `gate` (the fit's start, so the residuals'
// number is fixed over the fit) as the ray's cross product with the corner's direction. Radians.
std::size_t Localizer::tiltResiduals(const LocateQuery& query, const LineCorrespondence& match,
                                     const LevelPose& gate, const LevelPose& pose, double* out) const {
  const QueryLine& ql = query.lines[match.query];
  const DbLine& ml = db_.lines[match.line];
  const Eigen::Vector3d ends[2] = {vec3(ml.top_model), vec3(ml.bottom_model)};
  const Eigen::Vector3d rays[2] = {ql.top_ray, ql.bottom_ray};
  const Eigen::Vector2d views[2] = {ql.top_view, ql.bottom_view};
  const Eigen::Vector3d p[2] = {pose.toQuery(level_R_model_, ends[0]), pose.toQuery(level_R_model_, ends[1])};
  const Eigen::Vector3d normal = p[0].cross(p[1]);
  if (!(normal.norm() > 0)) return 0;
  const Eigen::Vector3d n = normal.normalized();
  std::size_t k = 0;
  out[k++] = n.dot(rays[0].normalized());
  out[k++] = n.dot(rays[1].normalized());
  for (int e = 0; e < 2; ++e) {
    if ((ql.corner_ends & (1u << e)) == 0) continue;  // a cut end sees some point of the edge
    const Eigen::Vector2d d = viewCoordinates(query.kind, gate.toQuery(level_R_model_, ends[e])) - views[e];
    if (!(d.norm() < scaled(query, config_.end_tolerance))) continue;
    const Eigen::Vector3d c = rays[e].normalized().cross(p[e].normalized());
    for (int i = 0; i < 3; ++i) out[k++] = c(i);
  }
  return k;
}

// The fit's cost: the recorded consistent lines' residuals over the image's sigma, and the tilt
// over the AHRS's.
double Localizer::tiltCost(const LocateQuery& query, const LevelPose& gate, const LevelPose& pose) const {
  const double sigma = config_.control_sigma_px / query.camera.intrinsics().fx;
  double cost = pose.tilt_rad.squaredNorm() / (config_.refit_tilt_sigma_rad * config_.refit_tilt_sigma_rad);
  double r[kMaxResiduals];
  for (std::size_t m = 0; m < inlier_count_; ++m) {
    const std::size_t n = tiltResiduals(query, inliers_[m], gate, pose, r);
    for (std::size_t i = 0; i < n; ++i) cost += r[i] * r[i] / (sigma * sigma);
  }
  return cost;
}

// Gauss-Newton over (tilt, yaw, position) from `pose` on the recorded consistent lines
// (inliers_), on the stack; the tilt bounded by refit_tilt_max_sigmas x refit_tilt_sigma_rad.
// False when there is nothing to fit or no step lowers the cost.
bool Localizer::fitTilt(const LocateQuery& query, LevelPose* pose) const {
  if (inlier_count_ < 3 || !(config_.refit_tilt_sigma_rad > 0)) return false;
  const double sigma = config_.control_sigma_px / query.camera.intrinsics().fx;
  const double prior = 1.0 / (config_.refit_tilt_sigma_rad * config_.refit_tilt_sigma_rad);
  const double bound = config_.refit_tilt_max_sigmas * config_.refit_tilt_sigma_rad;
  const LevelPose gate = *pose;
  LevelPose current = gate;
  double cost = tiltCost(query, gate, current);
  bool improved = false;
  for (int it = 0; it < kIterations; ++it) {
    Matrix6d N = Matrix6d::Zero();
    Vector6d g = Vector6d::Zero();
    for (std::size_t m = 0; m < inlier_count_; ++m) {
      double r[kMaxResiduals], plus[kMaxResiduals], minus[kMaxResiduals];
      const std::size_t n = tiltResiduals(query, inliers_[m], gate, current, r);
      Eigen::Matrix<double, kMaxResiduals, 6> J = Eigen::Matrix<double, kMaxResiduals, 6>::Zero();
      bool usable = n > 0;
      for (int j = 0; j < 6 && usable; ++j) {
        usable = tiltResiduals(query, inliers_[m], gate, movedAlong(current, j, kStep), plus) == n &&
                 tiltResiduals(query, inliers_[m], gate, movedAlong(current, j, -kStep), minus) == n;
        for (std::size_t i = 0; i < n && usable; ++i) J(Eigen::Index(i), j) = (plus[i] - minus[i]) / (2 * kStep);
      }
      if (!usable) continue;
      Eigen::Matrix<double, kMaxResiduals, 1> rv = Eigen::Matrix<double, kMaxResiduals, 1>::Zero();
      for (std::size_t i = 0; i < n; ++i) rv(Eigen::Index(i)) = r[i];
      N += J.transpose() * J / (sigma * sigma);
      g += J.transpose() * rv / (sigma * sigma);
    }
    N(0, 0) += prior;
    N(1, 1) += prior;
    g.head<2>() += prior * current.tilt_rad;
    const Vector6d dx = N.ldlt().solve(-g);
    if (!dx.allFinite()) break;
    LevelPose next = moved(current, dx);
    if (next.tilt_rad.norm() > bound) next.tilt_rad *= bound / next.tilt_rad.norm();
    const double next_cost = tiltCost(query, gate, next);
    if (!(next_cost < cost)) break;
    current = next;
    cost = next_cost;
    improved = true;
    if (dx.norm() < 1e-9) break;
  }
  if (!improved) return false;
  *pose = current;
  return true;
}

}  // namespace mapfix
