#pragma once
// Absolute localization with no prior pose (seed chapter 7): a query of Vertical Line Features (one
// frame, or a yaw sweep merged by azimuth into a panorama) against a bound database.
//
//   conventional  seed 7.2.2: bases from pairs of long, spread query lines; every other end point
//                 votes for the (view, basis) entries of its 2D bin; the best-voted bases are
//                 hypotheses.
//   enhanced      seed 7.3.3: each query line and its duplicate are a basis; its 1D series is
//                 compared with every panorama line's (the seed's NCC, or the one-sided coverage
//                 that tolerates clutter: LocalizerConfig::similarity); pairs that are the maximum
//                 of their row and column (>= the least similarity, optionally runner_up_ratio
//                 above the second) are
//                 candidate matches; views are ranked by their number of candidates and RANSAC
//                 draws pairs of candidates.
//
// Either way a hypothesis is two line correspondences -> a 4-DoF gravity-aligned pose
// (level_pose.hpp) -> viewpoint consistency: the view's model lines projected under it must land
// on query lines of the same class -> linear refit on the consistent end points -> P2P resection
// (core/resection) of a single frame, or for a sweep one resection over the corner ends of all its
// frames (sweep_pose.hpp): pose and covariance of every frame. The best hypothesis is
// refused when too few lines agree, when the resection does not fit, or when a hypothesis with a
// different pose scores nearly as well (two near-identical facades): a wrong confident pose is
// worse for an autopilot than none.
//
// init() carves every buffer from the arena; locate() allocates nothing.
#include <cstddef>
#include <cstdint>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/locate/edge_support.hpp"
#include "mapfix/locate/hashing.hpp"
#include "mapfix/locate/level_pose.hpp"
#include "mapfix/locate/locate_db.hpp"
#include "mapfix/locate/resection_memo.hpp"
#include "mapfix/locate/sweep_pose.hpp"
#include "mapfix/resection/p2p.hpp"

