// The verification half of the Localizer: pose hypotheses, the viewpoint-consistency test,
// refits and the final resection (see localizer.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "mapfix/locate/localizer.hpp"
#include "mapfix/locate/frame_covariance.hpp"
#include "mapfix/locate/position_uncertainty.hpp"
#include "localizer_nearby.hpp"

namespace mapfix {

namespace {

constexpr double kPi = 3.14159265358979323846;

double wrapPi(double a) {
  while (a > kPi) a -= kTwoPi;
  while (a < -kPi) a += kTwoPi;
  return a;
}

double overlapFraction(const HashLine& a, const HashLine& b) {
  const double top = std::max(a.top.y(), b.top.y()), bottom = std::min(a.bottom.y(), b.bottom.y());
  const double shorter = std::min(a.bottom.y() - a.top.y(), b.bottom.y() - b.top.y());
  return shorter > 0 ? (bottom - top) / shorter : 0.0;
}

Eigen::Vector3d vec3(const double (&p)[3]) { return Eigen::Vector3d(p[0], p[1], p[2]); }

bool insideImage(const Camera& camera, const Eigen::Vector3d& p_camera) {
  Eigen::Vector2d uv;
  if (!camera.project(p_camera, &uv, 1e-6)) return false;
  const Intrinsics& k = camera.intrinsics();
  return uv.x() >= 0 && uv.y() >= 0 && uv.x() <= k.width - 1 && uv.y() <= k.height - 1;
}

bool distinctPoses(const LevelPose& a, const LevelPose& b, const Eigen::Matrix3d& level_R_model,
                   const LocalizerConfig& c, double position_m) {
  const double d = (a.centreModel(level_R_model) - b.centreModel(level_R_model)).norm();
  return d > position_m || std::abs(wrapPi(a.yaw_rad - b.yaw_rad)) > c.distinct_yaw_rad;
}

bool distinctPoses(const LevelPose& a, const LevelPose& b, const Eigen::Matrix3d& level_R_model,
                   const LocalizerConfig& c) {
  return distinctPoses(a, b, level_R_model, c, c.distinct_position_m);
}

}  // namespace

bool insideOneFrame(const LocateQuery& query, const Eigen::Vector3d& top, const Eigen::Vector3d& bottom) {
  for (const QueryFrame& frame : query.frames) {
    const Eigen::Matrix3d& R = frame.camera_R_level;
    if (insideImage(query.camera, R * top) && insideImage(query.camera, R * bottom)) return true;
  }
  return false;
}

double Localizer::scaled(const LocateQuery& query, double tolerance) const {
  return query.kind == ViewKind::kPanorama ? tolerance * config_.sweep_tolerance_scale : tolerance;
}

// A model line's tolerance under the hypothesis (its ends in the query's level frame): the map's
// error seen from the line's depth, at least the base tolerance (LocalizerConfig::map_sigma_m).
double Localizer::lineTolerance(ViewKind kind, double tolerance, const Eigen::Vector3d& top,
                                const Eigen::Vector3d& bottom) const {
  if (!(config_.map_sigma_m > 0)) return tolerance;
  const Eigen::Vector3d mid = 0.5 * (top + bottom);
  const double depth = kind == ViewKind::kPerspective ? mid.x() : std::hypot(mid.x(), mid.y());
  return std::max(tolerance, config_.map_sigma_scale * config_.map_sigma_m / std::max(depth, 1e-6));
}

void Localizer::tryHypothesis(const LocateQuery& query, std::uint32_t view, const std::uint32_t (&q)[2],
                              const std::uint32_t (&m)[2]) {
  BearingPoint points[4];
  for (int i = 0; i < 2; ++i) {
    const QueryLine& ql = query.lines[q[i]];
    const DbLine& ml = db_.lines[m[i]];
    points[2 * i] = BearingPoint{ql.top_ray, vec3(ml.top_model)};
    points[2 * i + 1] = BearingPoint{ql.bottom_ray, vec3(ml.bottom_model)};
  }
  Hypothesis h;
  h.view = view;
  if (!solveLevelPose(Span<const BearingPoint>(points, 4), level_R_model_, &h.pose) ||
      !withinHeadingWindow(query, h.pose))
    return;
  ++hypotheses_;
  // Loose tolerance for the two-line pose, then refits on what agrees; the count that decides is
  // at the tight tolerance, which chance alignments rarely survive.
  if (consistency(query, view, h.pose, scaled(query, config_.match_tolerance), &h.expected, true) < 3 ||
      !refit(query, &h.pose))
    return;
  (void)consistency(query, view, h.pose, scaled(query, config_.refined_tolerance), &h.expected, true);
  (void)refit(query, &h.pose);
  h.inliers = consistency(query, view, h.pose, scaled(query, config_.refined_tolerance), &h.expected, false);
  h.valid = true;
  keepViewBest(h);
  if (!best_.valid) {
    best_ = h;
  } else if (rivalPoses(query.kind, h.pose, best_.pose)) {
    if (h.inliers > best_.inliers) {
      runner_ = best_;
      best_ = h;
    } else if (!runner_.valid || h.inliers > runner_.inliers) {
      runner_ = h;
    }
  } else if (h.inliers > best_.inliers) {
    best_ = h;
  }
}

// Each view's best hypothesis (by consistent lines), for the evidence of the views (weighViews).
void Localizer::keepViewBest(const Hypothesis& h) {
  for (Hypothesis& kept : view_best_) {
    if (kept.view != h.view) continue;
    if (h.inliers > kept.inliers) kept = h;
    return;
  }
  if (view_best_.size() < view_best_.capacity()) {
    (void)view_best_.push_back(h);
    return;
  }
  Hypothesis* weakest = &view_best_[0];
  for (Hypothesis& kept : view_best_) weakest = kept.inliers < weakest->inliers ? &kept : weakest;
  if (h.inliers > weakest->inliers) *weakest = h;
}

// The evidence of every verified view's best hypothesis (LocateResult::verified); the free-space
// counts cost one more consistency pass per view, so only when asked for (view_free_space).
void Localizer::weighViews(const LocateQuery& query) {
  verified_.clear();
  for (const Hypothesis& h : view_best_) {
    ViewEvidence e;
    e.view = h.view;
    e.pose = h.pose;
    e.inliers = h.inliers;
    e.expected = h.expected;
    if (config_.view_free_space) {
      e.inliers = consistency(query, h.view, h.pose, scaled(query, config_.refined_tolerance), &e.expected,
                              false, &e);
    }
    (void)verified_.push_back(e);
  }
}

namespace {

double fractionOf(std::uint32_t inliers, std::uint32_t expected) {
  return expected > 0 ? double(inliers) / double(expected) : 0.0;
}

}  // namespace

// LocalizerConfig::choose_view_by_fraction: the best hypothesis becomes the verified view's whose
// expected lines are found most often (ties: more lines), not the one with most lines: a room that
// also explains the clutter, or simply has more edges, gathers lines by chance. The one with most
// lines of a distinct pose stays the runner-up of the count test; returns whether a distinct pose
// also comes within ambiguity_ratio of the chosen fraction.
bool Localizer::chooseViewByFraction(ViewKind kind) {
  const Hypothesis* chosen = &best_;
  for (const Hypothesis& h : view_best_) {
    const double f = fractionOf(h.inliers, h.expected), c = fractionOf(chosen->inliers, chosen->expected);
    if (f > c || (f == c && h.inliers > chosen->inliers)) chosen = &h;
  }
  if (rivalPoses(kind, chosen->pose, best_.pose)) runner_ = best_;
  best_ = *chosen;
  const double least = config_.ambiguity_ratio * fractionOf(best_.inliers, best_.expected);
  for (const Hypothesis& h : view_best_) {
    if (rivalPoses(kind, h.pose, best_.pose) && fractionOf(h.inliers, h.expected) >= least)
      return true;
  }
  return false;
}

// LocalizerConfig::min_view_fraction: only the candidates of views whose best hypothesis finds that
// share of its expected lines stay in LocateResult::candidates; views never verified, or verified
// below it, are refused with their candidates (the evaluation's true and false matches then count
// what survives verification, not what hashing proposed).
void Localizer::keepCandidatesOfViews(LocateResult* result) {
  std::size_t kept = 0;
  for (std::size_t i = 0; i < candidate_count_; ++i) {
    const std::uint32_t view = db_.viewOfLine(candidates_[i].line);
    bool passed = false;
    for (const ViewEvidence& e : verified_)
      passed = passed || (e.view == view && e.fraction() >= config_.min_view_fraction);
    if (passed) candidates_[kept++] = candidates_[i];
  }
  candidate_count_ = kept;
  result->candidates = Span<const LineCorrespondence>(candidates_.data(), candidate_count_);
}

// The viewpoint-consistency test: the hypothesis's model lines found among the query's lines. With
// sweep_verify_frame_yaw a sweep's lines are matched twice: the second time each frame's lines are
// moved by the mean azimuth residual of its lines consistent the first time (fitFrameYaws), which
// absorbs the frame's own AHRS yaw-difference error (and most of its tilt's effect on azimuth), so
// that one 4-DoF pose need not explain every frame's error within the tolerance.
std::uint32_t Localizer::consistency(const LocateQuery& query, std::uint32_t view, const LevelPose& pose,
                                     double tolerance, std::uint32_t* expected, bool record,
                                     ViewEvidence* evidence) {
  const bool frame_yaw = config_.sweep_verify_frame_yaw && query.kind == ViewKind::kPanorama &&
                         query.frames.size() <= frame_yaw_.size();
  if (!frame_yaw) return matchLines(query, view, pose, tolerance, expected, record, evidence);
  for (std::size_t f = 0; f < query.frames.size(); ++f) frame_yaw_[f] = 0.0;
  // The first pass looks as far as a frame's yaw error can reach, the second counts at the
  // tolerance: a frame whose lines all lie outside it would otherwise never be corrected.
  const double reach = config_.sweep_verify_frame_yaw_sigmas * config_.sweep_yaw_sigma_rad;
  (void)matchLines(query, view, pose, tolerance + reach, expected, false, nullptr);
  if (!fitFrameYaws(query)) return matchLines(query, view, pose, tolerance, expected, record, evidence);
  const std::uint32_t count = matchLines(query, view, pose, tolerance, expected, record, evidence);
  for (std::size_t f = 0; f < query.frames.size(); ++f) frame_yaw_[f] = 0.0;  // the next test starts without
  return count;
}

// Each frame's azimuth offset: the mean residual (model minus query) of its lines matched by the
// first, wide pass, when it has sweep_verify_frame_yaw_lines of them (one line would be fitted
// exactly, whatever it is), bounded by the pass's reach; false when no frame has one.
bool Localizer::fitFrameYaws(const LocateQuery& query) {
  const std::size_t frames = query.frames.size();
  for (std::size_t f = 0; f < frames; ++f) frame_yaw_lines_[f] = 0;
  for (std::size_t r = 0; r < query.lines.size(); ++r) {
    const std::size_t f = query.lines[r].frame;
    if (query_used_[r] < 0 || f >= frames) continue;
    frame_yaw_[f] += query_dx_[r];
    ++frame_yaw_lines_[f];
  }
  const double bound = config_.sweep_verify_frame_yaw_sigmas * config_.sweep_yaw_sigma_rad;
  bool any = false;
  for (std::size_t f = 0; f < frames; ++f) {
    const std::uint32_t n = frame_yaw_lines_[f];
    const bool fitted = n > 0 && n >= config_.sweep_verify_frame_yaw_lines;
    frame_yaw_[f] = fitted ? std::max(-bound, std::min(bound, frame_yaw_[f] / double(n))) : 0.0;
    any = any || fitted;
  }
  return any;
}

std::uint32_t Localizer::matchLines(const LocateQuery& query, std::uint32_t view, const LevelPose& pose,
                                    double tolerance, std::uint32_t* expected, bool record,
                                    ViewEvidence* evidence) {
  const std::size_t nq = query.lines.size();
  const bool frame_yaw = !frame_yaw_.empty() && query.kind == ViewKind::kPanorama;
  for (std::size_t r = 0; r < nq; ++r) query_used_[r] = -1;
  if (record) inlier_count_ = 0;
  std::uint32_t count = 0;
  *expected = 0;
  if (evidence != nullptr) {
    evidence->unseen = evidence->unexplained_tall = 0;
    for (std::size_t r = 0; r < nq; ++r) query_near_[r] = 0;
  }
  // The hypothesis view's lines, then (verify_radius_m > 0) those of the views around the
  // hypothesis, each model edge once: more lines to agree for a right pose than one view has.
  forEachNearbyLine(query, view, pose, [&](std::uint32_t line, const DbLine& ml, const Eigen::Vector3d& top,
                                           const Eigen::Vector3d& bottom) {
    // Only what the query's frames cover is expected of it: a single frame's image; a sweep's
    // frames when expect_in_sweep_frames (else the panorama view's every line in front).
    const bool frames_bound = query.kind == ViewKind::kPerspective || config_.expect_in_sweep_frames;
    if (frames_bound && !insideOneFrame(query, top, bottom)) return;
    HashLine m;
    m.top = viewCoordinates(query.kind, top);
    m.bottom = viewCoordinates(query.kind, bottom);
    if (query.kind == ViewKind::kPanorama) m.bottom.x() = m.top.x() + wrapPi(m.bottom.x() - m.top.x());
    ++*expected;
    std::int32_t found = -1;
    const double line_tolerance = lineTolerance(query.kind, tolerance, top, bottom);
    double found_dx = line_tolerance, found_signed_dx = 0.0;
    bool seen = false;
    for (std::size_t r = 0; r < nq; ++r) {
      const HashLine& ql = hash_lines_[r];
      double dx = m.mid().x() - ql.mid().x();
      if (frame_yaw && query.lines[r].frame < frame_yaw_.size()) dx -= frame_yaw_[query.lines[r].frame];
      if (query.kind == ViewKind::kPanorama) dx = wrapPi(dx);
      if (evidence != nullptr && std::abs(dx) < line_tolerance) {
        seen = true;
        query_near_[r] = 1;
      }
      if (query_used_[r] >= 0 || std::uint32_t(ql.side) != ml.side) continue;
      if (std::abs(dx) < found_dx && overlapFraction(m, ql) >= config_.min_overlap) {
        found = std::int32_t(r);
        found_dx = std::abs(dx);
        found_signed_dx = dx;
      }
    }
    if (evidence != nullptr && !seen) ++evidence->unseen;
    if (found < 0) return;
    query_used_[std::size_t(found)] = std::int32_t(line);
    if (frame_yaw) query_dx_[std::size_t(found)] = found_signed_dx;
    ++count;
    if (record && inlier_count_ < inliers_.size()) {
      inliers_[inlier_count_++] =
          LineCorrespondence{std::uint32_t(found), line, float(found_dx)};
    }
  });
  if (evidence != nullptr) {
    for (std::size_t r = 0; r < nq; ++r) {
      const double extent = std::abs(hash_lines_[r].bottom.y() - hash_lines_[r].top.y());
      if (query_near_[r] == 0 && extent >= config_.tall_line_extent) ++evidence->unexplained_tall;
    }
  }
  return count;
}

bool Localizer::refit(const LocateQuery& query, LevelPose* pose) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < inlier_count_; ++k) {
    const QueryLine& ql = query.lines[inliers_[k].query];
    const DbLine& ml = db_.lines[inliers_[k].line];
    const Eigen::Vector3d ends[2] = {vec3(ml.top_model), vec3(ml.bottom_model)};
    const Eigen::Vector3d rays[2] = {ql.top_ray, ql.bottom_ray};
    const Eigen::Vector2d views[2] = {ql.top_view, ql.bottom_view};
    for (int e = 0; e < 2; ++e) {
      if ((ql.corner_ends & (1u << e)) == 0) continue;  // a cut end sees some point of the edge, not its end
      const Eigen::Vector3d p = pose->toQuery(level_R_model_, ends[e]);
      Eigen::Vector2d d = viewCoordinates(query.kind, p) - views[e];
      if (query.kind == ViewKind::kPanorama) d.x() = wrapPi(d.x());
      if (d.norm() < scaled(query, config_.end_tolerance) && n < bearings_.size())
        bearings_[n++] = BearingPoint{rays[e], ends[e]};
    }
  }
  LevelPose refined;
  if (n < 4 || !solveLevelPose(Span<const BearingPoint>(bearings_.data(), n), level_R_model_, &refined))
    return false;
  *pose = refined;
  return true;
}

