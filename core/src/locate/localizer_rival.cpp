// LocalizerConfig::rival_rms_ratio: the ambiguity rule's runner-up resected as the best would be.
// On Castle-simu the runner-ups of right frames are the castle turned 90 or 180 degrees: they
// explain 4-6 lines at the hypothesis's tolerances, and the question is whether their corners also
// fit one camera (docs/LOCALIZATION.md section 7 "Castle-simu", session 10 rival's resection).
#include <algorithm>
#include <cmath>

#include "mapfix/locate/localizer.hpp"

namespace mapfix {

// The hypothesis's consistent lines, their corner ends as control points in the reference frame,
// the P2P resection from the hypothesis's pose, and its lines counted again under the resected
// level pose (the AHRS tilt of that frame): finishSingle's path, without accepting anything.
// Overwrites inliers_ (the caller records the best's again).
Localizer::HypothesisFit Localizer::resectHypothesis(const LocateQuery& query, const Hypothesis& h) {
  HypothesisFit fit;
  const double tolerance = scaled(query, config_.refined_tolerance);
  std::uint32_t expected = 0;
  (void)consistency(query, h.view, h.pose, tolerance, &expected, true);
  const std::uint32_t frame = referenceFrame(query);
  const std::size_t n = singleControlPoints(query, frame, h.pose,
                                            Span<const LineCorrespondence>(inliers_.data(), inlier_count_));
  fit.points = std::uint32_t(n);
  if (n < 4) return fit;
  const Eigen::Matrix3d& camera_R_level = query.frames[frame].camera_R_level;
  fit.initial = h.pose.cameraTModel(level_R_model_, camera_R_level);
  fit.resection =
      p2p_.solve(query.camera, Span<const PointObservation>(observations_.data(), n), fit.initial);
  const ResectionResult& r = fit.resection;
  fit.rms_px = std::sqrt(std::max(0.0, r.summary.sigma0_sq)) * config_.control_sigma_px;
  if (!r.ok()) return fit;
  fit.resected = true;
  const LevelPose resected = levelPoseFrom(r.camera_T_model, level_R_model_, camera_R_level);
  fit.moved = rivalPoses(query.kind, resected, h.pose);
  fit.kept = consistency(query, h.view, resected, tolerance, &expected, false);
  return fit;
}

// Resects the runner-up and the best, reports both fits in the result and restores the best's lines
// and matches (resectHypothesis overwrote inliers_, which the result's inlier_matches point into).
// True when the comparison of the two can be trusted: both resected from rival_min_control_points,
// the rival's resection stayed at its pose.
bool Localizer::resectBothCertain(const LocateQuery& query, HypothesisFit* rival, HypothesisFit* best,
                                  LocateResult* result) {
  *rival = resectHypothesis(query, runner_);
  *best = resectHypothesis(query, best_);
  if (best->points >= 4)  // finishSingle takes it if the best is accepted from these points (resectBest)
    best_resection_.store(Span<const PointObservation>(observations_.data(), best->points), best->initial,
                          best->resection);
  result->runner_up_resected = rival->resected ? rival->kept : 0;
  result->runner_up_rms_px = rival->rms_px;
  result->runner_up_moved = rival->moved;
  result->resected_inliers = best->resected ? best->kept : 0;
  result->runner_up_control_points = rival->points;
  result->control_points = best->points;
  result->rms_px = best->rms_px;
  result->inliers = consistency(query, best_.view, best_.pose, scaled(query, config_.refined_tolerance),
                                &result->expected, true);
  result->inlier_matches = Span<const LineCorrespondence>(inliers_.data(), inlier_count_);
  if (!rival->resected || !best->resected || rival->moved) return false;
  return std::min(rival->points, best->points) >= config_.rival_min_control_points;
}

// Whether the runner-up, which came within the ambiguity ratio of the best by its lines, is still
// a rival once both are resected. The lines each keeps under its resected level pose do not tell
// them apart (a single frame's level pose under the AHRS tilt is no test: the right best loses as
// many, measured on Castle-simu), nor does a moved rival (the block's wrong best had one); what
// does is how well the corners fit one camera: a rival at several times the best's RMS is a
// chance alignment of lines. Anything less certain (no resection, a moved one, too few control
// points to weigh an RMS) keeps the rival.
bool Localizer::rivalSurvivesResection(const LocateQuery& query, LocateResult* result) {
  const RivalFits& fits = rivalFits(query, result);
  if (!fits.certain) return true;
  // Relative to the best's RMS only: a rival over max_rms_px is no proof when the best fits as
  // badly (Castle-simu frame 6 with an exact AHRS: the rival near the truth at 2.6 px, a wrong best
  // at 3.1 px, which finishSingle then refuses).
  return !(fits.rival.rms_px > config_.rival_rms_ratio * fits.best.rms_px);
}

const Localizer::RivalFits& Localizer::rivalFits(const LocateQuery& query, LocateResult* result) {
  if (!rival_fits_.done) {
    rival_fits_.certain = resectBothCertain(query, &rival_fits_.rival, &rival_fits_.best, result);
    rival_fits_.done = true;
  }
  return rival_fits_;
}

ResectionResult Localizer::resectBest(const LocateQuery& query, std::size_t n, const Pose& initial) {
  const Span<const PointObservation> points(observations_.data(), n);
  if (const ResectionResult* known = best_resection_.find(points, initial)) return *known;
  return p2p_.solve(query.camera, points, initial);
}

}  // namespace mapfix
