// Truth-side helpers of the evaluation: the scene as the localizer's model, and what a query
// line truly matches.
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "eval.hpp"
#include "mapfix/io/track_inputs.hpp"

namespace mapfix::locate_eval {

io::SceneData sceneData(const io::SimMesh& mesh, const char* name, const Eigen::Vector3d& up) {
  io::SceneBuilder builder;
  for (const Eigen::Vector3d& v : mesh.vertices) (void)builder.addVertex(v);
  io::LoadError error;
  for (const std::vector<std::uint32_t>& loop : mesh.polygons)
    (void)builder.addPolygon(loop, "", {name, 0}, &error);
  io::SceneOptions options;
  options.up = up;
  return builder.finish(options);
}

// Truth-side consistency: the db line under the true level pose lands on the query line.
bool trueMatch(const QueryLine& q, const DbLine& l, const LevelPose& truth,
               const Eigen::Matrix3d& level_R_model) {
  if (std::uint32_t(q.side) != l.side) return false;
  HashLine m;
  m.top = viewCoordinates(
      ViewKind::kPanorama,
      truth.toQuery(level_R_model, Eigen::Vector3d(l.top_model[0], l.top_model[1], l.top_model[2])));
  m.bottom = viewCoordinates(
      ViewKind::kPanorama,
      truth.toQuery(level_R_model, Eigen::Vector3d(l.bottom_model[0], l.bottom_model[1], l.bottom_model[2])));
  double dx = std::remainder(m.mid().x() - 0.5 * (q.top_view.x() + q.bottom_view.x()), kTwoPi);
  const double top = std::max(m.top.y(), q.top_view.y()), bottom = std::min(m.bottom.y(), q.bottom_view.y());
  const double shorter = std::min(m.bottom.y() - m.top.y(), q.bottom_view.y() - q.top_view.y());
  return std::abs(dx) < 0.03 && shorter > 0 && (bottom - top) >= 0.5 * shorter;
}

// The true level pose of a query frame: yaw from the true rotation, t from the true camera centre.
// (levelPoseFrom() on the AHRS frame would rotate the centre about the model origin by the AHRS
// tilt error: 1 degree at 125 m is 2 m.)
LevelPose truthLevelPose(const Pose& truth, const Eigen::Matrix3d& level_R_model,
                         const Eigen::Matrix3d& camera_R_level) {
  return levelPoseKeepingCentre(truth, level_R_model, camera_R_level);
}

Intrinsics evalIntrinsics() {
  Intrinsics k;
  std::string error;
  (void)io::parseIntrinsics("400,400,319.5,239.5", &k, &error);
  k.width = 640;
  k.height = 480;
  return k;
}

bool parseLineOption(const std::string& key, const std::string& value, io::LocateFramesOptions* options) {
  const double x = std::atof(value.c_str());
  if (key == "--lines")
    options->lines = value == "segments" ? io::QueryLineSource::kGravitySegments
                     : value == "both"   ? io::QueryLineSource::kBoth
                                         : io::QueryLineSource::kCornerFeatures;
  else if (key == "--bases-per-line")  // conventional: each query line in at most N voted bases (0: no cap)
    options->localizer.max_bases_per_query_line = std::uint32_t(x);
  else if (key == "--bases-plus-best")  // 1: with the cap, also the best-scored bases it left out
    options->localizer.cap_adds_best_bases = x != 0;
  else if (key == "--dilated-votes")  // 1: vote from the dilated table (same decisions, more memory)
    options->localizer.vote_table_dilated = x != 0;
  else if (key == "--bases-best")  // with --bases-plus-best 1: how many best-scored bases (0: --query-bases)
    options->localizer.cap_best_bases = std::uint32_t(x);
  else if (key == "--rival-rms-ratio")  // > 0: a single frame's rival whose resection fits R x worse than the best's is none
    options->localizer.rival_rms_ratio = x;
  else if (key == "--rival-min-points")  // with --rival-rms-ratio: control points both resections need
    options->localizer.rival_min_control_points = std::uint32_t(x);
  else if (key == "--classify")
    options->vertical_lines.classify = x != 0;
  else if (key == "--border-px")
    options->vertical_lines.border_px = x;
  else if (key == "--plumb")  // 1: segment lines also from the plumb-line scan
    options->plumb_lines = x != 0;
  else if (key == "--plumb-step")  // its grey-level step across a pixel
    options->plumb.min_step = int(x);
  else if (key == "--plumb-min-px")  // its shortest run
    options->plumb.min_length_px = x;
  else if (key == "--continued-end-px")  // > 0: no arms at a line end the edge goes on past
    options->vertical_lines.continued_end_px = x;
  else if (key == "--max-lean")
    options->vertical_lines.max_lean = x;
  else if (key == "--canny-low")
    options->features.canny.low_threshold = int(x);
  else if (key == "--canny-high")
    options->features.canny.high_threshold = int(x);
  else if (key == "--min-line-px")
    options->min_line_px = x;
  else if (key == "--edge-check")  // the ambiguity rule's rival weighed by the image's edges
    options->localizer.edge_check_ratio = x != 0 ? kEdgeCheckRatio : 0.0;
  else if (key == "--refit-tilt")  // 1: a single frame's best and runner-up re-fit their tilt before the count compare
    options->localizer.refit_tilt_before_ranking = x != 0;
  else if (key == "--refit-tilt-counts")  // with --refit-tilt 1: the re-fitted count also passes the line floors
    options->localizer.refit_tilt_counts_lines = x != 0;
  else if (key == "--edge-check-ratio")
    options->localizer.edge_check_ratio = x;
  else if (key == "--edge-check-min-share")
    options->localizer.edge_check_min_share = x;
  else if (key == "--min-edge-share")  // min_pose_edge_share: refuse a single frame below this outline share
    options->localizer.min_pose_edge_share = x;
  else if (key ==
           "--outline-rival")  // outline_rival_ratio: a runner-up outshining the best's outline refuses
    options->localizer.outline_rival_ratio = x;
  else if (key ==
           "--outline-climb")  // outline_climb_step_rad: both poses climb to their most edge hits first
    options->localizer.outline_climb_step_rad = x * 3.14159265358979 / 180.0;
  else if (key ==
           "--max-climb-turn")  // located_climb_max_turn_rad: refuse a located pose its climb turns past this
    options->localizer.located_climb_max_turn_rad = x * 3.14159265358979 / 180.0;
  else if (key == "--orbit-rival")
    options->localizer.orbit_rival_ratio = x;
  else if (key == "--outline-climb-levels")
    options->localizer.outline_climb_levels = int(x);
  else if (key == "--edge-share")  // 1: every located single frame's outline share in the trace (report only)
    options->localizer.report_edge_share = x != 0;
  else if (key ==
           "--visible-share")  // 1: every resected single frame's matched lines' visible share (report only)
    options->localizer.report_matched_visibility = x != 0;
  else if (key == "--min-visible")  // LocalizerConfig::min_matched_visible_share (0: off)
    options->localizer.min_matched_visible_share = x;
  else if (key == "--leave-line-out-deg")  // single_leave_line_out_max_turn_rad, in degrees (0: off)
    options->localizer.single_leave_line_out_max_turn_rad = x * 3.14159265358979 / 180.0;
  else if (key ==
           "--visible-front-face")  // 1: the recheck hides edges whose faces all turn away (open models)
    options->matched_visibility.visible.require_front_face = x != 0;
  else if (key == "--heading-window-deg")  // > 0: the AHRS yaw as a compass to this window
    options->localizer.heading_window_rad = x * 3.14159265358979 / 180.0;
  else if (key == "--similarity")
    options->localizer.similarity =
        value == "coverage" ? SeriesSimilarity::kCoverage : SeriesSimilarity::kNcc;
  else if (key == "--min-coverage")
    options->localizer.min_coverage = x;
  else if (key == "--neighbour-credit")
    options->localizer.coverage_neighbour_credit = x;
  else if (key == "--min-ncc")
    options->localizer.min_ncc = x;
  else if (key == "--runner-up")
    options->localizer.runner_up_ratio = x;
  else if (key == "--coverage-runner-up")
    options->localizer.coverage_runner_up_ratio = x;
  else if (key == "--above-chance")
    options->localizer.coverage_above_chance = x != 0;
  else if (key == "--tall-line-extent")
    options->localizer.tall_line_extent = x;
  else if (key == "--choose-by-fraction")  // 1: among verified views, the most of its expected lines found
    options->localizer.choose_view_by_fraction = x != 0;
  else if (key == "--min-view-fraction")  // > 0: only the candidates of views verified to this share
    options->localizer.min_view_fraction = x;
  else if (key == "--guided-matches")  // 1: the rooms' truth table counts LocateResult::guided_matches
    options->localizer.guided_matches = x != 0;
  else if (key == "--views-to-verify")
    options->localizer.views_to_verify = std::uint32_t(x);
  else if (key == "--sweep-resection")  // all: every frame's corner ends; one (default): session 5's P2P
    options->localizer.sweep_all_frames = value == "all";
  else if (key == "--expect-in-frames")  // 1: a sweep expects only the lines inside one of its frames
    options->localizer.expect_in_sweep_frames = x != 0;
  else if (key == "--sweep-tilt-deg")  // the AHRS roll / pitch error the per-frame tilt fit assumes
    options->localizer.sweep_tilt_sigma_rad = x * 3.14159265358979 / 180.0;
  else if (key == "--sweep-yaw-deg")  // the AHRS yaw-difference error the per-frame yaw fit assumes
    options->localizer.sweep_yaw_sigma_rad = x * 3.14159265358979 / 180.0;
  else if (key == "--sweep-frame-tilt")  // 0: each frame keeps its AHRS tilt
    options->localizer.sweep_frame_tilt = x != 0;
  else if (key == "--sweep-frame-yaw")  // 0: each frame keeps its AHRS yaw difference
    options->localizer.sweep_frame_yaw = x != 0;
  else if (key == "--sweep-max-rotation-std-deg")  // the frame-attitude refusal (diagnosis: what it refuses)
    options->localizer.sweep_max_rotation_std_rad = x * 3.14159265358979 / 180.0;
  else if (key == "--sweep-lines")  // 0: the all-frames resection fits corner ends only (session 6)
    options->localizer.sweep_line_residuals = x != 0;
  else if (key == "--unfixed-frames")  // unposed: a sweep's frames without a fixed attitude get no pose
    options->localizer.sweep_unfixed_frames_unposed = value == "unposed";
  else if (key == "--sweep-tolerance-scale")  // a sweep's consistency tolerances x this (diagnosis; default 3)
    options->localizer.sweep_tolerance_scale = x;
  else if (key == "--verify-frame-yaw-sigmas")  // how far (AHRS yaw sigmas) a frame's offset may reach
    options->localizer.sweep_verify_frame_yaw_sigmas = x;
  else if (key == "--verify-frame-yaw-lines")  // the fewest lines that fit a frame's offset
    options->localizer.sweep_verify_frame_yaw_lines = std::uint32_t(x);
  else if (key == "--verify-frame-yaw")  // 1: the sweep's consistency test fits each frame's azimuth offset
    options->localizer.sweep_verify_frame_yaw = x != 0;
  else if (key == "--sweep-vp")  // 1: the all-frames resection also fits segments to vanishing points
    options->localizer.sweep_vanishing_points = x != 0;
  else if (key == "--sweep-vp-min-px")  // the shortest segment the vanishing points take
    options->localizer.vanishing_min_segment_px = x;
  else if (key == "--sweep-vp-gate-deg")  // a segment's angle to its vanishing point under the hypothesis
    options->localizer.vanishing_gate_rad = x * 3.14159265358979 / 180.0;
  else if (key == "--map-accuracy")  // metres: tolerances widen to the map error over the line's depth
    options->localizer.map_sigma_m = x;
  else if (key == "--map-accuracy-scale")  // the factor k of k x map accuracy / depth
    options->localizer.map_sigma_scale = x;
  else if (key == "--sweep-same-place")  // metres: sweep hypotheses this close are one place, not rivals
    options->localizer.sweep_same_place_m = x;
  else if (key == "--max-rms")  // px: the largest reprojection rms of an accepted pose (2.5)
    options->localizer.max_rms_px = x;
  else if (key == "--single-agreement")  // 1: a single frame's resection must keep the lines' agreement
    options->localizer.single_keeps_agreement = x != 0;
  else if (key == "--resection-move")  // 1: report the lines a single frame's resection keeps (trace)
    options->localizer.report_resection_move = x != 0;
  else if (key == "--max-position-std")  // metres (0.5; 0: off): refuse a pose its points do not fix
    options->localizer.max_position_std_m = x;
  else if (key == "--covariance-map-sigma")  // metres: the map's error in the reported covariance
    options->localizer.covariance_map_sigma_m = x;
  else if (key == "--covariance-min-rms")  // px (0: off): a single frame's covariance scaled by at least this RMS
    options->localizer.covariance_min_rms_px = x;
  else if (key == "--covariance-ahrs")  // 0: all-frames sweeps report the AHRS priors scaled by sigma0^2
    options->localizer.covariance_ahrs_own_sigma = x != 0;
  else if (key == "--level-keeps-centre")  // 1 (default): one-frame sweeps keep the resected centre
    options->localizer.sweep_level_pose_keeps_centre = x != 0;
  else if (key == "--frame-covariances")  // 0: one-frame sweeps report only the reference frame's
    options->localizer.sweep_frame_covariances = x != 0;
  else if (key == "--covariance-point-sigma")  // metres: each corner's own map error, all-frames sweeps' report
    options->localizer.covariance_map_point_sigma_m = x;
  else if (key == "--position-map-sigma")  // metres: the map accuracy the position test assumes
    options->localizer.position_map_sigma_m = x;
  else if (key == "--ambiguity-ratio")  // refuse when a distinct pose scores this share of the best
    options->localizer.ambiguity_ratio = x;
  else if (key == "--sweep-same-place-ambiguity")  // that ratio for sweeps with --sweep-same-place
    options->localizer.sweep_same_place_ambiguity_ratio = x;
  else if (key == "--sweep-lofo")  // metres: refuse a sweep that one frame left out moves this far
    options->localizer.sweep_lofo_max_shift_m = x;
  else if (key == "--sweep-unique-corners")  // 1: a frame line whose corner end fits two model edges is no control point
    options->localizer.sweep_unique_corners = x != 0;
  else
    return false;
  return true;
}

}  // namespace mapfix::locate_eval