bool Localizer::rivalPoses(ViewKind kind, const LevelPose& a, const LevelPose& b) const {
  const bool same_place = kind == ViewKind::kPanorama && config_.sweep_same_place_m > 0;
  return distinctPoses(a, b, level_R_model_, config_,
                       same_place ? config_.sweep_same_place_m : config_.distinct_position_m);
}

double Localizer::ambiguityRatio(ViewKind kind) const {
  const bool same_place = kind == ViewKind::kPanorama && config_.sweep_same_place_m > 0;
  return same_place && config_.sweep_same_place_ambiguity_ratio > 0 ? config_.sweep_same_place_ambiguity_ratio
                                                                    : config_.ambiguity_ratio;
}

void Localizer::reportResectionMove(const LocateQuery& query, const LevelPose& resected,
                                    LocateResult* result) {
  result->resection_shift_m =
      (resected.centreModel(level_R_model_) - best_.pose.centreModel(level_R_model_)).norm();
  result->resection_turn_rad = std::abs(wrapPi(resected.yaw_rad - best_.pose.yaw_rad));
  if (!config_.report_resection_move) return;  // the counts cost two consistency passes
  std::uint32_t expected = 0;
  result->resection_kept =
      consistency(query, best_.view, resected, scaled(query, config_.refined_tolerance), &expected, false);
  result->resection_kept_wide =
      consistency(query, best_.view, resected, scaled(query, config_.match_tolerance), &expected, false);
}

