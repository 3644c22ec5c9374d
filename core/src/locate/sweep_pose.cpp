#include "mapfix/locate/sweep_pose.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "mapfix/geometry/so3.hpp"
#include "mapfix/resection/projection.hpp"

namespace mapfix {

namespace {

constexpr double kLambdaStart = 1e-4, kLambdaMax = 1e12, kLambdaOff = 1e-9;
constexpr double kRankTolerance = 1e-10;

Eigen::Matrix3d rotZ(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

// Inverse of a small information matrix through its Jacobi scaling (yaw in radians and positions in
// metres differ in scale); false when its smallest LDLT pivot is negligible.
template <int N>
bool invertScaled(const Eigen::Matrix<double, N, N>& m, Eigen::Matrix<double, N, N>* inverse) {
  using Vec = Eigen::Matrix<double, N, 1>;
  const Vec d = m.diagonal();
  if (!m.allFinite() || !(d.minCoeff() > 0.0)) return false;
  const Vec s = d.cwiseSqrt().cwiseInverse();
  const Eigen::Matrix<double, N, N> scaled = s.asDiagonal() * m * s.asDiagonal();
  const Eigen::LDLT<Eigen::Matrix<double, N, N>> ldlt(scaled);
  const Vec pivots = ldlt.vectorD().cwiseAbs();
  if (ldlt.info() != Eigen::Success || !(pivots.minCoeff() > kRankTolerance * pivots.maxCoeff()))
    return false;
  *inverse = s.asDiagonal() * ldlt.solve(Eigen::Matrix<double, N, N>::Identity()) * s.asDiagonal();
  return inverse->allFinite();
}

}  // namespace

bool vanishingResidual(const Intrinsics& pinhole, const Eigen::Vector3d& direction_camera,
                       const SweepDirectionObservation& o, double* residual_px) {
  const Eigen::Vector3d vp(pinhole.fx * direction_camera.x() + pinhole.cx * direction_camera.z(),
                           pinhole.fy * direction_camera.y() + pinhole.cy * direction_camera.z(),
                           direction_camera.z());
  const Eigen::Vector2d mid = 0.5 * (o.end_px[0] + o.end_px[1]);
  const Eigen::Vector3d line = Eigen::Vector3d(mid.x(), mid.y(), 1.0).cross(vp);
  const double norm = line.head<2>().norm();
  if (!(norm > 1e-12 * vp.norm())) return false;
  *residual_px = (line.x() * o.end_px[1].x() + line.y() * o.end_px[1].y() + line.z()) / norm;
  return std::isfinite(*residual_px);
}

struct SweepPose::Problem {
  const Camera& camera;
  Span<const SweepControlPoint> points;
  Span<const SweepLineObservation> lines;
  Span<const SweepDirectionObservation> directions;
  Span<const QueryFrame> frames;
  const Eigen::Matrix3d& level_R_model;
  const SweepPoseOptions& o;
  Intrinsics pinhole;  // the camera without distortion: lines are in undistorted pixels
  Eigen::Vector3d prior_sigma() const {
    return Eigen::Vector3d(o.tilt_sigma_rad, o.tilt_sigma_rad, o.yaw_sigma_rad);
  }
  bool estimated(int axis) const { return axis < 2 ? o.estimate_tilt : o.estimate_yaw; }
};

std::size_t SweepPose::arenaBytes(std::size_t max_frames) { return max_frames * sizeof(FrameState) + 64; }

Status SweepPose::init(std::size_t max_frames, Arena* arena) {
  if (arena == nullptr || max_frames == 0) return Status::kInvalidArgument;
  frames_ = arena->allocate<FrameState>(max_frames);
  return frames_.empty() ? Status::kCapacityExceeded : Status::kOk;
}

bool SweepPose::linearize(const Problem& p) {
  a_.setZero();
  b_.setZero();
  cost_ = weighted_sq_ = 0.0;
  for (std::size_t f = 0; f < p.frames.size(); ++f) {
    FrameState& s = frames_[f];
    s.b.setZero();
    s.w.setZero();
    s.g.setZero();
  }
  for (const SweepControlPoint& c : p.points) {
    if (!addPoint(p, c)) return false;  // behind the camera: this pose cannot be linearised
  }
  for (const SweepLineObservation& l : p.lines) {
    if (!addLine(p, l)) return false;
  }
  for (const SweepDirectionObservation& d : p.directions) {
    if (!addDirection(p, d)) return false;
  }
  addPriors(p);
  return std::isfinite(cost_);
}

// Frame f sees p_c = C D u with u = Rz(yaw) q - t: d p_c / d yaw = C D (z x Rz q), d p_c / d t = -C D,
// d p_c / d delta_f = -C D [u]x Jr(delta_f).
void SweepPose::pointJacobians(const Problem& p, std::uint32_t f, const Eigen::Vector3d& rq,
                               const Eigen::Vector3d& u, Matrix34d* d_pc_d_x,
                               Eigen::Matrix3d* d_pc_d_delta) const {
  const Eigen::Vector3d& delta = frames_[f].delta;
  const Eigen::Matrix3d cd = p.frames[f].camera_R_level * expSO3(delta);
  d_pc_d_x->col(0) = cd * Eigen::Vector3d(-rq.y(), rq.x(), 0.0);
  d_pc_d_x->rightCols<3>() = -cd;
  *d_pc_d_delta = -cd * skew(u) * rightJacobianSO3(delta);
}

template <int R>
void SweepPose::accumulate(const Problem& p, std::uint32_t f, const Eigen::Matrix<double, R, 1>& r,
                           const Eigen::Matrix<double, R, 4>& jx, const Eigen::Matrix<double, R, 3>& jd,
                           double map_variance) {
  FrameState& s = frames_[f];
  const double sq = r.squaredNorm();
  const double robust = robustWeight(RobustLoss::kHuber, p.o.huber_threshold, sq);
  cost_ += robustLoss(RobustLoss::kHuber, p.o.huber_threshold, sq);
  weighted_sq_ += robust * sq;
  // 1 while solving (the same bits as without it); reportFrames(): sigma0^2 and the map's share.
  const double weight = reporting_ ? robust / (report_sigma0_sq_ + map_variance) : robust;
  a_.noalias() += weight * jx.transpose() * jx;
  b_.noalias() += weight * jx.transpose() * r;
  s.b.noalias() += weight * jd.transpose() * jd;
  s.w.noalias() += weight * jx.transpose() * jd;
  s.g.noalias() += weight * jd.transpose() * r;
}

// A model point off by the map's own error (report_map_point_sigma_m, across the ray) at this depth,
// in the squared units of a residual whitened by 1 / inv_sigma.
double SweepPose::mapVariance(const Problem& p, double depth_m, double inv_sigma) const {
  if (!report_map_points_ || !(p.o.report_map_point_sigma_m > 0.0) || !(depth_m > 0.0)) return 0.0;
  const double map = p.pinhole.fx * p.o.report_map_point_sigma_m / depth_m * inv_sigma;
  return map * map;
}

bool SweepPose::addPoint(const Problem& p, const SweepControlPoint& c) {
  const Eigen::Vector3d rq = rotZ(pose_.yaw_rad) * (p.level_R_model * c.p_model);
  const Eigen::Vector3d u = rq - pose_.t;
  const Eigen::Vector3d pc = p.frames[c.frame].camera_R_level * expSO3(frames_[c.frame].delta) * u;
  if (!(pc.z() > p.o.min_depth_m)) return false;
  const Intrinsics& k = p.camera.intrinsics();
  const double z = pc.z(), inv_sigma = 1.0 / p.o.sigma_px;
  const Eigen::Vector2d n = p.camera.pixelToNormalized(c.uv_px);
  const Eigen::Vector2d r(inv_sigma * k.fx * (pc.x() / z - n.x()), inv_sigma * k.fy * (pc.y() / z - n.y()));
  Eigen::Matrix<double, 2, 3> jp;
  jp << k.fx / z, 0, -k.fx * pc.x() / (z * z), 0, k.fy / z, -k.fy * pc.y() / (z * z);
  Matrix34d d_pc_d_x;
  Eigen::Matrix3d d_pc_d_delta;
  pointJacobians(p, c.frame, rq, u, &d_pc_d_x, &d_pc_d_delta);
  accumulate<2>(p, c.frame, r, inv_sigma * jp * d_pc_d_x, inv_sigma * jp * d_pc_d_delta,
                mapVariance(p, z, inv_sigma));
  return true;
}

// The two end points' signed distances to the image line: the L2L's residual at the frame's current
// camera_T_model (its Jacobian's first three columns are d r / d p_c), one Huber weight per line.
bool SweepPose::addLine(const Problem& p, const SweepLineObservation& l) {
  const Eigen::Matrix3d level_R = rotZ(pose_.yaw_rad) * p.level_R_model;
  const Eigen::Matrix3d cd = p.frames[l.frame].camera_R_level * expSO3(frames_[l.frame].delta);
  const Pose camera_T_model(cd * level_R, -(cd * pose_.t));
  const double inv_sigma = 1.0 / p.o.line_sigma_px;
  const Eigen::Vector3d ends[2] = {l.top_model, l.bottom_model};
  Eigen::Vector2d r;
  Eigen::Matrix<double, 2, 4> jx;
  Eigen::Matrix<double, 2, 3> jd;
  double nearest_m = std::numeric_limits<double>::infinity();
  for (int e = 0; e < 2; ++e) {
    nearest_m = std::min(nearest_m, camera_T_model.apply(ends[e]).z());
    Eigen::Matrix<double, 1, 6> j;
    if (!lineDistanceResidual(p.pinhole, camera_T_model, ends[e], l.image_line, p.o.min_depth_m, &r[e], &j))
      return false;
    const Eigen::Vector3d rq = level_R * ends[e];
    Matrix34d d_pc_d_x;
    Eigen::Matrix3d d_pc_d_delta;
    pointJacobians(p, l.frame, rq, rq - pose_.t, &d_pc_d_x, &d_pc_d_delta);
    const Eigen::Matrix<double, 1, 3> d_r_d_pc = inv_sigma * j.leftCols<3>();
    jx.row(e) = d_r_d_pc * d_pc_d_x;
    jd.row(e) = d_r_d_pc * d_pc_d_delta;
  }
  accumulate<2>(p, l.frame, Eigen::Vector2d(inv_sigma * r), jx, jd, mapVariance(p, nearest_m, inv_sigma));
  return true;
}

// A segment along a horizontal model direction: its vanishing-point residual at the frame's current
// rotation (the direction rotates like a point at u = Rz(yaw) L d but does not see t). Central
// differences over yaw and delta_f: the residual is cheap and its analytic form long.
bool SweepPose::addDirection(const Problem& p, const SweepDirectionObservation& o) {
  const Eigen::Matrix3d& camera_R_level = p.frames[o.frame].camera_R_level;
  const Eigen::Vector3d q = p.level_R_model * o.direction_model;
  const auto residual = [&](double yaw, const Eigen::Vector3d& delta, double* r) {
    return vanishingResidual(p.pinhole, camera_R_level * expSO3(delta) * (rotZ(yaw) * q), o, r);
  };
  const Eigen::Vector3d& delta = frames_[o.frame].delta;
  double r = 0.0;
  if (!residual(pose_.yaw_rad, delta, &r)) return false;
  constexpr double kStep = 1e-6;
  const double inv_sigma = 1.0 / p.o.line_sigma_px;
  Eigen::Matrix<double, 1, 4> jx = Eigen::Matrix<double, 1, 4>::Zero();
  Eigen::Matrix<double, 1, 3> jd;
  double plus = 0.0, minus = 0.0;
  if (!residual(pose_.yaw_rad + kStep, delta, &plus) || !residual(pose_.yaw_rad - kStep, delta, &minus))
    return false;
  jx[0] = inv_sigma * (plus - minus) / (2.0 * kStep);
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d step = kStep * Eigen::Vector3d::Unit(a);
    if (!residual(pose_.yaw_rad, delta + step, &plus) || !residual(pose_.yaw_rad, delta - step, &minus))
      return false;
    jd[a] = inv_sigma * (plus - minus) / (2.0 * kStep);
  }
  // A direction: no point.
  accumulate<1>(p, o.frame, Eigen::Matrix<double, 1, 1>(inv_sigma * r), jx, jd, 0.0);
  return true;
}

// The AHRS as pseudo-observations of each frame's correction (zero, with its sigma); an axis not
// estimated is decoupled and its step stays 0.
void SweepPose::addPriors(const Problem& p) {
  const Eigen::Vector3d sigma = p.prior_sigma();
  for (std::size_t f = 0; f < p.frames.size(); ++f) {
    FrameState& s = frames_[f];
    for (int a = 0; a < 3; ++a) {
      if (p.estimated(a)) {
        const double r = s.delta[a] / sigma[a];
        s.b(a, a) += 1.0 / (sigma[a] * sigma[a]);
        s.g[a] += r / sigma[a];
        cost_ += r * r;
        weighted_sq_ += r * r;
      } else {
        s.b.row(a).setZero();
        s.b.col(a).setZero();
        s.b(a, a) = 1.0;
        s.w.col(a).setZero();
        s.g[a] = 0.0;
      }
    }
  }
}

bool SweepPose::reducedSystem(const Problem& p, double lambda, Matrix4d* s, Vector4d* dx) {
  *s = a_;
  s->diagonal() *= 1.0 + lambda;
  Vector4d rhs = -b_;
  for (std::size_t f = 0; f < p.frames.size(); ++f) {
    FrameState& fs = frames_[f];
    Eigen::Matrix3d b = fs.b;
    b.diagonal() *= 1.0 + lambda;
    if (!invertScaled<3>(b, &fs.b_inverse)) return false;
    *s -= fs.w * fs.b_inverse * fs.w.transpose();
    rhs += fs.w * (fs.b_inverse * fs.g);
  }
  Matrix4d s_inverse;
  if (!invertScaled<4>(*s, &s_inverse)) return false;
  *dx = s_inverse * rhs;
  for (std::size_t f = 0; f < p.frames.size(); ++f) {
    FrameState& fs = frames_[f];
    fs.step = -(fs.b_inverse * (fs.g + fs.w.transpose() * *dx));
  }
  *s = s_inverse;
  return dx->allFinite();
}

void SweepPose::saveState(const Problem& p, LevelPose* saved) {
  *saved = pose_;
  for (std::size_t f = 0; f < p.frames.size(); ++f) frames_[f].saved = frames_[f].delta;
}

void SweepPose::applyStep(const Problem& p, const Vector4d& dx, double sign) {
  pose_.yaw_rad += sign * dx[0];
  pose_.t += sign * dx.tail<3>();
  for (std::size_t f = 0; f < p.frames.size(); ++f) frames_[f].delta += sign * frames_[f].step;
}

SweepPoseResult SweepPose::solve(const Camera& camera, Span<const SweepControlPoint> points,
                                 Span<const QueryFrame> frames, const Eigen::Matrix3d& level_R_model,
                                 const LevelPose& initial, const SweepPoseOptions& options,
                                 Span<const SweepLineObservation> lines,
                                 Span<const SweepDirectionObservation> directions) {
  SweepPoseResult result;
  result.pose = initial;
  result.points = points.size();
  result.lines = lines.size();
  result.directions = directions.size();
  if (frames.empty() || frames.size() > frames_.size() || !(options.sigma_px > 0.0) ||
      !(options.line_sigma_px > 0.0) || !(options.tilt_sigma_rad > 0.0) || !(options.yaw_sigma_rad > 0.0))
    return result;
  for (const SweepControlPoint& c : points) {
    if (c.frame >= frames.size()) return result;
  }
  for (const SweepLineObservation& l : lines) {
    if (l.frame >= frames.size() || !l.image_line.allFinite() ||
        std::abs(l.image_line.head<2>().norm() - 1.0) > 1e-6)
      return result;
  }
  for (const SweepDirectionObservation& d : directions) {
    if (d.frame >= frames.size() || !d.direction_model.allFinite() || !d.end_px[0].allFinite() ||
        !d.end_px[1].allFinite())
      return result;
  }
  if (points.size() < 4) {
    result.status = Status::kDegenerate;
    return result;
  }
  const Intrinsics pinhole = camera.pinhole();
  const Problem p{camera, points, lines, directions, frames, level_R_model, options, pinhole};
  pose_ = initial;
  for (std::size_t f = 0; f < frames.size(); ++f) frames_[f].delta.setZero();
  if (!linearize(p)) return result;
  result.status = Status::kNotConverged;
  double lambda = 0.0;
  Matrix4d s;
  Vector4d dx;
  LevelPose saved;
  while (result.iterations < options.max_iterations) {
    ++result.iterations;
    const bool solved = reducedSystem(p, lambda, &s, &dx);
    const double old_cost = cost_;
    const bool small = solved && dx.norm() < 1e-12 * (1.0 + pose_.t.norm());
    if (solved) {
      saveState(p, &saved);
      applyStep(p, dx, 1.0);
    }
    if (solved && linearize(p) && cost_ <= old_cost) {
      lambda = lambda * 0.1 < kLambdaOff ? 0.0 : lambda * 0.1;
      if (small || old_cost - cost_ <= 1e-10 * cost_) {
        result.status = Status::kOk;
        break;
      }
      continue;
    }
    if (solved) {  // back to the last accepted state and its linearisation
      pose_ = saved;
      for (std::size_t f = 0; f < frames.size(); ++f) frames_[f].delta = frames_[f].saved;
      (void)linearize(p);
    }
    if (small) {
      result.status = Status::kOk;
      break;
    }
    lambda = lambda == 0.0 ? kLambdaStart : lambda * 10.0;
    if (lambda > kLambdaMax) {
      result.status = Status::kDiverged;
      break;
    }
  }
  if (result.status != Status::kOk) return result;
  if (!reducedSystem(p, 0.0, &s, &dx)) {
    result.status = Status::kDegenerate;
    return result;
  }
  const int redundancy = int(2 * points.size() + 2 * lines.size() + directions.size()) - 4;
  const double sigma0_sq = redundancy > 0 ? weighted_sq_ / redundancy : 1.0;
  result.rms_px = std::sqrt(sigma0_sq) * options.sigma_px;
  result.pose = pose_;
  finishFrames(p, s, sigma0_sq);
  reportFrames(p, sigma0_sq);
  return result;
}

// The covariance a filter is told: the images' information over sigma0^2 (they fit as well as their
// residuals say) plus each point's map error (options.report_map_point_sigma_m), and the AHRS priors
// at their own sigma, which the images' residuals do not scale.
// The solve scales both by sigma0^2, so a sweep that fits to a fraction of a pixel reports an
// attitude the AHRS alone fixes (a frame without a corner) more certain than the AHRS is.
// The frame-attitude refusal's copy leaves the points' map error out: a report option must not
// move a test (its limit was measured without it). When it cannot be solved (sigma0 0, singular) it
// is infinite, not the sigma0^2-scaled fallback the report keeps: that one is the hole it closes.
void SweepPose::reportFrames(const Problem& p, double sigma0_sq) {
  bool solved = reportInto(p, sigma0_sq, &FrameState::reported_covariance);
  if (p.o.report_map_point_sigma_m > 0.0) {
    report_map_points_ = false;
    solved = reportInto(p, sigma0_sq, &FrameState::attitude_covariance);
    report_map_points_ = true;
  } else {
    for (std::size_t f = 0; f < p.frames.size(); ++f)
      frames_[f].attitude_covariance = frames_[f].reported_covariance;
  }
  if (solved) return;
  for (std::size_t f = 0; f < p.frames.size(); ++f)
    frames_[f].attitude_covariance = Matrix6d::Constant(std::numeric_limits<double>::infinity());
}

bool SweepPose::reportInto(const Problem& p, double sigma0_sq, Matrix6d FrameState::*covariance) {
  Matrix4d s;
  Vector4d dx;
  reporting_ = true;
  report_sigma0_sq_ = sigma0_sq;
  const bool solved = sigma0_sq > 0.0 && linearize(p) && reducedSystem(p, 0.0, &s, &dx);
  reporting_ = false;
  for (std::size_t f = 0; f < p.frames.size(); ++f) {
    FrameState& fs = frames_[f];
    fs.*covariance = solved ? frameCovarianceOf(p, f, s, 1.0) : fs.covariance;
  }
  return solved;
}

// Every frame's camera_T_model, and its covariance (frameCovarianceOf).
void SweepPose::finishFrames(const Problem& p, const Matrix4d& cov_x, double sigma0_sq) {
  const Eigen::Matrix3d level_R = rotZ(pose_.yaw_rad) * p.level_R_model;
  for (std::size_t f = 0; f < p.frames.size(); ++f) {
    FrameState& fs = frames_[f];
    const Eigen::Matrix3d cd = p.frames[f].camera_R_level * expSO3(fs.delta);
    fs.pose = Pose(cd * level_R, -(cd * pose_.t));
    fs.covariance = frameCovarianceOf(p, f, cov_x, sigma0_sq);
  }
}

// Frame f's covariance (its pose set): the marginal of (yaw, t, delta_f) from the Schur complement's
// inverse cov_x (scaled by sigma0_sq), mapped to the P2P's camera-frame delta (dt, dw):
//   yaw:   dw = C D z,  dt = -dw x t_c;   t: dt = -C D dt_level;   delta_f: dw = C D Jr(delta_f) d.
Matrix6d SweepPose::frameCovarianceOf(const Problem& p, std::size_t f, const Matrix4d& cov_x,
                                      double sigma0_sq) const {
  const FrameState& fs = frames_[f];
  const Eigen::Vector3d sigma = p.prior_sigma();
  const Eigen::Matrix3d cd = p.frames[f].camera_R_level * expSO3(fs.delta);
  const Matrix43d cross = -cov_x * fs.w * fs.b_inverse;
  Eigen::Matrix<double, 7, 7> cov;
  cov.topLeftCorner<4, 4>() = cov_x;
  cov.topRightCorner<4, 3>() = cross;
  cov.bottomLeftCorner<3, 4>() = cross.transpose();
  cov.bottomRightCorner<3, 3>() =
      fs.b_inverse + fs.b_inverse * fs.w.transpose() * cov_x * fs.w * fs.b_inverse;
  const Eigen::Vector3d axis = cd.col(2);
  Eigen::Matrix<double, 6, 7> g = Eigen::Matrix<double, 6, 7>::Zero();
  g.block<3, 1>(0, 0) = -axis.cross(fs.pose.translation);
  g.block<3, 1>(3, 0) = axis;
  g.block<3, 3>(0, 1) = -cd;
  g.block<3, 3>(3, 4) = cd * rightJacobianSO3(fs.delta);
  // An axis not estimated carries the AHRS error itself, unscaled and uncorrelated.
  Eigen::Matrix<double, 7, 1> ahrs_variance = Eigen::Matrix<double, 7, 1>::Zero();
  for (int a = 0; a < 3; ++a) {
    if (p.estimated(a)) continue;
    cov.row(4 + a).setZero();
    cov.col(4 + a).setZero();
    ahrs_variance[4 + a] = sigma[a] * sigma[a];
  }
  return sigma0_sq * (g * cov * g.transpose()) + g * ahrs_variance.asDiagonal() * g.transpose();
}

}  // namespace mapfix
