#include "mapfix/track/tracker.hpp"

#include <algorithm>
#include <cmath>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/so3.hpp"

namespace mapfix {

const char* trackStatusName(TrackStatus status) {
  switch (status) {
    case TrackStatus::kInit: return "init";
    case TrackStatus::kTracked: return "tracked";
    case TrackStatus::kPredicted: return "predicted";
    case TrackStatus::kLost: return "lost";
  }
  return "unknown";
}

ResectionOptions TrackerConfig::defaultResectionOptions() {
  ResectionOptions o;
  o.loss = RobustLoss::kTukey;
  o.robust_threshold = 4.685;
  o.max_iterations = 40;
  o.step_tolerance = 1e-8;
  o.cost_tolerance = 1e-10;
  return o;
}

// The filter as the tracker needs it: an AHRS error that is a bias wandering over seconds (the
// simulator's: 5 s Gauss-Markov), not white noise per frame; and an increment between two AHRS
// samples as noisy as two samples' jitter, sqrt(2) 0.1 deg, plus the bias wander: 0.15 deg. With
// the EKF's 0.11 deg the prediction's attitude was too sure and the gate refused right poses
// (campus exact map with --ahrs: 54 tracked, rmse 106 mm; 0.15 deg: 60, 27 mm; 0.2 deg cost
// the corridor 1 frame and 14 -> 19 mm). GPS: a receiver's error wanders over seconds (the
// simulator's bias: 0.98 per frame at 30 fps, 1.7 s), so fixes closer than 2 s share their weight.
// ekf.attitude_increment_window (the increment's noise estimated from the AHRS stream, the
// increment fused as a rate measurement) stays opt-in: with 30 an AHRS with 1 degree of white
// noise is weighed as such (Castle-simu 39/40 tracked instead of 6/40), but the node's Castle-simu
// run played forward and back with a 0.5 degree slow-error AHRS went from 8 to 44 mm.

EkfConfig TrackerConfig::defaultEkfConfig() {
  EkfConfig c;
  c.ahrs_correlation_s = 5.0;
  c.gps_correlation_s = 2.0;
  c.attitude_increment_std_rad = 0.15 * 3.14159265358979323846 / 180.0;
  return c;
}

Matrix6d resectionToEkfCovariance(const Pose& camera_T_model, const Matrix6d& resection_covariance) {
  // e_rot = dw and e_trans = exp(dw) t + dt - t ~ dt - [t]x dw, to first order.
  Matrix6d j = Matrix6d::Zero();
  j.block<3, 3>(0, 3) = Eigen::Matrix3d::Identity();
  j.block<3, 3>(3, 0) = Eigen::Matrix3d::Identity();
  j.block<3, 3>(3, 3) = -skew(camera_T_model.translation);
  return j * resection_covariance * j.transpose();
}

Matrix6d ekfToResectionCovariance(const Pose& camera_T_model, const Matrix6d& ekf_covariance) {
  // The inverse of the map above: dt = e_trans + [t]x e_rot, dw = e_rot.
  Matrix6d j = Matrix6d::Zero();
  j.block<3, 3>(0, 0) = skew(camera_T_model.translation);
  j.block<3, 3>(0, 3) = Eigen::Matrix3d::Identity();
  j.block<3, 3>(3, 0) = Eigen::Matrix3d::Identity();
  return j * ekf_covariance * j.transpose();
}

Matrix6d startCovariance(const TrackerConfig& config, const Pose& camera_T_model) {
  const double dist = std::max(camera_T_model.translation.norm(), 0.1);
  const double rot_var = config.start_rotation_std_rad * config.start_rotation_std_rad;
  const double pos_var = std::pow(config.start_relative_position_std * dist, 2) + config.map_sigma_m * config.map_sigma_m;
  Matrix6d cov = Matrix6d::Zero();
  cov.diagonal() << rot_var, rot_var, rot_var, pos_var, pos_var, pos_var;
  return cov;
}

double linePointSigmaPx(double fit_sigma_px, double map_px, int points_on_line) {
  return std::sqrt(fit_sigma_px * fit_sigma_px + double(std::max(points_on_line, 1)) * map_px * map_px);
}

std::size_t Tracker::arenaBytes(const TrackerConfig& c, const Intrinsics& k) {
  const std::size_t slack = 64;  // alignment padding per carve
  const std::size_t per_visible =
      sizeof(VisibleSegment) + sizeof(Segment2) + sizeof(Line3) + 2 * sizeof(std::int32_t) + sizeof(double) + sizeof(LineSegment) + 1;
  const std::size_t per_match = sizeof(LineMatch) + 2 * (sizeof(LinePointObservation) + sizeof(LinePointEstimate) +
                                                         sizeof(PointObservation) + sizeof(P2lResection::PointState));
  return LineFeatureExtractor::requiredBytes(c.features, k.width, k.height) +
         VisibleLines::arenaBytes(k, c.visible) + c.max_visible * (per_visible + sizeof(P2lResection::LineState)) +
         std::size_t(c.features.segments.max_segments) * (sizeof(Segment2) + sizeof(LineSegment)) + c.max_matches * per_match +
         HypothesisSearch::arenaBytes(c.hypotheses, k, c.max_visible, c.max_matches) + textureArenaBytes(c, k) +
         polarityArenaBytes(c) +
         16 * slack;
}

Status Tracker::init(const TrackerConfig& config, const Camera& camera, const SceneView& scene, Arena& arena) {
  initialized_ = false;
  config_ = config;
  camera_ = camera;
  scene_ = scene;
  const Intrinsics& k = camera.intrinsics();
  if (!k.isValid() || config.max_visible == 0 || config.max_matches == 0) return Status::kInvalidArgument;
  const std::size_t max_points = 2 * config.max_matches;
  Status s = features_.init(config.features, k.width, k.height, arena);
  if (ok(s)) s = visible_lines_.init(camera, config.visible, &arena);
  if (ok(s)) s = p2l_.init(arena, max_points, config.max_visible, config.resection);
  if (ok(s)) s = p2p_.init(max_points + std::size_t(config.texture.max_points), config.resection);
  if (ok(s)) s = initTexture(arena);
  if (ok(s)) s = initPolarity(arena);
  if (ok(s)) s = ekf_.configure(config.ekf);
  if (ok(s)) {
    s = hypotheses_.init(config.hypotheses, config.match, config.min_point_sigma_px, camera, config.max_visible,
                         config.max_matches, arena);
  }
  if (!ok(s)) return s;
  visible_.bind(arena.allocate<VisibleSegment>(config.max_visible));
  model_2d_.bind(arena.allocate<Segment2>(config.max_visible));
  image_2d_.bind(arena.allocate<Segment2>(std::size_t(config.features.segments.max_segments)));
  segments_.bind(arena.allocate<LineSegment>(std::size_t(config.features.segments.max_segments) + config.max_visible));
  model_matched_ = arena.allocate<std::uint8_t>(config.max_visible);
  matches_.bind(arena.allocate<LineMatch>(config.max_matches));
  lines_.bind(arena.allocate<Line3>(config.max_visible));
  points_.bind(arena.allocate<LinePointObservation>(max_points));
  estimates_.bind(arena.allocate<LinePointEstimate>(max_points));
  p2p_points_.bind(arena.allocate<PointObservation>(max_points));
  line_of_model_ = arena.allocate<std::int32_t>(config.max_visible);
  model_distance_px_ = arena.allocate<double>(config.max_visible);
  model_count_ = arena.allocate<std::int32_t>(config.max_visible);
  if (arena.failed()) return Status::kCapacityExceeded;
  initialized_ = true;
  return Status::kOk;
}

Status Tracker::start(std::int64_t t_us, const Pose& camera_T_model, const Matrix6d& covariance) {
  if (!initialized_) return Status::kInvalidArgument;
  frames_since_tracked_ = 0;
  last_tracked_ = camera_T_model;
  texture_.reset();
  polarity_.reset();
  map_covariance_.setZero();
  map_covariance_.bottomRightCorner<3, 3>().diagonal().setConstant(config_.map_sigma_m * config_.map_sigma_m);
  const Status s = ekf_.init(t_us, camera_T_model, covariance);
  anchorVelocity();
  return s;
}

// A start pose (given, or the localizer's) says nothing of the motion: the velocity is unknown
// until a pose is tracked later than the anchor (the last tracked pose, or the start). The
// prediction and the search keep the filter's modest start velocity std (a wide one let the
// search match clutter and the node lose a restarted track), but the gate and the update use the
// anchor's filter predicted with start.velocity_std_mps: the two poses then set the velocity, as
// far as their covariances allow. With 1 m/s the prediction for the next frame admitted ~3 cm of
// motion, so on a 7.5 m/s flight a well-determined pose 25 cm on was refused (campus, exact map,
// texture points on every frame: 48 tracked, 1 lost).
void Tracker::anchorVelocity() {
  velocity_known_ = false;
  anchor_ = ekf_;
}

void Tracker::prepareStartGate(const TrackInput& input) {
  if (!usesStartGate(input.t_us)) return;
  start_gate_ = anchor_;
  start_gate_.forgetVelocity(config_.start_velocity_std_mps);
  const Eigen::Matrix3d* ahrs = input.level_R_camera_ahrs;
  const Status s = ahrs == nullptr ? start_gate_.predict(input.t_us) : start_gate_.predictWithAttitude(input.t_us, *ahrs);
  if (ok(s) && input.gps != nullptr) (void)start_gate_.updateGps(*input.gps);  // as ekf_, which it may replace
  if (!ok(s)) start_gate_ = ekf_;
}

// Two poses give a velocity only a frame apart: the node starts the filter 1 us before the
// located frame and then tracks that frame, whose pose says nothing of the motion.
bool Tracker::usesStartGate(std::int64_t t_us) const {
  constexpr std::int64_t kMinBaselineUs = 1000;
  return !velocity_known_ && t_us - anchor_.timeUs() >= kMinBaselineUs;
}

// The gate of a pose on the first frame after the anchor: the start gate's, or with
// start.prefer_filter the filter's own while that admits the pose. The start gate's 10 m/s let two
// poses a frame apart set the velocity: on the perturbed corridor (depth along the corridor 0.14 m
// uncertain per pose) a pose 0.17 m behind the start became -4.2 m/s, which carried the next
// predictions 0.37-0.58 m back; the filter's own 1 m/s weighs that pose as noise. A pose the filter
// refuses (a fast camera: 25 cm a frame on the campus flight) still gets the start gate.
bool Tracker::usesStartGateFor(const Pose& camera_T_model, const Matrix6d& gate_cov) const {
  if (!usesStartGate(ekf_.timeUs())) return false;
  return !config_.start_prefer_filter || !ekf_.insideGate(camera_T_model, gate_cov);
}

// Once lost, the filter's velocity is meaningless: start it again at the recovered pose. While
// the velocity is unknown the pose is fused into the start gate's filter, which then knows it.
Status Tracker::fuseAccepted(std::int64_t t_us, const Pose& camera_T_model, const Matrix6d& cov, bool wide) {
  if (ekf_.isLost()) {
    const Status s = ekf_.init(t_us, camera_T_model, cov);
    anchorVelocity();
    return s;
  }
  const bool known = usesStartGate(t_us);
  if (known && wide) ekf_ = start_gate_;
  const Status s = ekf_.updatePose(camera_T_model, cov);
  velocity_known_ = velocity_known_ || known;
  if (!velocity_known_) anchor_ = ekf_;
  return s;
}

Status Tracker::predict(const TrackInput& input) {
  if (input.level_R_camera_ahrs == nullptr) return ekf_.predict(input.t_us);
  return ekf_.predictWithAttitude(input.t_us, *input.level_R_camera_ahrs);
}

// A fix the gate refuses is not an error (kOk, counted in the output); a malformed one is.
Status Tracker::fuseGps(const TrackInput& input, TrackOutput* out) {
  if (input.gps == nullptr) return Status::kOk;
  const Status s = ekf_.updateGps(*input.gps);
  out->gps_fused = ekf_.gpsAid().fused;
  out->gps_rejected = ekf_.gpsAid().rejected;
  out->gps_test_ratio = ekf_.gpsAid().test_ratio;
  return s;
}

// The prediction's uncertainty in pixels at the scene: rotation moves every point by f * angle,
// position by f * distance / depth.
double Tracker::predictedSigmaPx(const Pose& predicted) const {
  double depth_sum = 0.0;
  int n = 0;
  for (const VisibleSegment& v : visible_) {
    depth_sum += predicted.apply(0.5 * (v.p_model[0] + v.p_model[1])).z();
    ++n;
  }
  const double depth = n > 0 ? std::max(depth_sum / n, 1e-3) : 1.0;
  return camera_.intrinsics().fx * (ekf_.attitudeStdRad() + ekf_.positionStdM() / depth);
}

// The first matching distance covers search_sigmas of the prediction's pixel uncertainty.
double Tracker::searchDistancePx(const Pose& predicted) const {
  const double px = config_.search_sigmas * predictedSigmaPx(predicted);
  return std::min(config_.max_search_px, std::max(config_.pass_distance_px[0], px));
}

void Tracker::projectModel(const Pose& camera_T_model) {
  model_2d_.clear();
  for (const VisibleSegment& v : visible_) {
    Segment2 s;
    // A segment that left the front of the camera collapses to a point, which matching skips.
    if (!camera_.project(camera_T_model.apply(v.p_model[0]), &s.a, config_.visible.near_m) ||
        !camera_.project(camera_T_model.apply(v.p_model[1]), &s.b, config_.visible.near_m)) {
      s.b = s.a;
    }
    (void)model_2d_.push_back(s);
  }
}

// Each visible line's matching distance from the map error at its depth (map_match_sigmas);
// empty (the pass distance alone) on an exact map.
Span<const double> Tracker::mapMatchDistances(const Pose& camera_T_model) {
  if (config_.map_sigma_m <= 0.0 || config_.map_match_sigmas <= 0.0) return Span<const double>();
  const double scale = config_.map_match_sigmas * camera_.intrinsics().fx * config_.map_sigma_m;
  for (std::size_t i = 0; i < visible_.size(); ++i) {
    const VisibleSegment& v = visible_[i];
    const double depth = std::max(camera_T_model.apply(0.5 * (v.p_model[0] + v.p_model[1])).z(), config_.visible.near_m);
    model_distance_px_[i] = scale / depth;
  }
  return Span<const double>(model_distance_px_.data(), visible_.size());
}

// P2L observations from the current matches: the model line of each matched visible segment,
// and both end points of each matched image segment with the sigma of a least-squares line's
// end point, 2 sigma / sqrt(n) (variance sigma^2 (1/n + 3/n) at half the length from the centre),
// plus the map error seen at the line's depth (linePointSigmaPx).
Status Tracker::buildObservations(const Pose& camera_T_model, int* distinct_lines, double* map_inflation) {
  double fit_var_sum = 0.0, var_sum = 0.0;
  lines_.clear();
  points_.clear();
  std::fill(line_of_model_.begin(), line_of_model_.begin() + visible_.size(), -1);
  const Span<const LineSegment> segments = segments_.span();
  std::fill(model_count_.begin(), model_count_.begin() + visible_.size(), 0);
  for (const LineMatch& m : matches_) ++model_count_[m.model];
  for (const LineMatch& m : matches_) {
    std::int32_t& line = line_of_model_[m.model];
    if (line < 0) {
      const VisibleSegment& v = visible_[m.model];
      Result<Line3> l3 = Line3::fromTwoPoints(v.p_model[0], v.p_model[1]);
      if (!l3.ok()) continue;
      line = std::int32_t(lines_.size());
      if (!lines_.push_back(*l3)) return Status::kCapacityExceeded;
    }
    const LineSegment& seg = segments[m.image];
    const double fit_sigma =
        std::max(config_.min_point_sigma_px, 2.0 * seg.sigma_px / std::sqrt(double(std::max(seg.support, 1))));
    const VisibleSegment& v = visible_[m.model];
    const double depth = std::max(camera_T_model.apply(0.5 * (v.p_model[0] + v.p_model[1])).z(), config_.visible.near_m);
    const double map_px = camera_.intrinsics().fx * config_.map_sigma_m / depth;
    const double sigma =
        linePointSigmaPx(fit_sigma, map_px, config_.map_share_per_line ? 2 * model_count_[m.model] : 2);
    fit_var_sum += fit_sigma * fit_sigma;
    var_sum += sigma * sigma;
    for (const Eigen::Vector2d& uv : {seg.p0, seg.p1}) {
      LinePointObservation o;
      o.uv_px = uv;
      o.line = std::uint32_t(line);
      o.sigma_px = sigma;
      if (!points_.push_back(o)) return Status::kCapacityExceeded;
    }
  }
  *distinct_lines = int(lines_.size());
  *map_inflation = fit_var_sum > 0.0 ? var_sum / fit_var_sum : 1.0;
  return Status::kOk;
}

Status Tracker::solvePass(double distance_px, Candidate* candidate, TrackOutput* out) {
  projectModel(candidate->camera_T_model);
  LineMatchConfig match = config_.match;
  match.max_distance_px = distance_px;
  Status s = matchLines(model_2d_.span(), image_2d_.span(), match, mapMatchDistances(candidate->camera_T_model),
                        matchPolarity(), matches_);
  if (s == Status::kCapacityExceeded) s = Status::kOk;  // a full list still holds the best matches
  if (!ok(s)) return s;
  keepNearest();
  if (config_.guided_search && distance_px <= config_.guided_max_distance_px) guidedSearch(distance_px);
  int lines = 0;
  double inflation = 1.0;
  s = buildObservations(candidate->camera_T_model, &lines, &inflation);
  if (!ok(s)) return s;
  if (!enoughLines(lines)) return Status::kNotFound;
  if (!estimates_.resize(points_.size())) return Status::kCapacityExceeded;
  ResectionResult r = p2l_.solve(camera_, lines_.span(), points_.span(), candidate->camera_T_model,
                                 estimates_.span(), textureObservations());
  out->resection = r.summary;
  // An iteration limit on a coarse pass still moved the pose the right way (robust weights can
  // cycle between near-equal solutions); the finer passes and the acceptance test decide.
  const bool usable = r.ok() || (r.summary.status == Status::kNotConverged && r.camera_T_model.isFinite() &&
                                 r.summary.final_cost < r.summary.initial_cost);
  if (!usable) return r.summary.status;
  if (!r.ok()) {
    candidate->camera_T_model = r.camera_T_model;
    return Status::kNotConverged;
  }
  candidate->camera_T_model = r.camera_T_model;
  candidate->p2l = r;
  candidate->lines = lines;
  candidate->map_inflation = inflation;
  return Status::kOk;
}

// The strongest gradient along the normal of each sample of `model` within distance_px, fitted
// with a line (two rounds: all hits, then those within 1.5 px of the first fit).
bool Tracker::guidedSegment(const Segment2& model, double distance_px, LineSegment* out) const {
  const Eigen::Vector2d d = model.b - model.a;
  const double length = d.norm();
  if (length < config_.match.min_model_length_px) return false;
  const Eigen::Vector2d u = d / length, n(-u.y(), u.x());
  const ImageView<const std::int16_t> mag = features_.edges().magnitude();
  constexpr int kMaxSamples = 64;  // long lines are sampled more sparsely
  const int samples = std::min(kMaxSamples, int(length / config_.guided_step_px)), reach = int(std::ceil(distance_px));
  const int threshold = int(config_.guided_min_magnitude * 16.0);  // magnitude() is in Q4
  Eigen::Vector2d hits[kMaxSamples];
  int count = 0;
  for (int i = 1; i < samples; ++i) {
    const Eigen::Vector2d p = model.a + u * (length * i / samples);
    // Magnitudes at whole steps along the normal (0 outside the image), the peak refined by a
    // parabola through it and its neighbours: a step edge between two pixels gives two equal
    // maxima, and taking either would bias every line by half a pixel.
    const auto sample = [&](int k) {
      const Eigen::Vector2d q = p + n * double(k);
      const int x = int(std::lround(q.x())), y = int(std::lround(q.y()));
      return (x < 0 || y < 0 || x >= mag.width || y >= mag.height) ? 0 : int(mag.at(x, y));
    };
    int best = threshold, best_k = 0;
    bool found = false;
    for (int k = -reach; k <= reach; ++k) {
      const int m = sample(k);
      if (m <= best) continue;
      best = m;
      best_k = k;
      found = true;
    }
    if (!found) continue;
    const double lo = sample(best_k - 1), hi = sample(best_k + 1), curvature = lo - 2.0 * best + hi;
    const double offset = curvature < 0 ? std::clamp(0.5 * (lo - hi) / curvature, -0.5, 0.5) : 0.0;
    hits[count++] = p + n * (best_k + offset);
  }
  if (samples < 4 || count < config_.guided_min_support * (samples - 1)) return false;
  // Refit the offsets along n: the line is model.a + s u + c n, c the mean offset of the inliers.
  double c = 0.0;
  for (int i = 0; i < count; ++i) c += n.dot(hits[i] - model.a);
  c /= count;
  double sum = 0.0, sq = 0.0;
  int kept = 0;
  for (int i = 0; i < count; ++i) {
    const double off = n.dot(hits[i] - model.a);
    if (std::abs(off - c) > 1.5) continue;
    sum += off;
    sq += off * off;
    ++kept;
  }
  if (kept < config_.guided_min_support * (samples - 1)) return false;
  const double mean = sum / kept;
  out->p0 = model.a + n * mean;
  out->p1 = model.b + n * mean;
  out->direction = u;
  out->centroid = 0.5 * (out->p0 + out->p1);
  out->sigma_px = std::sqrt(std::max(sq / kept - mean * mean, 0.0) + 1.0 / 12.0);  // pixel rounding
  out->support = kept;
  return true;
}

// Adds a match for each projected model segment that no extracted segment matched and that the
// guided search finds; their segments go after the extracted ones in segments_.
void Tracker::guidedSearch(double distance_px) {
  if (!segments_.resize(features_.segments().size())) return;
  std::fill(model_matched_.begin(), model_matched_.begin() + visible_.size(), std::uint8_t(0));
  for (const LineMatch& m : matches_) model_matched_[m.model] = 1;
  for (std::uint32_t i = 0; i < model_2d_.size(); ++i) {
    LineSegment seg;
    if (model_matched_[i] != 0 || segments_.full() || matches_.full() || !guidedSegment(model_2d_[i], distance_px, &seg)) {
      continue;
    }
    LineMatch m;
    m.model = i;
    m.image = std::uint32_t(segments_.size());
    (void)segments_.push_back(seg);
    (void)matches_.push_back(m);
  }
}

// Seed step 5: the image points against the model points the P2L put on the lines.
void Tracker::refineWithP2p(Candidate* candidate) {
  p2p_points_.clear();
  for (std::size_t i = 0; i < points_.size(); ++i) {
    PointObservation o;
    o.p_model = estimates_[i].p_model;
    o.uv_px = points_[i].uv_px;
    o.sigma_px = points_[i].sigma_px;
    (void)p2p_points_.push_back(o);
  }
  for (const PointObservation& o : textureObservations()) (void)p2p_points_.push_back(o);
  const ResectionResult r = p2p_.solve(camera_, p2p_points_.span(), candidate->camera_T_model);
  // P2P treats the P2L's points as exact, so its covariance is optimistic: keep the P2L's.
  if (r.ok()) candidate->camera_T_model = r.camera_T_model;
}

// The P2L covariance as the filter should see it. The resection scales its covariance by the a
// posteriori variance factor; with a map error and few lines the pose absorbs most of the map's
// share of the residual, so a factor below 1 says nothing: keep the a priori sigmas then (on an
// exact map the factor is right, and the wider search a larger covariance opens finds clutter:
// corridor 56 instead of 59 tracked). On top, a rigid map offset of sigma shifts the fitted pose
// by sigma (the lines of one building move together).
Matrix6d Tracker::measurementCovariance(const Candidate& c, double map_share) const {
  const double s0 = c.p2l.summary.sigma0_sq;
  const double scale = config_.map_sigma_m > 0.0 && s0 > 0.0 && s0 < 1.0 ? 1.0 / s0 : 1.0;
  // The P2L covariance is proportional to the end points' variance: image share 1 / inflation.
  const double share = (1.0 + map_share * (c.map_inflation - 1.0)) / c.map_inflation;
  Matrix6d cov = resectionToEkfCovariance(c.camera_T_model, scale * share * c.p2l.covariance);
  cov.bottomRightCorner<3, 3>().diagonal().array() += map_share * config_.map_sigma_m * config_.map_sigma_m;
  return cov;
}

Status Tracker::acceptable(const Candidate& c, TrackOutput* out) const {
  if (!enoughLines(c.lines) || !c.camera_T_model.isFinite()) return Status::kNotFound;
  const Matrix6d cov = measurementCovariance(c, 1.0);
  out->std_dev = poseStdDev(c.camera_T_model, ekfToResectionCovariance(c.camera_T_model, cov));
  // Well determined is a question of the lines' geometry: test the share the image noise alone
  // leaves (with a map error the full covariance is mostly the map's, which the gate weighs).
  const PoseStdDev sd = poseStdDev(c.camera_T_model, c.p2l.covariance / c.map_inflation);
  const PoseEkf& gate = usesStartGateFor(c.camera_T_model, cov) ? start_gate_ : ekf_;
  out->mahalanobis_ratio = gate.poseTestRatio(c.camera_T_model, cov);
  if (!gate.insideGate(c.camera_T_model, cov)) return Status::kDiverged;
  const double distance = std::max(c.camera_T_model.translation.norm(), 1e-3);
  if (sd.position_3d_m > config_.max_relative_position_std * distance) return Status::kDegenerate;
  if (sd.rotation_camera_rad.maxCoeff() > config_.max_rotation_std_rad) return Status::kDegenerate;
  return Status::kOk;
}

// Matching passes at first_distance_px then the finer configured distances, then P2P and the
// acceptance test; leaves the model projected at the attempt's final pose.
Status Tracker::attempt(const Pose& predicted, double first_distance_px, Candidate* candidate, TrackOutput* out) {
  *candidate = Candidate();
  candidate->camera_T_model = predicted;
  Status pass_status = Status::kOk;
  for (int pass = 0; pass < 3; ++pass) {
    const double distance = pass == 0 ? first_distance_px : std::min(first_distance_px, config_.pass_distance_px[pass]);
    pass_status = solvePass(distance, candidate, out);
    if (!ok(pass_status) && pass_status != Status::kNotConverged) break;
  }
  out->matched_segments = int(matches_.size());
  if (!ok(pass_status)) {
    projectModel(predicted);
    return pass_status;
  }
  if (config_.refine_with_p2p) refineWithP2p(candidate);
  projectModel(candidate->camera_T_model);
  return acceptable(*candidate, out);
}

// The prediction is poor: look for 2H+2V hypotheses, refine the best one as a prediction would be
// refined, and keep it when the plain attempt was refused or when it explains more model lines.
void Tracker::searchHypotheses(const Pose& predicted, Candidate* candidate, TrackOutput* out) {
  HypothesisInput in;
  in.visible = visible_.span();
  in.image = features_.segments();
  in.image_2d = image_2d_.span();
  in.predicted = predicted;
  in.max_shift_px = config_.search_sigmas * predictedSigmaPx(predicted);
  projectModel(predicted);
  in.model_2d = model_2d_.span();
  HypothesisResult h;
  const Status hs = hypotheses_.search(in, ekf_, &h);
  out->hypotheses_tested = h.tested;
  out->hypotheses_accepted = h.accepted;
  out->shift_px = h.shift_px;
  if (!ok(hs)) {
    projectModel(ok(out->rejection) ? candidate->camera_T_model : predicted);
    return;
  }
  Candidate refined;
  TrackOutput trial = *out;
  const Status rs = attempt(h.camera_T_model, config_.pass_distance_px[1], &refined, &trial);
  if (ok(rs) && (!ok(out->rejection) || refined.lines > candidate->lines)) {
    *candidate = refined;
    *out = trial;
    out->rejection = Status::kOk;
    out->from_hypothesis = true;
    return;
  }
  projectModel(ok(out->rejection) ? candidate->camera_T_model : predicted);
}

Status Tracker::track(const TrackInput& input, TrackOutput* out) {
  *out = TrackOutput();
  const Intrinsics& k = camera_.intrinsics();
  if (!initialized_ || !input.image.valid() || input.image.width != k.width || input.image.height != k.height) {
    return Status::kInvalidArgument;
  }
  if (!ekf_.initialized()) return Status::kOk;  // kInit: waiting for a start pose
  Status s = predict(input);
  if (ok(s)) s = fuseGps(input, out);
  if (!ok(s)) return s;
  const Pose predicted = ekf_.cameraTModel();
  prepareStartGate(input);

  out->stage_status = visible_lines_.compute(scene_, predicted, &visible_);
  VerticalReference vertical;
  if (input.level_R_camera_ahrs != nullptr) {
    vertical = VerticalReference::fromGravity(input.level_R_camera_ahrs->transpose().col(2), camera_.intrinsics());
  }
  const Status fs = features_.extract(input.image, vertical);
  if (ok(out->stage_status)) out->stage_status = fs;
  if (fs == Status::kInvalidArgument) return fs;
  image_2d_.clear();
  segments_.clear();
  for (const LineSegment& seg : features_.segments()) {
    (void)image_2d_.push_back(Segment2{seg.p0, seg.p1});
    (void)segments_.push_back(seg);
  }
  framePolarities(input.image);
  out->visible_lines = int(visible_.size());
  out->image_segments = int(image_2d_.size());
  trackTexture(input, predicted, out);

  // The first attempt searches as far as the prediction's uncertainty asks; when its pose is
  // refused (a wrong match pulled it into another minimum), a second one starts again from the
  // prediction with the fine distances only.
  Candidate candidate;
  const double search_px = searchDistancePx(predicted);
  out->rejection = attempt(predicted, search_px, &candidate, out);
  if (!ok(out->rejection) && search_px > config_.pass_distance_px[1]) {
    out->rejection = attempt(predicted, config_.pass_distance_px[1], &candidate, out);
  }
  // After predicted frames the constant-velocity extrapolation drifts away from a camera that
  // stopped or turned back (a hand-held camera): try again from the last tracked pose.
  if (!ok(out->rejection) && frames_since_tracked_ > 0 && config_.retry_from_last_tracked) {
    out->rejection = attempt(last_tracked_, search_px, &candidate, out);
    if (!ok(out->rejection) && search_px > config_.pass_distance_px[1]) {
      out->rejection = attempt(last_tracked_, config_.pass_distance_px[1], &candidate, out);
    }
  }
  if (config_.hypotheses.enabled && (!ok(out->rejection) || frames_since_tracked_ > 0 || !velocity_known_)) {
    searchHypotheses(predicted, &candidate, out);
  }
  out->candidate = candidate.camera_T_model;

  // Only accepted poses reach the filter: a weak pose that happens to fall inside a wide gate is
  // as likely to be a wrong match as a right one (seen on mbt/cube with 3-4 matched segments).
  if (ok(out->rejection)) {
    // Part of the map error only (TrackerConfig::map_fuse_share says why).
    const Matrix6d cov = measurementCovariance(candidate, config_.map_fuse_share);
    const bool wide = usesStartGateFor(candidate.camera_T_model, measurementCovariance(candidate, 1.0));
    s = fuseAccepted(input.t_us, candidate.camera_T_model, cov, wide);
    if (!ok(s)) return s;
    last_tracked_ = candidate.camera_T_model;
    learnPolarities(candidate.camera_T_model);
    map_covariance_ = measurementCovariance(candidate, 1.0) - measurementCovariance(candidate, 0.0);
    out->status = TrackStatus::kTracked;
    out->inlier_lines = candidate.lines;
    frames_since_tracked_ = 0;
  } else {
    out->status = ekf_.isLost() ? TrackStatus::kLost : TrackStatus::kPredicted;
    ++frames_since_tracked_;
  }
  finishTexture(input.image, out->status == TrackStatus::kTracked ? &candidate.camera_T_model : nullptr, out);
  if (input.level_R_camera_ahrs != nullptr) (void)ekf_.updateAttitude(*input.level_R_camera_ahrs);
  out->camera_T_model = ekf_.cameraTModel();
  out->covariance = ekf_.poseCovariance();
  // The filter fuses every frame's pose as independent, but consecutive poses share the map's
  // error, so its covariance shrinks below that error; the reported one keeps it (the map's share
  // of the last accepted pose's covariance).
  out->covariance += map_covariance_;
  return Status::kOk;
}

}  // namespace mapfix