bool Localizer::keepsAgreement(const LocateQuery& query, const LevelPose& resected, std::uint32_t inliers) {
  if (distinctPoses(resected, best_.pose, level_R_model_, config_)) return false;
  std::uint32_t expected = 0;
  const std::uint32_t kept =
      consistency(query, best_.view, resected, scaled(query, config_.refined_tolerance), &expected, false);
  return kept + config_.max_resection_loss >= inliers;
}

void Localizer::finish(const LocateQuery& query, LocateResult* result) {
  result->candidates = Span<const LineCorrespondence>(candidates_.data(), candidate_count_);
  result->hypotheses = hypotheses_;
  result->status = Status::kNotFound;
  result->out_of_time = out_of_time_;
  best_resection_.clear();
  rival_fits_.done = false;
  last_outline_.valid = false;
  if (out_of_time_) {
    result->reason = "time budget spent";
    return;
  }
  weighViews(query);
  result->verified = Span<const ViewEvidence>(verified_.data(), verified_.size());
  if (config_.min_view_fraction > 0) keepCandidatesOfViews(result);
  if (!best_.valid) {
    result->reason = "no consistent hypothesis";
    return;
  }
  const bool fraction_ambiguous = config_.choose_view_by_fraction && chooseViewByFraction(query.kind);
  refitTiltsBeforeRanking(query);
  result->view = best_.view;
  result->level_pose = best_.pose;
  result->inliers = consistency(query, best_.view, best_.pose, scaled(query, config_.refined_tolerance),
                                &result->expected, true);
  result->runner_up = runner_.valid ? runner_.inliers : 0;
  result->runner_up_pose = runner_.valid ? runner_.pose : LevelPose();
  result->runner_up_view = runner_.valid ? runner_.view : 0;
  result->inlier_matches = Span<const LineCorrespondence>(inliers_.data(), inlier_count_);
  if (config_.guided_matches) guidedMatches(query, result);
  const std::uint32_t min_inliers =
      query.kind == ViewKind::kPanorama ? config_.min_inliers_sweep : config_.min_inliers;
  if (result->inliers < min_inliers) {
    result->reason = "too few consistent lines";
    return;
  }
  if (result->score() < config_.min_inlier_fraction) {
    result->reason = "too few of the view's lines found";
    return;
  }
  bool ambiguous =
      runner_.valid && double(runner_.inliers) >= ambiguityRatio(query.kind) * double(result->inliers);
  ambiguous = ambiguous || refit_tilt_ambiguous_;
  if (ambiguous && config_.rival_rms_ratio > 0 && query.kind == ViewKind::kPerspective)
    ambiguous = rivalSurvivesResection(query, result);
  if (ambiguous && config_.edge_check_ratio > 0 && query.kind == ViewKind::kPerspective &&
      query.image_support != nullptr)
    ambiguous = rivalSurvivesEdgeCheck(query, result);
  if (!ambiguous && runner_.valid && config_.outline_rival_ratio > 0 &&
      query.kind == ViewKind::kPerspective && query.image_support != nullptr)
    ambiguous = rivalOutshinesBest(query, result);
  if (fraction_ambiguous || ambiguous) {
    result->reason = "ambiguous: another pose fits nearly as well";
    return;
  }
  if (query.kind == ViewKind::kPanorama && config_.sweep_all_frames) {
    finishSweep(query, result);
  } else {
    finishSingle(query, result);
  }
}