namespace mapfix {

enum class LocateMethod : std::uint8_t { kConventional, kEnhanced };

struct LocalizerConfig {
  std::uint32_t max_query_lines = 256;  // at most Localizer::kMaxQueryLines
  std::uint32_t max_candidates = 4096;
  // Conventional voting.
  std::uint32_t max_query_bases = 48;
  std::uint32_t candidates_per_basis = 4;
  double min_vote_fraction = 0.5;  // of the basis's expected votes (the seed: 70 %)
  std::uint32_t min_votes = 3;
  std::uint32_t vote_radius_bins = 1;  // also vote in the neighbouring bins (seed 7.4.1, Gavrila)
  // Vote from a copy of the table made at init whose keys hold their neighbours' bases already
  // (dilated_votes.hpp): the same votes and decisions, one run read per point instead of
  // (2 vote_radius_bins + 1)^2, no per-entry stamp; up to that factor more memory (the block:
  // docs/LOCALIZATION.md section 7 "Session 11 (time)").
  bool vote_table_dilated = false;
  // Bases per query line (0: no cap). With a cap the max_query_bases are taken in score order
  // from the Localizer::kQueryBasisPool best, each query line in at most this many
  // (spreadBasesOverLines, hashing.hpp): the table is read for more distinct lines instead of
  // the same long line paired with every other. Opt-in: in the evals 1 gives more poses and a 5x
  // cheaper block vote, 0 wrong, but every Castle-simu pose it adds is one the uncapped vote refuses
  // as ambiguous (a rival 0.5-0.8 m away, the castle turned 90 or 180 degrees): the cap never tries
  // the rival, so the ambiguity rule cannot weigh it; it also loses Castle's frame 1 (2-4 gave the
  // block a confident wrong frame): docs/LOCALIZATION.md section 7 "Session 10 (chance pose)".
  // Session 11: 1 too locates 2 confident wrong block frames on five random sets of 48.
  std::uint32_t max_bases_per_query_line = 0;
  // With max_bases_per_query_line, also vote the best-scored max_query_bases that the cap left out
  // (after the capped ones): every hypothesis of the uncapped vote is tried too, so no place and no
  // rival of the ambiguity rule is lost to the cap. Opt-in: it locates what the uncapped vote does
  // (2 more block segment places) for 7-15 % more table entries (section 7 "Session 10").
  bool cap_adds_best_bases = false;
  // With cap_adds_best_bases: how many of the best-scored bases are added (0: max_query_bases, as in
  // session 10). Fewer read fewer entries, but a rival the later of them would vote is not tried.
  std::uint32_t cap_best_bases = 0;
  // Enhanced matching: how a query line's series is compared with a panorama line's (hashing.hpp),
  // and the least similarity of a candidate (min_ncc for the seed's NCC, min_coverage else).
  // Coverage defaults from the rooms evaluation (docs/LOCALIZATION.md section 7): scored above the
  // chance the query's line density gives (seriesCoverageAboveChance), at least 0.3, and 10 % above
  // the runner-up in row and column.
  SeriesSimilarity similarity = SeriesSimilarity::kNcc;
  double min_ncc = 0.8;
  double min_coverage = 0.3;
  double coverage_neighbour_credit = 0.5;
  bool coverage_above_chance = true;
  double coverage_runner_up_ratio = 1.1;
  double runner_up_ratio = 1.0;  // 1.2: "20 % above the runner-up in row and column"
  // Panorama views (ranked by candidates) whose candidates go to RANSAC; at most 16. Session 7: 4 -> 16
  // found the right room for 13/18 rooms sweeps with coverage (was 10/18) and one more block sweep,
  // changed nothing else and cost no measurable time (docs/LOCALIZATION.md section 7, "Rooms").
  std::uint32_t views_to_verify = 16;
  std::uint32_t ransac_iterations = 200;
  // Viewpoint consistency, in view units (perspective: normalized; panorama: radians).
  double match_tolerance = 0.012;    // the two-line pose
  double refined_tolerance = 0.004;  // after the refits: what the hypothesis is scored by
  double end_tolerance = 0.03;       // an end point is a control point only this close to its model corner
  double min_overlap = 0.5;          // vertical overlap / shorter line
  // The map's accuracy (metres; 0: exact, the tolerances above alone). A model line off by
  // map_sigma_m moves in the query by about map_sigma_m / depth view units (depth under the
  // hypothesis: along the view axis for a frame, horizontal for a panorama), so its consistency
  // tolerance is max(tolerance, map_sigma_scale x map_sigma_m / depth): a far line is held to the
  // base tolerance, a near one to what the map can promise.
  double map_sigma_m = 0.0;
  double map_sigma_scale = 1.0;
  // Sweeps: each frame's AHRS yaw difference and tilt errors move its lines by ~1 deg in azimuth,
  // which one 4-DoF pose for the whole sweep cannot absorb; the tolerances widen by this factor.
  double sweep_tolerance_scale = 3.0;
  // Acceptance.
  std::uint32_t min_inliers = 4;
  std::uint32_t min_inliers_sweep =
      12;  // a sweep's wider tolerances: 10 lines of 18 happen by chance (rooms eval)
  double min_inlier_fraction = 0.4;  // of the view's model lines expected in the query
  // Diagnostics: fill ViewEvidence::unseen and unexplained_tall (one more consistency pass per
  // verified view). A query line tall_line_extent tall (view units: tan-elevation span for
  // panoramas) is taken for structure (a wall corner, a pillar, an opening) rather than clutter.
  bool view_free_space = false;
  double tall_line_extent = 0.8;
  // Opt-in (docs/LOCALIZATION.md section 7, session 7): choose among the verified views' best
  // hypotheses by the share of their expected lines found instead of the count (and refuse as
  // ambiguous when a distinct pose comes within ambiguity_ratio of that share).
  bool choose_view_by_fraction = false;
  // Opt-in (> 0): LocateResult::candidates keeps only the candidates of the views whose best
  // hypothesis finds this share of its expected lines; every other view is refused.
  double min_view_fraction = 0.0;
  // Opt-in (docs/LOCALIZATION.md section 7 "Rooms", session 9): after verification, every query line
  // is matched again against the chosen view's model lines (and those of the views within the
  // verification radius) under the hypothesis, its position and yaw refitted to the matches'
  // azimuths (from the inliers', a few rounds): LocateResult::guided_matches. Several query lines may take
  // one model line (an edge broken by furniture is two lines). Reported only: the pose, its acceptance and
  // the candidates are the same with or without it.
  bool guided_matches = false;
  // A single frame expects only the model lines inside its image. A sweep (panorama query) expects,
  // when this is set, only those inside one of its frames' images (both ends in the same frame,
  // under the hypothesis and each frame's AHRS tilt and yaw difference); false: every line of the
  // panorama view in front, also those above or below all its frames.
  bool expect_in_sweep_frames = false;
  double ambiguity_ratio = 0.8;      // refuse when a distinct pose scores this close to the best
  // Opt-in (> 0, radians; docs/LOCALIZATION.md section 7 "Castle-simu", session 10): a compass. A
  // hypothesis whose frame-0 heading (the AHRS yaw, level_frame.hpp) is further than this from
  // LocateQuery::heading_rad is not tried, so it is neither the best nor the ambiguity rule's
  // rival: a near-symmetric building turned by 90 or 180 degrees (Castle-simu's tower, 13 of its 24
  // frames refused as ambiguous) is told apart by where the camera faces (seed 7.5, future work).
  // The window must hold the compass's whole error: beyond it the right pose is never tried and a
  // turned twin can be located instead. 0 (default): the heading is unknown (the evals' AHRS yaw
  // carries an unknown offset).
  double heading_window_rad = 0.0;
  // Opt-in (> 0; docs/LOCALIZATION.md section 7 "Castle-simu", session 10 rival's resection): a
  // single frame's runner-up that comes within ambiguity_ratio is resected as the best is (its
  // control points, P2P); it is no rival when its resection stays at its pose but fits its control
  // points worse than this x the best's RMS. A rival whose resection fails,
  // has too few control points or leaves its pose stays a rival. LocateResult::runner_up_rms_px.
  double rival_rms_ratio = 0.0;
  // Both resections need this many control points for their RMS to be compared (8: 10 degrees of
  // freedom each); a best fitted exactly by 4 points (block segments, seed 1, frame 42: 0.00 px,
  // 0.79 m off) says nothing about its rival's 1.3 px.
  std::uint32_t rival_min_control_points = 8;
  // Opt-in (> 0; docs/LOCALIZATION.md section 7 "Castle-simu", session 11 edge check): a single
  // frame's runner-up that comes within ambiguity_ratio is no rival when, both resected (their
  // control points, P2P), the image's edges lie along this many times as much of the best's visible
  // model outline as of the rival's (every model edge, all directions, hidden lines removed:
  // LocateQuery::image_support, edge_support.hpp), and along at least edge_check_min_share of the
  // best's own. Needs the image: without image_support nothing changes. A rival whose resection
  // fails, leaves its pose or has fewer than rival_min_control_points stays a rival.
  // LocateResult::edge_support, runner_up_edge_support.
  double edge_check_ratio = 0.0;
  // The share of the best's visible outline the image must show for the edge check to speak: a
  // pose whose own outline the image mostly lacks explains nothing (the block's wrong single 9:
  // 0.20, Castle-simu's right bests 0.81-0.90).
  double edge_check_min_share = 0.5;
  // Opt-in (docs/LOCALIZATION.md section 7 "Castle-simu", session 12 tilt re-fit): before a single
  // frame's best and runner-up are compared (the ambiguity rule) and the final count, each one's
  // roll / pitch, which the AHRS fixed for every hypothesis, is let move (a Gauss-Newton over tilt,
  // yaw and position on its consistent lines, the tilt held by a prior of refit_tilt_sigma_rad and
  // bounded by refit_tilt_max_sigmas of it), and its lines are recounted; a re-fit that finds fewer
  // lines is not kept. On the unseen AHRS draws the true pose came second, its lines lost to the
  // draw's 1.3-3 deg tilt error, behind a turned twin (a confident wrong pose).
  bool refit_tilt_before_ranking = false;
  double refit_tilt_sigma_rad = 0.01745;  // the AHRS's stated roll / pitch sigma, ~1 deg
  double refit_tilt_max_sigmas = 3.0;
  // With refit_tilt_before_ranking: false (default), the re-fit is a refusal test only: the frame
  // is refused as ambiguous when the re-fitted pair ranks otherwise or comes within ambiguity_ratio,
  // and everything else (the floors, the rule, the resection and its tests) runs on the hypotheses
  // under the AHRS tilt, as without it. Two more degrees of freedom lift chance lines too: letting
  // the re-fitted best go on located 4 new wrong poses on the block's default lines (15-75 m off:
  // more matched lines, hence more control points and a smaller position std), the re-fitted count
  // in the floors one on Castle (s45 f5). True: the re-fitted hypotheses go on (kept for the record).
  bool refit_tilt_counts_lines = false;
  // Report only (docs/LOCALIZATION.md section 7 "Outdoor block", session 11 edge share): a single
  // frame's resected pose is asked of LocateQuery::image_support (the share of its visible model
  // outline the image's edges show), LocateResult::pose_edge_support; no decision changes. No floor
  // on it is a rule: on the block wrong poses score 0.17-0.67, right ones 0.30-0.77.
  bool report_edge_share = false;
  // Viewpoint consistency at the resected pose (docs/LOCALIZATION.md section 7 "Outdoor block",
  // session 12 visibility recheck): the hypothesis's matched database lines, fitted from their
  // view, asked again at the single frame's resected pose through the caller's model
  // (LocateQuery::image_support, PoseImageSupport::matchedVisibility: the hidden-line test; in the
  // image, in front of the camera, not occluded). Opt-in (> 0): a frame is refused when less than
  // this share of the matched lines' length is visible there (unknown, no model: nothing changes).
  // On the block a 0.5 floor refuses both confident wrong default frames (0.093, 0.000) and keeps
  // every right pose measured (block 0.834-1.000, Castle-simu 0.664-1.000); the segments' sub-metre
  // wrongs see their lines (0.829-1.000). Opt-in: Castle-simu and rooms are only unchanged.
  // report_matched_visibility: reported only (LocateResult::matched_visibility).
  double min_matched_visible_share = 0.0;
  bool report_matched_visibility = false;
  // Single frames, opt-in (> 0, rad; docs/LOCALIZATION.md section 7 "Castle-simu", session 13): the
  // resection again without each matched line's control points (a jackknife over the lines); the
  // frame is refused when leaving one line out turns the pose by more than this, or leaves fewer
  // than 4 points (the pose rests on that line). On Castle-simu's unseen AHRS draws every near-wrong
  // pose (2.4-7.8 cm / 3.4-9.1 deg off) has 1-6 matched lines off their model edge under the truth
  // (15.7-115 px), whose corners pull a 4-10-point resection: a pose one line makes is no fix.
  // Measured there: at 180 deg (only a pose resting on one line refused) 4 of the 7 near wrongs the
  // re-fit leaves are refused, and 7 right frames of 784; no limit reaches zero wrong.
  double single_leave_line_out_max_turn_rad = 0.0;
  // Single frames, opt-in (> 0; docs/LOCALIZATION.md section 7 "Castle-simu", session 14 outline
  // share): the frame is refused when the image's edges show less than this share of its resected
  // pose's visible model outline (every edge the hidden-line test keeps, horizontals too: the
  // share report_edge_share reports; LocateQuery::image_support, unknown: nothing changes). The
  // vertical lines a near-wrong pose fits (3-9 deg off: one of them the image of another edge)
  // say nothing of the roof and wall horizontals, which the turn puts off their image edges: on
  // Castle-simu's unseen AHRS draws every near wrong shows 0.20-0.40, the right poses 0.68-0.93
  // but one (0.37). On the outdoor block right poses show 0.30-0.77 (session 11): a floor refuses
  // them there. 0.5 is edge_check_min_share's value (the share the edge check wants of a best).
  double min_pose_edge_share = 0.0;
  // Single frames, opt-in (> 0; session 14 outline rival): a frame the ambiguity rule accepts is
  // refused as ambiguous when its runner-up (any count of lines), at its hypothesis or resected
  // (the larger count), shows at least this x the image-edge hits of the best's resected outline:
  // the lines said one pose, the rest of the model another. Castle-simu's tower turned by 90 or 180
  // degrees outvotes its true pose by lines (6 to 2-4) while the true one shows more of the outline;
  // right frames' runner-ups show at most 0.74 x their best's (150 AHRS draws). Costs two
  // resections and up to three renders on every frame with a runner-up (LocateQuery::image_support;
  // unknown: nothing changes).
  double outline_rival_ratio = 0.0;
  // With outline_rival_ratio, opt-in (> 0; docs/LOCALIZATION.md section 7 "Castle-simu", session
  // 15 outline climb): before that comparison the runner-up's pose is turned about its camera centre
  // and moved to its most image-edge hits (climbOutline: steps of this, halved outline_climb_levels
  // - 1 times; moves scaled by the depth of the best's matched lines), and the best's too when the
  // climbed runner-up reaches the ratio (a climb never lowers a count). Castle-simu's true runner-up
  // 3-5 cm off at its hypothesis, or resected from 4-6 corners, sits beside its edges, where the
  // 1-pixel hit band misses most of its outline. 0.5 deg (2 levels): 8 -> 5 wrong on 10000 unseen
  // frames, no right one lost; up to about 50 renders more per frame with a runner-up.
  double outline_climb_step_rad = 0.0;
  int outline_climb_levels = 2;
  // Single frames, opt-in (> 0, radians; needs outline_climb_step_rad; docs/LOCALIZATION.md section 7
  // "Castle-simu", session 17 located climb): the located pose is climbed onto the image's edges as
  // the rival's is, and refused when the climb turns it by more than this: the image puts the
  // model's outline elsewhere than its corners did. Castle-simu's frame 29 under some AHRS draws is
  // resected 2.1 deg off from 6 corners and climbs 2.8 deg (to 0.95 deg off); right poses climb at
  // most 0.5 deg at a 0.5 deg step (draws 1-600). One climb per located frame.
  double located_climb_max_turn_rad = 0.0;
  // Single frames, opt-in (> 0; docs/LOCALIZATION.md section 7 "Castle-simu", sessions 20 and 21
  // orbit rival): the located pose orbited by 90, 180 and 270 deg about the vertical through its
  // matched lines' mean and, when another, through the centre of the turn that lands them on the
  // model's lines around them (symmetryPivot, orbit_pivot.hpp), each climbed onto the image's edges
  // (outline_climb_step_rad's climb), and the frame refused as ambiguous when one shows at least
  // this times the hits of the located pose climbed the same way. A near-square tower turned by 90
  // or 180 deg shows the same vertical lines; its rival from the hashing is often not the truth
  // (under other database views, a map a nanometre off), but the turned pose's orbit is. 0.8
  // measured on Castle-simu: the defaults' 17 -> 6 wrong of draws 1-50; the exact-map checks' 0 of
  // draws 1-600 kept, 11 -> 0 and 15 -> 0 wrong of 2000 frames on nanometre maps (in and out of
  // sample), the on-axes views' 355 -> 0 of draws 1-300; of the right frames on maps within 1 mm,
  // one lost (of 14655); three to six renders and climbs per located frame.
  double orbit_rival_ratio = 0.0;
  double distinct_position_m = 0.5;
  double distinct_yaw_rad = 0.17;
  // Sweeps, opt-in (docs/LOCALIZATION.md section 7, sessions 7 and 8): for the ambiguity rule,
  // hypotheses closer than this (and distinct_yaw_rad) are one place, not rivals: on the block, 12
  // of 13 sweeps refused as ambiguous had best and runner-up both 0.1-2.1 m from the truth, refits
  // of one place to a map off by 0.2 m. 0: distinct_position_m. The resection's agreement test
  // keeps distinct_position_m.
  double sweep_same_place_m = 0.0;
  // With sweep_same_place_m, a sweep's ambiguity rule uses this ratio instead of ambiguity_ratio
  // (0: ambiguity_ratio). Opt-in (docs/LOCALIZATION.md section 7 "Outdoor block", session 8 lofo):
  // merging one place's refits removes the near rivals, so the distinct ones must be further
  // behind; on the block the merging's 2 wrong sweeps had rivals at 0.71 and 0.75, the right 0.60;
  // on 36 more, wrong 0.73-0.75 and right 0.64-0.78: a stricter rule, not a separating test.
  double sweep_same_place_ambiguity_ratio = 0.0;
  // Verification also uses the lines of database views whose camera is this close to the
  // hypothesis (0: only the hypothesis's own view). Negative: from the database's view spacing
  // for single frames, verify_radius_spacings x the median distance of a view to its nearest
  // other view, so that a hypothesis must also explain what the neighbouring views see (a
  // repetitive street's wrong twin does not); 0 for sweeps, whose panorama views already hold all
  // that is visible from their spot (their neighbours' hidden lines, at a sweep's 3x wider
  // tolerance, let a wrong room through in the rooms evaluation).
  double verify_radius_m = -1.0;
  double verify_radius_spacings = 2.0;
  double max_rms_px = 2.5;
  // Sweeps: the resected pose must keep all but this many of the hypothesis's consistent lines
  // (and stay within distinct_position_m / distinct_yaw_rad of it).
  std::uint32_t max_resection_loss = 1;
  // Opt-in (docs/LOCALIZATION.md section 7, "Outdoor block", "Session 11 (audit)"): single frames
  // pass that agreement test too (their resected centre and yaw under the AHRS tilt), so corner
  // ends that pull the resection off the pose the lines agreed on refuse the frame, not guess it.
  // Measured, not a default: it refuses most of the block's confident wrong single frames but
  // right ones too (Castle-simu 16 -> 9 of 40: the AHRS tilt error moves the level pose's yaw).
  bool single_keeps_agreement = false;
  // Report only: a single frame's resected level pose counted against the hypothesis's lines at
  // the refined and the match tolerance (LocateResult::resection_kept, resection_kept_wide), what
  // single_keeps_agreement would read. Two consistency passes per located frame, so off by default
  // (session 12 tidy: they ran on every frame for the report alone, docs/LOCALIZATION.md section 7).
  bool report_resection_move = false;
  double control_sigma_px = 1.0;
  // Sweeps: the final pose from the corner ends (and lines) of ALL frames (sweep_pose.hpp: 4-DoF pose
  // plus a rotation correction per frame, held to the AHRS by these sigmas); false (default): session
  // 5's P2P of the frame with most matches, the others from its level pose. Opt-in: on Castle-simu,
  // rooms and block it locates and refuses exactly what the default does (docs/LOCALIZATION.md
  // section 7, sessions 6 and 7), so the default stays.
  bool sweep_all_frames = false;
  double sweep_tilt_sigma_rad = 0.01745;  // AHRS roll / pitch, ~1 deg
  double sweep_yaw_sigma_rad = 0.01745;   // AHRS yaw differences within a sweep, ~1 deg
  bool sweep_frame_tilt = true;           // fit each frame's tilt (false: AHRS, its sigma in the covariance)
  bool sweep_frame_yaw = true;            // fit each frame's yaw difference (likewise)
  // With sweep_all_frames, also fit each frame's matched lines (point-to-line: the model edge's
  // projected ends on the image line), not only their corner ends: a frame without a corner gets its
  // yaw and roll from its lines (false: session 6's corner ends only; eval --sweep-lines 0).
  bool sweep_line_residuals = true;
  std::uint32_t max_frames = 64;          // of a sweep (io::LocateFramesOptions::max_frames)
  // Every frame of a sweep gets a pose: refused when one of them is not fixed by corner ends (and,
  // with sweep_line_residuals, lines) to this rotation standard deviation (from its covariance;
  // ~0.57 deg, a third of the 2-degree target). A frame with none keeps the AHRS tilt, ~1 deg
  // per axis, 2+ deg 1 time in 7; lines without a corner fix its yaw and roll, not its pitch (rooms
  // eval, docs/LOCALIZATION.md section 7). The covariance read has the AHRS priors at their own sigma
  // (SweepPose::frameAttitudeCovariance; session 11: scaled by a sigma0 of 0.05 a frame resting on
  // the AHRS alone passed at 0.09 deg and was posed 1.6 deg off).
  double sweep_max_rotation_std_rad = 0.01;
  // Opt-in (docs/LOCALIZATION.md section 7, "Rooms", session 8): a frame of a sweep whose attitude is
  // not fixed so gets no pose (LocateResult::framePosed) instead of refusing the whole sweep; the
  // others keep theirs and the reference frame is the best fixed one. With the vanishing points the
  // rooms' fixed frames are within 4.1 cm / 0.9 deg while the unfixed ones reach 2.3 deg.
  bool sweep_unfixed_frames_unposed = false;
  // Opt-in (docs/LOCALIZATION.md section 7, "Rooms", session 8 reach): a sweep's consistency test
  // fits each frame's azimuth offset (its AHRS yaw-difference and tilt errors move all its lines
  // alike): the mean residual of its lines matched within the tolerance + K x sweep_yaw_sigma_rad
  // (K = sweep_verify_frame_yaw_sigmas), at least sweep_verify_frame_yaw_lines of them, bounded by
  // K x sweep_yaw_sigma_rad; then the lines are matched again, each frame's moved by its offset, at
  // the tolerance; the one 4-DoF pose of the sweep stays. false: one pose for every frame's lines.
  // Rooms: 3 -> 8 sweeps located, but 2 of them 5.7 cm off (over the eval's 5 cm): stays off.
  bool sweep_verify_frame_yaw = false;
  std::uint32_t sweep_verify_frame_yaw_lines = 2;
  double sweep_verify_frame_yaw_sigmas = 3.0;
  // On by default (0.5 m, below; docs/LOCALIZATION.md section 1, session 8): refuse a located pose
  // whose position is not fixed to this standard deviation (metres, sqrt of the trace;
  // position_uncertainty.hpp) by its control points, each point's image sigma the resection's RMS
  // (at least control_sigma_px) combined with what a map off by position_map_sigma_m (metres)
  // moves it at its depth. A resection that absorbs the map's error fits well and reports a small
  // covariance of its own; this one does not shrink with the residuals. Default 0.5 m since session 10
  // (docs/LOCALIZATION.md section 7, "Outdoor block", "Session 10 (lead, position test)"): on further random
  // block sets the pixels-only std refuses every confident wrong single frame the defaults located (15.5
  // and 20.6 m off, std 0.50 and 0.97 m) and keeps every right pose measured (block 0.39 m, Castle-simu
  // millimetres); a pose whose std is over the outdoor 0.5 m start is not good enough to start the tracker
  // anyway. 0: no position test.
  double max_position_std_m = 0.5;
  double position_map_sigma_m = 0.0;
  // > 0 (metres): the reported covariance (LocateResult::covariance, frame_covariances) holds the
  // map's error the residuals cannot show: the seen block moved rigidly by this much per axis and
  // turned by it over twice the control points' spread (position_uncertainty.hpp mapCovariance).
  // 0: the database's (LocateDb::map_sigma_m, mapfix-db --map-sigma), and when that is 0 too (files
  // before session 9) the resection's covariance, bit for bit. Only the report changes, no test reads it: the
  // frame-attitude and position refusals stay as they were. Its own key, not position_map_sigma_m:
  // that one tunes a refusal (its threshold was measured with it), this one what a filter is told.
  double covariance_map_sigma_m = 0.0;
  // Opt-in (> 0, pixels): a single-frame resection's reported covariance is scaled by its residuals'
  // RMS held to at least this (resectionCovarianceWithMinRms, position_uncertainty.hpp). The RMS of
  // 4-8 corner ends (redundancy 2-10) scatters widely: Castle-simu's right frames fit to 0.05-1.9 px
  // and those under ~0.1 px were the overconfident ones (rotation NEES over 7.8 on 22 of 192, mean
  // 2.5; docs/LOCALIZATION.md section 7, "Session 13 (located covariance)"). Only the report changes.
  double covariance_min_rms_px = 0.0;
  // All-frames sweeps (sweep_all_frames): true: the reported frame covariances hold the AHRS priors
  // (sweep_tilt_sigma_rad, sweep_yaw_sigma_rad) at their own sigma and only the images' part scaled
  // by the fit's sigma0^2 (SweepPose::frameReportedCovariance); false: both scaled, the report before
  // session 10. Only the report changes: the frame-attitude refusal reads the AHRS at its own sigma
  // either way (since session 11).
  bool covariance_ahrs_own_sigma = true;
  // Opt-in (> 0, metres; with covariance_ahrs_own_sigma): all-frames sweeps' reported frame
  // covariances take each control point (and line end) as off by this much across the ray, its own
  // error apart from the map's shared one (a wall's offset, a pillar surveyed as its own block: the
  // rooms eval's pillars 3 cm, its walls 1 cm). A frame's two or three corners fix its attitude
  // exactly whatever their error, so the residuals do not show it (docs/LOCALIZATION.md section 7,
  // "Session 10 (rotation covariance)": rooms at 0.03 rotation NEES 9.9 -> 6.5 and 2.1 -> 1.2).
  // Only the report: the frame-attitude refusal leaves it out.
  double covariance_map_point_sigma_m = 0.0;
  // One-frame-resection sweeps (not sweep_all_frames): true: frame_covariances holds every frame's,
  // the reference's P2P covariance carried through framePose() plus the reference's and the frame's
  // own AHRS errors (sweep_tilt_sigma_rad, sweep_yaw_sigma_rad; frame_covariance.hpp); false: empty,
  // only the reference's (LocateResult::covariance). Only the report changes, never a decision.
  bool sweep_frame_covariances = true;
  // One-frame-resection sweeps: true: the level pose the other frames and the agreement test take
  // from the resected frame keeps its camera centre (levelPoseKeepingCentre); false: levelPoseFrom,
  // whose centre the reference's P2P-vs-AHRS tilt turns about the model's origin (~1 m on the
  // block, docs/LOCALIZATION.md section 7, "Session 10 (frame covariances)"). Default since session
  // 10: the same decisions on every default eval, and the block's one-frame sweep 1.67 m off with
  // --sweep-same-place 3 is refused instead of located.
  bool sweep_level_pose_keeps_centre = true;
  // Opt-in (> 0, metres; docs/LOCALIZATION.md section 1, "Leave one frame out"): a sweep solved
  // over all frames is resected again without each frame that has control points (its points,
  // lines and vanishing directions); it is refused when leaving one out moves the level pose's
  // centre more than this, or leaves too few points to resect (the position rests on one frame).
  // Measured on the block it does not separate wrong sweeps from right ones (section 7, lofo).
  double sweep_lofo_max_shift_m = 0.0;
  // Opt-in (docs/LOCALIZATION.md section 7, "Session 9 (corners)"): with sweep_all_frames, a frame
  // line is no control point (neither its corner ends nor its line) when one of its corner ends
  // lies within end_tolerance of a corner of another model edge of the view under the hypothesis:
  // the end could be either, and on the block most wrong control points are such ends (another
  // edge of the same pilaster, 0.4-0.7 m away, or the next pilaster).
  bool sweep_unique_corners = false;
  // With sweep_all_frames, also fit each frame's image segments of horizontal structure
  // (LocateQuery::segments, sweep_pose.hpp SweepDirectionObservation): a segment points at the
  // vanishing point of its model direction, which fixes the frame's pitch without a corner. The
  // directions are the database's wall directions (LocateDb::wall_azimuth_rad; none in files
  // before session 8: then nothing changes); a segment is attributed to the one it points at under
  // the hypothesis within vanishing_gate_rad, when no other direction and not the vertical come
  // within twice that. Opt-in (docs/LOCALIZATION.md section 7, session 8).
  bool sweep_vanishing_points = false;
  std::uint32_t max_query_segments = 2048;  // LocateQuery::segments kept (and sized) when enabled
  double vanishing_min_segment_px = 30.0;   // shorter segments point nowhere in particular
  double vanishing_gate_rad = 0.07;         // ~4 deg (AHRS error ~1 deg; 8 deg: the same on the rooms)
  // Time budget (0: none). core reads no clock: the caller passes one (microseconds, monotonic).
  // Voting and verification stop when the budget is spent and the query is refused ("time budget
  // spent"): a pose found before the competing hypotheses were tried could be the wrong one of two
  // near-identical facades.
  double time_budget_ms = 0.0;
  std::int64_t (*clock_us)() = nullptr;
};

struct LocateQuery {
  ViewKind kind = ViewKind::kPerspective;
  Span<const QueryLine> lines;    // perspective: one frame; panorama: sorted by azimuth
  Span<const QueryFrame> frames;  // frame 0 for a single frame
  // Sweeps (optional): every frame's lines before mergeSweepLines, for more control points in the
  // final resection (a line seen by two frames is one query line but a corner pair in each).
  Span<const QueryLine> frame_lines;
  // Sweeps (optional, sweep_vanishing_points): every frame's straight image segments.
  Span<const QuerySegment> segments;
  Camera camera;                  // all frames share it; its width/height bound the field of view
  // A compass's heading of frame 0 (AHRS yaw, level_frame.hpp), used with
  // LocalizerConfig::heading_window_rad; unknown unless heading_known.
  bool heading_known = false;
  double heading_rad = 0.0;
  // The frame's answer to "how much of this pose's model outline does the image show"
  // (LocalizerConfig::edge_check_ratio; single frames only). Null: not asked.
  PoseImageSupport* image_support = nullptr;
};

// Whether a model line, its ends in the query's level frame, lies inside one frame of the query,
// both ends in the same image: a Vertical Line Feature needs both corners in one frame, so a line
// no frame covers (a sweep's: above or below all of them) cannot be found and is not expected.
bool insideOneFrame(const LocateQuery& query, const Eigen::Vector3d& top, const Eigen::Vector3d& bottom);

// The best hypothesis of one verified view and the evidence for it, at the refined tolerance
// (LocateResult::verified: what the choice among views was made from).
struct ViewEvidence {
  std::uint32_t view = 0;
  LevelPose pose;
  std::uint32_t inliers = 0;   // expected model lines with a query line of their class on them
  std::uint32_t expected = 0;  // model lines expected in the query
  // With LocalizerConfig::view_free_space (else 0): expected model lines with no query line of
  // either class within the tolerance in azimuth: the panorama sees free space where the
  // hypothesis puts an edge of the model.
  std::uint32_t unseen = 0;
  // Tall query lines (LocalizerConfig::tall_line_extent) with no expected model line within the
  // tolerance in azimuth: the sweep sees a wall-high edge where the hypothesis's room has none.
  std::uint32_t unexplained_tall = 0;
  double fraction() const { return expected > 0 ? double(inliers) / double(expected) : 0.0; }
};

struct LocateResult {
  Status status = Status::kNotFound;  // kOk: located
  const char* reason = "not run";
  LevelPose level_pose;
  Pose camera_T_model;  // of frame `reference_frame`, P2P-refined
  Matrix6d covariance = Matrix6d::Zero();
  std::uint32_t reference_frame = 0;
  std::uint32_t view = 0;
  std::uint32_t inliers = 0;    // consistent lines of the best hypothesis
  std::uint32_t expected = 0;   // model lines of its view expected in the query
  std::uint32_t runner_up = 0;  // inliers of the best hypothesis with a distinct pose
  LevelPose runner_up_pose;          // its pose and view (when runner_up > 0): the rival the
  std::uint32_t runner_up_view = 0;  // ambiguity rule weighed against the best
  // LocalizerConfig::rival_rms_ratio, when the runner-up came within the ambiguity ratio: its lines
  // kept under its resected level pose (0: too few control points or the resection failed), its RMS,
  // whether the resection left its pose; the best's kept lines (its RMS in rms_px).
  std::uint32_t runner_up_resected = 0;
  double runner_up_rms_px = 0.0;
  bool runner_up_moved = false;
  std::uint32_t resected_inliers = 0;
  std::uint32_t runner_up_control_points = 0, control_points = 0;  // of the two resections
  // LocalizerConfig::edge_check_ratio, when it was asked: how much of the resected best's and
  // rival's visible model outline the image shows (segments 0: not asked, or that pose not resected).
  EdgeSupportScore edge_support, runner_up_edge_support;
  // LocalizerConfig::report_edge_share or min_pose_edge_share: the same of the single frame's
  // resected pose, once its resection fits (segments 0: not asked, or unknown).
  EdgeSupportScore pose_edge_support;
  // LocalizerConfig::located_climb_max_turn_rad: how far the climb turned the single frame's resected
  // pose (radians; negative: not asked, or the image did not answer).
  double located_climb_turn_rad = -1.0;
  // min_matched_visible_share or report_matched_visibility: the single frame's matched lines seen
  // from its resected pose, once its resection fits (lines 0: not asked or unknown).
  MatchedVisibility matched_visibility;
  std::uint32_t hypotheses = 0;
  // Conventional: the query bases voted and the table entries they read (the vote's cost, which
  // the wall-clock time on a shared machine hides).
  std::uint32_t bases_voted = 0;
  std::uint64_t vote_entries = 0;
  bool out_of_time = false;  // the time budget ran out (then status is kNotFound)
  double rms_px = 0.0;
  // One-frame resections, once they fit: how far the resected level pose (under the AHRS tilt)
  // left the hypothesis the lines agreed on, and, with LocalizerConfig::report_resection_move (else
  // 0), how many of its consistent lines it keeps at the refined and at the match tolerance (what
  // the agreement test reads).
  double resection_shift_m = 0.0, resection_turn_rad = 0.0;
  // LocalizerConfig::single_leave_line_out_max_turn_rad, once the resection fits: the largest turn
  // and centre shift of the pose when one matched line's control points are left out (infinity:
  // some line cannot be left out), and the lines left out.
  double leave_line_out_turn_rad = 0.0, leave_line_out_shift_m = 0.0;
  std::uint32_t leave_line_out_lines = 0;
  std::uint32_t resection_kept = 0, resection_kept_wide = 0;
  // Of the resected pose (position_uncertainty.hpp, LocalizerConfig::position_map_sigma_m), once
  // the resection fits; 0 before.
  double position_std_m = 0.0;
  // Of a sweep solved over all frames with sweep_lofo_max_shift_m: the largest move of the centre
  // when one frame is left out (infinity: some frame cannot be left out), and the number of frames
  // with control points; 0 before.
  double lofo_shift_m = 0.0;
  std::uint32_t lofo_frames = 0;
  Span<const LineCorrespondence> candidates;  // what hashing proposed (for the truth tables)
  Span<const LineCorrespondence> inlier_matches;
  // LocalizerConfig::guided_matches: each query line's model line under the refitted hypothesis
  // (score = |azimuth residual|), whenever there is a hypothesis, accepted or not; else empty.
  Span<const LineCorrespondence> guided_matches;
  LevelPose guided_pose;  // the pose they are matched under (reported only, never the result's pose)
  Span<const ViewEvidence> verified;  // per view that gave a hypothesis (at most kMaxVerifiedViews)
  // Sweeps solved over all frames: every frame's pose (else empty: framePose()).
  Span<const Pose> frame_poses;
  // Every frame's covariance: all-frames sweeps; one-frame-resection sweeps with
  // LocalizerConfig::sweep_frame_covariances (the reference's = covariance). Else empty.
  Span<const Matrix6d> frame_covariances;
  // Per frame of such a sweep, 1 when it has a pose (LocalizerConfig::sweep_unfixed_frames_unposed);
  // empty: every frame has one.
  Span<const std::uint8_t> frame_posed;
  bool framePosed(std::size_t frame) const { return frame_posed.empty() || frame_posed[frame] != 0; }
  double score() const { return expected > 0 ? double(inliers) / double(expected) : 0.0; }
  // The pose of any frame of the query (sweeps: every frame): frame_poses when there are, else from
  // the level pose and the frame's AHRS attitude.
  Pose framePose(const LocateQuery& query, std::uint32_t frame, const Eigen::Matrix3d& level_R_model) const;
};

class Localizer {
 public:
  static constexpr std::size_t kMaxVerifiedViews = 16;
  // The voting counts in 16 bits, two votes per query line at most (Localizer::init refuses more).
  static constexpr std::uint32_t kMaxQueryLines = 32767;
  // With max_bases_per_query_line, the best-scored bases the cap chooses from.
  static constexpr std::size_t kQueryBasisPool = 256;
  static std::size_t arenaBytes(const LocalizerConfig& config, const LocateDb& db);
  [[nodiscard]] Status init(const LocalizerConfig& config, const LocateDb& db, Arena* arena);
  [[nodiscard]] Status locate(const LocateQuery& query, LocateMethod method, LocateResult* result);
  const Eigen::Matrix3d& levelRModel() const { return level_R_model_; }
  // The verification radius in use for a query of this kind (verify_radius_m, or derived).
  double verifyRadius(ViewKind kind) const {
    if (config_.verify_radius_m >= 0) return config_.verify_radius_m;
    return kind == ViewKind::kPerspective ? spacing_radius_m_ : 0.0;
  }
  const LocalizerConfig& config() const { return config_; }
  // The control points of the last sweep's all-frames resection (empty if none ran): for
  // diagnosis against a truth (the block eval's corner classes).
  Span<const SweepControlPoint> sweepControlPoints() const {
    return Span<const SweepControlPoint>(sweep_points_.data(), sweep_point_count_);
  }