// The frame with the most consistent lines: a sweep's reference (its pose carries the covariance).
std::uint32_t Localizer::referenceFrame(const LocateQuery& query) const {
  std::uint32_t best_frame = 0, best_count = 0;
  for (std::uint32_t f = 0; f < query.frames.size(); ++f) {
    std::uint32_t c = 0;
    for (std::size_t k = 0; k < inlier_count_; ++k) c += query.lines[inliers_[k].query].frame == f ? 1u : 0u;
    if (c > best_count) {
      best_count = c;
      best_frame = f;
    }
  }
  return best_frame;
}

namespace {

// Calls `use(model point, observed pixel)` for each corner end of query line `ql` (its match `ml`)
// that lies within end_tolerance of its model corner projected under the hypothesis into the line's
// frame: the control points of the final resection.
template <typename Use>
bool useControlPoints(const LocateQuery& query, const QueryLine& ql, const DbLine& ml, const LevelPose& pose,
                      const Eigen::Matrix3d& level_R_model, double end_tolerance, Use use) {
  const double tolerance_px = end_tolerance * query.camera.intrinsics().fx;
  const Pose initial = pose.cameraTModel(level_R_model, query.frames[ql.frame].camera_R_level);
  const Eigen::Vector3d ends[2] = {vec3(ml.top_model), vec3(ml.bottom_model)};
  const Eigen::Vector2d px[2] = {ql.top_px, ql.bottom_px};
  bool used = false;
  for (int e = 0; e < 2; ++e) {
    if ((ql.corner_ends & (1u << e)) == 0) continue;
    Eigen::Vector2d uv;
    if (!query.camera.project(initial.apply(ends[e]), &uv, 1e-6)) continue;
    if ((uv - px[e]).norm() < tolerance_px) {
      use(ends[e], px[e]);
      used = true;
    }
  }
  return used;
}

double midAzimuthGap(const QueryLine& a, const QueryLine& b) {
  return std::abs(
      wrapPi(0.5 * (a.top_view.x() + a.bottom_view.x()) - 0.5 * (b.top_view.x() + b.bottom_view.x())));
}

}  // namespace

std::size_t Localizer::singleControlPoints(const LocateQuery& query, std::uint32_t frame,
                                           const LevelPose& pose, Span<const LineCorrespondence> matches,
                                           std::size_t skip) {
  std::size_t n = 0;
  for (std::size_t m = 0; m < matches.size(); ++m) {
    const LineCorrespondence& match = matches[m];
    const QueryLine& ql = query.lines[match.query];
    if (ql.frame != frame || m == skip) continue;
    (void)useControlPoints(query, ql, db_.lines[match.line], pose, level_R_model_, config_.end_tolerance,
                           [&](const Eigen::Vector3d& p_model, const Eigen::Vector2d& px) {
                             if (n < observations_.size())
                               observations_[n++] = PointObservation{p_model, px, config_.control_sigma_px};
                           });
  }
  return n;
}

void Localizer::finishSingle(const LocateQuery& query, LocateResult* result) {
  const std::uint32_t best_frame = referenceFrame(query);
  result->reference_frame = best_frame;
  const Pose initial = best_.pose.cameraTModel(level_R_model_, query.frames[best_frame].camera_R_level);
  const std::size_t n = singleControlPoints(query, best_frame, best_.pose, result->inlier_matches);
  if (n < 4) {
    result->reason = "too few control points for the resection";
    return;
  }
  const ResectionResult r = resectBest(query, n, initial);
  result->rms_px = std::sqrt(std::max(0.0, r.summary.sigma0_sq)) * config_.control_sigma_px;
  if (!r.ok()) {
    result->reason = "the resection failed";
    return;
  }
  if (result->rms_px > config_.max_rms_px) {
    result->reason = "the resection does not fit the control points";
    return;
  }
  // A sweep's other frames take their poses from the resected frame's level pose and their own
  // AHRS tilt: that pose must stay with the one the lines agreed on and keep their agreement over
  // all frames, else the control points were chance matches or cut ends and the sweep is refused,
  // not guessed. (A single frame's output is the resected pose itself, with its own tilt; its
  // level pose under the AHRS tilt is no test of it: single_keeps_agreement, opt-in, tests it
  // anyway; on Castle-simu it refuses right poses whose resected yaw under the AHRS tilt moved
  // 0.2-2.2 deg, docs/LOCALIZATION.md section 7, "Session 11 (audit)".)
  const Eigen::Matrix3d& reference_level = query.frames[best_frame].camera_R_level;
  const LevelPose resected = config_.sweep_level_pose_keeps_centre
                                 ? levelPoseKeepingCentre(r.camera_T_model, level_R_model_, reference_level)
                                 : levelPoseFrom(r.camera_T_model, level_R_model_, reference_level);
  reportResectionMove(query, resected, result);
  if (!matchedLinesVisible(query, r.camera_T_model, result)) {
    result->reason = "the pose hides its own matched lines";
    return;
  }
  if (config_.single_leave_line_out_max_turn_rad > 0 &&
      !agreesWithoutEachLine(query, best_frame, initial, r.camera_T_model, n, result))
    return;
  if (!poseOutlineShown(query, r.camera_T_model, result)) {
    result->reason = "the image shows too little of the pose's outline";
    return;
  }
  if (!poseStaysOnOutline(query, r.camera_T_model, result)) {
    result->reason = "the image's edges turn the pose away";
    return;
  }
  if (!orbitsFallShort(query, r.camera_T_model, result)) {
    result->reason = "ambiguous: the pose turned about the scene shows as much";
    return;
  }
  const bool agreement_tested = query.kind == ViewKind::kPanorama || config_.single_keeps_agreement;
  if (agreement_tested && !keepsAgreement(query, resected, result->inliers)) {
    result->reason = "the resection leaves the lines' pose";
    return;
  }
  const double position_std =
      framePositionStd(query.camera, r.camera_T_model, Span<const PointObservation>(observations_.data(), n),
                       std::max(result->rms_px, config_.control_sigma_px), config_.position_map_sigma_m);
  if (!positionFixed(position_std, result)) return;
  result->camera_T_model = r.camera_T_model;
  result->covariance = resectionCovarianceWithMinRms(r.covariance, result->rms_px, config_.covariance_min_rms_px);
  addMapCovariance(Span<const Pose>(&r.camera_T_model, 1),
                   controlPointSpread(Span<const PointObservation>(observations_.data(), n)),
                   covarianceMapSigma(), Span<Matrix6d>(&result->covariance, 1));
  result->level_pose = resected;
  if (query.kind == ViewKind::kPanorama && config_.sweep_frame_covariances)
    reportFrameCovariances(query, result);
  result->status = Status::kOk;
  result->reason = "located";
}