 private:
  struct Hypothesis {
    LevelPose pose;
    std::uint32_t view = 0;
    std::uint32_t inliers = 0;
    std::uint32_t expected = 0;
    bool valid = false;
  };
  struct Buffers;

  void conventional(const LocateQuery& query);
  void voteBasis(const LocateQuery& query, std::uint32_t qa, std::uint32_t qb);
  std::size_t votePoint(std::int32_t key0, std::int32_t bx, std::int32_t by, std::size_t touched);
  std::size_t votePointDilated(std::int32_t key0, std::int32_t bx, std::int32_t by, std::size_t touched);
  [[nodiscard]] bool initDilatedTable(Arena* arena);
  void enhanced(const LocateQuery& query);
  std::uint32_t matchView(const LocateQuery& query, std::uint32_t view);
  void ransacView(const LocateQuery& query, std::uint32_t view, std::uint32_t first, std::uint32_t count);
  void tryHypothesis(const LocateQuery& query, std::uint32_t view, const std::uint32_t (&q)[2],
                     const std::uint32_t (&m)[2]);
  std::uint32_t consistency(const LocateQuery& query, std::uint32_t view, const LevelPose& pose,
                            double tolerance, std::uint32_t* expected, bool record,
                            ViewEvidence* evidence = nullptr);
  // The model lines around a hypothesis (core/src/locate/localizer_nearby.hpp).
  template <typename Visit>
  void forEachNearbyLine(const LocateQuery& query, std::uint32_t view, const LevelPose& pose, Visit visit);
  std::uint32_t matchLines(const LocateQuery& query, std::uint32_t view, const LevelPose& pose,
                           double tolerance, std::uint32_t* expected, bool record, ViewEvidence* evidence);
  bool fitFrameYaws(const LocateQuery& query);
  void keepViewBest(const Hypothesis& h);
  // LocalizerConfig::heading_window_rad: whether the pose faces where the query's compass says
  // (true when either is unset).
  bool withinHeadingWindow(const LocateQuery& query, const LevelPose& pose) const;
  bool chooseViewByFraction(ViewKind kind);
  // Whether two hypotheses are rival places for the ambiguity rule (sweep_same_place_m).
  bool rivalPoses(ViewKind kind, const LevelPose& a, const LevelPose& b) const;
  // The ambiguity rule's ratio for this kind of query (sweep_same_place_ambiguity_ratio).
  double ambiguityRatio(ViewKind kind) const;
  // The position-uncertainty test (max_position_std_m): sets result->position_std_m, false (and the
  // reason) when the pose is not fixed to it.
  bool positionFixed(double position_std_m, LocateResult* result) const;
  // LocalizerConfig::report_edge_share or min_pose_edge_share (localizer_edge_check.cpp): the
  // resected pose's outline share into result->pose_edge_support; false when it is below
  // min_pose_edge_share.
  bool poseOutlineShown(const LocateQuery& query, const Pose& camera_T_model, LocateResult* result);
  // LocalizerConfig::located_climb_max_turn_rad (localizer_edge_check.cpp): the resected pose's climb
  // turn into result->located_climb_turn_rad; false when it is past the limit.
  bool poseStaysOnOutline(const LocateQuery& query, const Pose& camera_T_model, LocateResult* result);
  // The middles of the model's vertical lines near `centre` (localizer_edge_check.cpp): their count.
  int modelLinesAround(const Eigen::Vector3d& centre, const Eigen::Vector3d& up, double radius_m,
                       Eigen::Vector3d* out, int cap);
  // LocalizerConfig::orbit_rival_ratio (localizer_edge_check.cpp): no orbit of the located pose
  // about its scene shows as much of the image's edges (true when off or unknown).
  bool orbitsFallShort(const LocateQuery& query, const Pose& camera_T_model, LocateResult* result);
  // query.image_support->support(camera_T_model, score), remembered for the same pose (last_outline_).
  bool outlineSupport(const LocateQuery& query, const Pose& camera_T_model, EdgeSupportScore* score);
  // LocalizerConfig::min_matched_visible_share (localizer_edge_check.cpp): false when the pose hides
  // too much of its own matched lines; reports result->matched_visibility.
  bool matchedLinesVisible(const LocateQuery& query, const Pose& camera_T_model, LocateResult* result);
  // The map's error the reported covariance holds: the configuration's, else the database's.
  double covarianceMapSigma() const;
  void keepCandidatesOfViews(LocateResult* result);
  void weighViews(const LocateQuery& query);
  bool refit(const LocateQuery& query, LevelPose* pose);
  // LocalizerConfig::refit_tilt_before_ranking (localizer_tilt_refit.cpp).
  void refitTiltsBeforeRanking(const LocateQuery& query);
  void refitTilt(const LocateQuery& query, Hypothesis* h);
  // This query's re-fitted best and runner-up ranked otherwise than under the AHRS tilt, or came
  // within the ambiguity ratio (refit_tilt_before_ranking without refit_tilt_counts_lines).
  bool refit_tilt_ambiguous_ = false;
  bool fitTilt(const LocateQuery& query, LevelPose* pose) const;
  std::size_t tiltResiduals(const LocateQuery& query, const LineCorrespondence& match, const LevelPose& gate,
                            const LevelPose& pose, double* out) const;
  double tiltCost(const LocateQuery& query, const LevelPose& gate, const LevelPose& pose) const;
  bool overBudget();
  double scaled(const LocateQuery& query, double tolerance) const;
  double lineTolerance(ViewKind kind, double tolerance, const Eigen::Vector3d& top,
                       const Eigen::Vector3d& bottom) const;
  float similarity(std::uint32_t view, std::uint32_t line_in_view, std::size_t query_line) const;
  void finish(const LocateQuery& query, LocateResult* result);
  std::uint32_t referenceFrame(const LocateQuery& query) const;
  void finishSingle(const LocateQuery& query, LocateResult* result);
  void reportFrameCovariances(const LocateQuery& query, LocateResult* result);
  void finishSweep(const LocateQuery& query, LocateResult* result);
  bool poseFixedFrames(const LocateQuery& query, LocateResult* result);
  bool agreesWithoutEachFrame(const LocateQuery& query, const LevelPose& pose, std::size_t points,
                              std::size_t directions, const SweepPoseOptions& options, LocateResult* result);
  SweepPoseResult resectWithout(const LocateQuery& query, std::uint32_t frame, std::size_t points,
                                std::size_t directions, const SweepPoseOptions& options);
  std::size_t sweepControlPoints(const LocateQuery& query, Span<const LineCorrespondence> inliers);
  bool addSweepLine(const LocateQuery& query, const QueryLine& ql, const DbLine& ml);
  bool ambiguousCorners(const LocateQuery& query, const QueryLine& ql, std::uint32_t line) const;
  std::size_t sweepDirections(const LocateQuery& query);
  bool keepsAgreement(const LocateQuery& query, const LevelPose& resected, std::uint32_t inliers);
  void reportResectionMove(const LocateQuery& query, const LevelPose& resected, LocateResult* result);
  // The control points of a single frame's resection (observations_): the corner ends of `matches`
  // in `frame` near their model corners under `pose`.
  // in `frame` near their model corners under `pose`, but those of matches[skip].
  std::size_t singleControlPoints(const LocateQuery& query, std::uint32_t frame, const LevelPose& pose,
                                  Span<const LineCorrespondence> matches, std::size_t skip = SIZE_MAX);
  // LocalizerConfig::single_leave_line_out_max_turn_rad (localizer_leave_line_out.cpp); leaves
  // observations_ as the full set (n points) again.
  bool agreesWithoutEachLine(const LocateQuery& query, std::uint32_t frame, const Pose& initial,
                             const Pose& resected, std::size_t n, LocateResult* result);
  // LocalizerConfig::rival_rms_ratio (localizer_rival.cpp).
  struct HypothesisFit {
    bool resected = false;      // >= 4 control points and the resection converged
    bool moved = false;         // the resected level pose is a distinct pose from the hypothesis's
    std::uint32_t kept = 0;     // its lines consistent under the resected level pose
    std::uint32_t points = 0;   // control points
    double rms_px = 0.0;
    Pose initial;               // the P2P's starting pose: the hypothesis's in the reference frame
    ResectionResult resection;  // the P2P's, when it ran (points >= 4); its pose when resected
  };
  // Both rival checks weigh the same two resections: solved once per query (finish() clears it).
  struct RivalFits {
    bool done = false;
    bool certain = false;  // resectBothCertain's answer
    HypothesisFit rival, best;
  };
  const RivalFits& rivalFits(const LocateQuery& query, LocateResult* result);
  HypothesisFit resectHypothesis(const LocateQuery& query, const Hypothesis& h);
  bool resectBothCertain(const LocateQuery& query, HypothesisFit* rival, HypothesisFit* best,
                         LocateResult* result);
  bool rivalSurvivesResection(const LocateQuery& query, LocateResult* result);
  // The best's P2P from the first `n` control points of observations_: the rival check's
  // (best_resection_) when it resected exactly these points from `initial`, else solved here.
  ResectionResult resectBest(const LocateQuery& query, std::size_t n, const Pose& initial);
  // LocalizerConfig::edge_check_ratio (localizer_edge_check.cpp).
  bool rivalSurvivesEdgeCheck(const LocateQuery& query, LocateResult* result);
  // LocalizerConfig::outline_rival_ratio (localizer_edge_check.cpp): true when the runner-up's
  // outline (at its hypothesis or resected) outshines the best's resected one.
  bool rivalOutshinesBest(const LocateQuery& query, LocateResult* result);
  void climbBothOutlines(const LocateQuery& query, const Pose& best, const Pose& rival,
                         LocateResult* result) const;
  // The climb's settings (outline_climb_step_rad, _levels), its moves scaled by the depth of
  // `matches`' lines at `camera_T_model`.
  OutlineClimb outlineClimb(const Pose& camera_T_model, Span<const LineCorrespondence> matches) const;
  double matchedDepth(const Pose& camera_T_model, Span<const LineCorrespondence> matches) const;
  void addCandidate(std::uint32_t q, std::uint32_t line, float score);
  // LocalizerConfig::guided_matches (localizer_guided.cpp).
  void guidedMatches(const LocateQuery& query, LocateResult* result);
  std::size_t guidedPass(const LocateQuery& query, const LevelPose& pose, bool record);
  bool refitAzimuths(const LocateQuery& query, Span<const LineCorrespondence> matches, LevelPose* pose) const;