// A one-frame-resection sweep's other frames take the reference's level pose under their own AHRS
// attitude: their covariance is the reference's carried through that, plus both AHRS errors
// (frame_covariance.hpp). After every test: the report only.
void Localizer::reportFrameCovariances(const LocateQuery& query, LocateResult* result) {
  SweepFrameAttitudes attitudes;
  attitudes.level_R_model = level_R_model_;
  attitudes.reference_camera_R_level = query.frames[result->reference_frame].camera_R_level;
  attitudes.ahrs_sigma_rad = Eigen::Vector3d(config_.sweep_tilt_sigma_rad, config_.sweep_tilt_sigma_rad,
                                             config_.sweep_yaw_sigma_rad);
  attitudes.keeps_centre = config_.sweep_level_pose_keeps_centre;
  for (std::uint32_t f = 0; f < query.frames.size(); ++f) {
    attitudes.frame_camera_R_level = query.frames[f].camera_R_level;
    frame_covariances_[f] = f == result->reference_frame
                                ? result->covariance
                                : sweepFrameCovariance(result->camera_T_model, result->covariance, attitudes);
  }
  result->frame_covariances = Span<const Matrix6d>(frame_covariances_.data(), query.frames.size());
}

// The control points of a sweep: the corner ends of every consistent line and, when the query keeps
// its frames' lines from before the merge (LocateQuery::frame_lines), of each frame's line that the
// merge folded into it (same class, within the sweep's match tolerance in azimuth), each frame line
// once: a frame whose lines were all merged into a neighbour's still gets its rotation fitted.
std::size_t Localizer::sweepControlPoints(const LocateQuery& query, Span<const LineCorrespondence> inliers) {
  const bool frame_lines = !query.frame_lines.empty();
  const Span<const QueryLine> lines = frame_lines ? query.frame_lines : query.lines;
  for (std::size_t i = 0; i < lines.size(); ++i) line_used_[i] = 0;
  sweep_line_count_ = 0;
  const double gap = scaled(query, config_.match_tolerance);
  std::size_t n = 0;
  for (const LineCorrespondence& match : inliers) {
    const QueryLine& merged = query.lines[match.query];
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const bool same = frame_lines ? (line_used_[i] == 0 && lines[i].side == merged.side &&
                                       midAzimuthGap(lines[i], merged) < gap)
                                    : i == match.query;
      if (!same) continue;
      if (config_.sweep_unique_corners && ambiguousCorners(query, lines[i], match.line)) {
        line_used_[i] = 1;  // folded into this match, and says nothing certain: not another's either
        continue;
      }
      int corners = 0;
      (void)useControlPoints(query, lines[i], db_.lines[match.line], best_.pose, level_R_model_,
                             config_.end_tolerance,
                             [&](const Eigen::Vector3d& p_model, const Eigen::Vector2d& px) {
                               ++corners;
                               if (n < sweep_points_.size())
                                 sweep_points_[n++] = SweepControlPoint{p_model, px, lines[i].frame};
                             });
      // A line with both corners used says no more than they do; else its line also fits its frame.
      const bool line =
          corners < 2 && config_.sweep_line_residuals && addSweepLine(query, lines[i], db_.lines[match.line]);
      line_used_[i] = corners > 0 || line ? 1 : 0;
    }
  }
  return n;
}

// Every frame's pose and covariance from the all-frames resection. A frame whose attitude it does
// not fix (no corner, too few lines and segments: the AHRS's ~1 deg stays) refuses the sweep, or
// with sweep_unfixed_frames_unposed gets no pose; then the reference frame is the best fixed one.
// The test reads the AHRS at its own sigma (SweepPose::frameAttitudeCovariance), whatever
// covariance_ahrs_own_sigma reports: scaled by sigma0^2, a sweep fitting to 0.05 px made a frame
// resting on the AHRS alone look fixed to 0.09 deg and posed it 1.6 deg off (session 11,
// test_localizer_sweep.cpp).
bool Localizer::poseFixedFrames(const LocateQuery& query, LocateResult* result) {
  std::uint32_t least_doubt = 0;
  double least_std = std::numeric_limits<double>::infinity();
  for (std::uint32_t f = 0; f < query.frames.size(); ++f) {
    frame_poses_[f] = sweep_.framePose(f);
    const double rotation_std =
        poseStdDev(frame_poses_[f], sweep_.frameAttitudeCovariance(f)).rotation_camera_rad.norm();
    // What is reported, copied now: leaving one frame out solves sweep_ again.
    frame_covariances_[f] =
        config_.covariance_ahrs_own_sigma ? sweep_.frameReportedCovariance(f) : sweep_.frameCovariance(f);
    frame_posed_[f] = rotation_std <= config_.sweep_max_rotation_std_rad ? 1 : 0;  // NaN: not fixed
    if (!frame_posed_[f] && !config_.sweep_unfixed_frames_unposed) {
      result->reason = "a frame's attitude is not fixed by its corners";
      return false;
    }
    if (rotation_std < least_std) least_std = rotation_std, least_doubt = f;
  }
  if (!config_.sweep_unfixed_frames_unposed) return true;
  if (!(least_std <= config_.sweep_max_rotation_std_rad)) {
    result->reason = "no frame's attitude is fixed by its corners";
    return false;
  }
  if (!frame_posed_[result->reference_frame]) result->reference_frame = least_doubt;
  return true;
}