  LocalizerConfig config_;
  LocateDb db_;
  Eigen::Matrix3d level_R_model_ = Eigen::Matrix3d::Identity();
  P2pResection p2p_;
  Span<std::uint16_t> votes_;
  Span<std::uint32_t> stamps_;
  Span<std::uint32_t> touched_;
  Span<std::uint32_t> dilated_offsets_;  // vote_table_dilated: per key, its run in dilated_entries_
  Span<std::uint32_t> dilated_entries_;
  Span<HashLine> hash_lines_;
  Span<std::uint8_t> basis_line_uses_;  // max_bases_per_query_line: bases per query line
  Span<std::uint8_t> query_series_;  // smoothed series (NCC) or counts (coverage), per query line
  Span<std::uint8_t> model_counts_;  // coverage: the database's series as counts
  Span<double> query_chance_;        // coverage: per query line, the chance coverage per class
  Span<float> ncc_;
  Span<LineCorrespondence> candidates_;
  Span<LineCorrespondence> inliers_;  // sized for every line of the database
  Span<LineCorrespondence> guided_;   // guided_matches: one per query line at most
  std::size_t guided_count_ = 0;
  Span<std::int32_t> query_used_;
  Span<std::uint8_t> query_near_;  // weighViews: query lines with an expected model line near in azimuth
  Span<double> query_dx_;          // sweep_verify_frame_yaw: each matched query line's azimuth residual
  Span<double> frame_yaw_;         // sweep_verify_frame_yaw: each frame's azimuth offset (0: none)
  Span<std::uint32_t> frame_yaw_lines_;
  Span<BearingPoint> bearings_;
  Span<Eigen::Vector3d> view_centres_;
  double spacing_radius_m_ = 0.0;  // verify_radius_spacings x the median view spacing
  Span<std::uint32_t> edge_stamps_;
  std::uint32_t edge_stamp_ = 0;
  Span<PointObservation> observations_;
  SweepPose sweep_;
  Span<SweepControlPoint> sweep_points_;
  std::size_t sweep_point_count_ = 0;  // of the last finishSweep
  Span<SweepLineObservation> sweep_lines_;
  std::size_t sweep_line_count_ = 0;
  Span<SweepDirectionObservation> sweep_directions_;
  Span<std::uint8_t> line_used_;
  Span<Pose> frame_poses_;
  Span<Matrix6d> frame_covariances_;
  Span<std::uint8_t> frame_posed_;
  std::size_t candidate_count_ = 0;
  std::size_t inlier_count_ = 0;
  std::uint32_t stamp_ = 0;
  Hypothesis best_, runner_;
  // The rival checks: the best's resection of this query's check, so that finishSingle does not
  // solve it again (same control points, same start: the same result), and both fits. Reset by finish().
  ResectionMemo best_resection_;
  RivalFits rival_fits_;
  // The image's score of the last pose asked of it by outlineSupport: the rival checks score the
  // best's resected pose, and finishSingle's outline floor asks for the same pose again (one depth
  // render and walk less per frame). Reset by finish().
  struct ScoredOutline {
    bool valid = false;
    bool answered = false;  // PoseImageSupport::support's return
    Pose camera_T_model;
    EdgeSupportScore score;
  };
  ScoredOutline last_outline_;
  FixedVector<Hypothesis, kMaxVerifiedViews> view_best_;  // each verified view's best hypothesis
  FixedVector<ViewEvidence, kMaxVerifiedViews> verified_;
  std::uint32_t hypotheses_ = 0;
  std::uint32_t bases_voted_ = 0;
  std::uint64_t vote_entries_ = 0;
  std::int64_t start_us_ = 0;
  bool out_of_time_ = false;
  bool initialized_ = false;
};

}  // namespace mapfix