// A sweep: one resection over the corner ends of all its frames (sweep_pose.hpp). Its pose is
// tested as the one-frame resection's was: it must fit (RMS) and keep the lines' agreement, else
// the control points were chance matches or cut ends and the sweep is refused, not guessed.
void Localizer::finishSweep(const LocateQuery& query, LocateResult* result) {
  result->reference_frame = referenceFrame(query);
  const std::size_t n = sweepControlPoints(query, result->inlier_matches);
  sweep_point_count_ = n;
  if (n < 4) {
    result->reason = "too few control points for the resection";
    return;
  }
  SweepPoseOptions options;
  options.sigma_px = options.line_sigma_px = config_.control_sigma_px;
  options.tilt_sigma_rad = config_.sweep_tilt_sigma_rad;
  options.yaw_sigma_rad = config_.sweep_yaw_sigma_rad;
  options.estimate_tilt = config_.sweep_frame_tilt;
  options.estimate_yaw = config_.sweep_frame_yaw;
  options.report_map_point_sigma_m = config_.covariance_map_point_sigma_m;
  const std::size_t directions = sweepDirections(query);
  const SweepPoseResult r = sweep_.solve(
      query.camera, Span<const SweepControlPoint>(sweep_points_.data(), n), query.frames, level_R_model_,
      best_.pose, options, Span<const SweepLineObservation>(sweep_lines_.data(), sweep_line_count_),
      Span<const SweepDirectionObservation>(sweep_directions_.data(), directions));
  result->rms_px = r.rms_px;
  if (!ok(r.status)) {
    result->reason = "the resection failed";
    return;
  }
  if (result->rms_px > config_.max_rms_px) {
    result->reason = "the resection does not fit the control points";
    return;
  }
  if (!keepsAgreement(query, r.pose, result->inliers)) {
    result->reason = "the resection leaves the lines' pose";
    return;
  }
  if (!poseFixedFrames(query, result)) return;
  const double position_std = sweepPositionStd(
      query.camera, r.pose, level_R_model_, Span<const Pose>(frame_poses_.data(), query.frames.size()),
      Span<const SweepControlPoint>(sweep_points_.data(), n),
      std::max(result->rms_px, config_.control_sigma_px), config_.position_map_sigma_m,
      config_.sweep_unfixed_frames_unposed
          ? Span<const std::uint8_t>(frame_posed_.data(), query.frames.size())
          : Span<const std::uint8_t>());
  if (!positionFixed(position_std, result)) return;
  if (config_.sweep_lofo_max_shift_m > 0 &&
      !agreesWithoutEachFrame(query, r.pose, n, directions, options, result))
    return;
  addMapCovariance(Span<const Pose>(frame_poses_.data(), query.frames.size()),
                   controlPointSpread(Span<const SweepControlPoint>(sweep_points_.data(), n)),
                   covarianceMapSigma(), Span<Matrix6d>(frame_covariances_.data(), query.frames.size()));
  result->frame_poses = Span<const Pose>(frame_poses_.data(), query.frames.size());
  result->frame_covariances = Span<const Matrix6d>(frame_covariances_.data(), query.frames.size());
  if (config_.sweep_unfixed_frames_unposed)
    result->frame_posed = Span<const std::uint8_t>(frame_posed_.data(), query.frames.size());
  result->camera_T_model = frame_poses_[result->reference_frame];
  result->covariance = frame_covariances_[result->reference_frame];
  result->level_pose = r.pose;
  result->status = Status::kOk;
  result->reason = "located";
}

}  // namespace mapfix
