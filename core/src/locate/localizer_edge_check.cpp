// LocalizerConfig::edge_check_ratio: the ambiguity rule's runner-up weighed by the image's straight
// edges, all of them. Hashing and verification see only vertical lines; a near-square tower turned
// by 90 or 180 degrees shows the same verticals, but the rest of the model (roof and wall
// horizontals, slanted edges, the other buildings) lands elsewhere under the turned pose
// (docs/LOCALIZATION.md section 7 "Castle-simu", session 11 edge check).
#include <algorithm>

#include "mapfix/locate/localizer.hpp"
#include "mapfix/locate/orbit_pivot.hpp"

namespace mapfix {

// Both resected as finishSingle would (their corner ends, P2P), each resected pose asked of the
// image. The rival is dropped only when everything is certain: both resected from enough control
// points, the rival's resection stayed at its pose, the image answered for both, the image shows
// most of the best's outline and edge_check_ratio times as much of it as of the rival's. Counted,
// not shared: Castle-simu's 180-degree rivals see half the outline the best sees (11 pieces of 18)
// and that half is the tower, which the image shows as well under either pose.
bool Localizer::rivalSurvivesEdgeCheck(const LocateQuery& query, LocateResult* result) {
  const RivalFits& fits = rivalFits(query, result);  // with rival_rms_ratio on too: its resections
  const HypothesisFit &rival = fits.rival, &best = fits.best;
  // Each scored when resected, for the report; the decision needs both.
  const bool best_scored =
      best.resected && outlineSupport(query, best.resection.camera_T_model, &result->edge_support);
  const bool rival_scored = rival.resected && query.image_support->support(rival.resection.camera_T_model,
                                                                           &result->runner_up_edge_support);
  if (!fits.certain) return true;
  if (!best_scored || !rival_scored) return true;
  const EdgeSupportScore& b = result->edge_support;
  const bool explains_more =
      double(b.hits) >= config_.edge_check_ratio * double(result->runner_up_edge_support.hits);
  return !(b.share() >= config_.edge_check_min_share && explains_more);
}

// The best resected as finishSingle would, the rival both at its hypothesis (its lines' level pose
// under the AHRS tilt) and resected, each asked of the image; the rival's larger count weighs (the
// edge check's scores in the result: the best's and the rival's counted one). A rival's resection
// from its few corners can leave its pose (Castle-simu s82 frame 23: the hypothesis 5 cm from the
// truth, resected from 5 points to where the image shows a fifth of its outline).
bool Localizer::rivalOutshinesBest(const LocateQuery& query, LocateResult* result) {
  const RivalFits& fits = rivalFits(query, result);
  if (!fits.best.resected ||
      !outlineSupport(query, fits.best.resection.camera_T_model, &result->edge_support))
    return false;
  const Eigen::Matrix3d& camera_R_level = query.frames[referenceFrame(query)].camera_R_level;
  EdgeSupportScore rival;
  Pose rival_pose = runner_.pose.cameraTModel(level_R_model_, camera_R_level);
  if (query.image_support->support(rival_pose, &rival)) result->runner_up_edge_support = rival;
  if (fits.rival.resected && query.image_support->support(fits.rival.resection.camera_T_model, &rival) &&
      rival.hits > result->runner_up_edge_support.hits) {
    result->runner_up_edge_support = rival;
    rival_pose = fits.rival.resection.camera_T_model;
  }
  if (result->runner_up_edge_support.segments == 0) return false;
  if (config_.outline_climb_step_rad > 0)
    climbBothOutlines(query, fits.best.resection.camera_T_model, rival_pose, result);
  return double(result->runner_up_edge_support.hits) >=
         config_.outline_rival_ratio * double(result->edge_support.hits);
}

// LocalizerConfig::outline_climb_step_rad: the rival climbed to its most image-edge hits, then the
// best too when the climbed rival reaches the ratio (a climb never lowers a count, so a rival short
// of the best's unclimbed count stays short); the result's scores are the compared ones. The
// translation steps are scaled by the depth of the best's matched lines.
void Localizer::climbBothOutlines(const LocateQuery& query, const Pose& best, const Pose& rival,
                                  LocateResult* result) const {
  const OutlineClimb climb = outlineClimb(best, result->inlier_matches);
  result->runner_up_edge_support =
      climbOutline(*query.image_support, rival, result->runner_up_edge_support, climb, nullptr);
  if (double(result->runner_up_edge_support.hits) >=
      config_.outline_rival_ratio * double(result->edge_support.hits))
    result->edge_support = climbOutline(*query.image_support, best, result->edge_support, climb, nullptr);
}

OutlineClimb Localizer::outlineClimb(const Pose& camera_T_model,
                                     Span<const LineCorrespondence> matches) const {
  OutlineClimb climb;
  climb.step_rad = config_.outline_climb_step_rad;
  climb.levels = config_.outline_climb_levels;
  climb.depth_m = matchedDepth(camera_T_model, matches);
  return climb;
}

namespace {

Eigen::Vector3d lineMiddle(const DbLine& line) {
  return 0.5 * (Eigen::Map<const Eigen::Vector3d>(line.top_model) +
                Eigen::Map<const Eigen::Vector3d>(line.bottom_model));
}

}  // namespace

// The mean depth of the matched database lines' midpoints at the pose (1 m when none is in front).
double Localizer::matchedDepth(const Pose& camera_T_model, Span<const LineCorrespondence> matches) const {
  double sum = 0.0;
  int n = 0;
  for (const LineCorrespondence& m : matches) {
    const double z = camera_T_model.apply(lineMiddle(db_.lines[m.line])).z();
    if (z > 0) sum += z, ++n;
  }
  return n > 0 ? sum / n : 1.0;
}

// The resected pose's own outline in the image. Reported (report_edge_share): a pose made of another
// building's lines (the block's far wrong singles) was expected to find little of its model's edges
// there, but the block's right poses score as low as its wrong ones (docs/LOCALIZATION.md section 7
// "Outdoor block", session 11 edge share). A floor (min_pose_edge_share): Castle-simu's near wrongs,
// turned a few degrees about the vertical lines they fit, leave the horizontals off their edges
// (session 14). Single frames only (a sweep's edge map would be one frame's).
bool Localizer::poseOutlineShown(const LocateQuery& query, const Pose& camera_T_model, LocateResult* result) {
  const bool asked = config_.report_edge_share || config_.min_pose_edge_share > 0;
  if (!asked || query.kind != ViewKind::kPerspective || query.image_support == nullptr) return true;
  if (!outlineSupport(query, camera_T_model, &result->pose_edge_support)) {
    result->pose_edge_support = EdgeSupportScore();  // unknown: reported as not asked
    return true;
  }
  return config_.min_pose_edge_share <= 0 || result->pose_edge_support.share() >= config_.min_pose_edge_share;
}

// LocalizerConfig::located_climb_max_turn_rad. The resection puts the pose where its few corner
// ends fit; the climb, where the image shows its whole outline. Castle-simu's frame 29 fits 6
// corners 2.1 deg off the truth with an RMS of 1.75 px and shows half of its outline, enough for the
// share floor; its climb turns it 2.8 deg. A rotation, not a shift: the target is 2 deg, and the
// climb's moves of right poses stay within a centimetre either way (docs/LOCALIZATION.md section 7).
bool Localizer::poseStaysOnOutline(const LocateQuery& query, const Pose& camera_T_model,
                                   LocateResult* result) {
  if (config_.located_climb_max_turn_rad <= 0 || query.kind != ViewKind::kPerspective ||
      query.image_support == nullptr)
    return true;
  EdgeSupportScore start;
  if (!outlineSupport(query, camera_T_model, &start)) return true;  // unknown: nothing changes
  Pose climbed;
  climbOutline(*query.image_support, camera_T_model, start,
               outlineClimb(camera_T_model, result->inlier_matches), &climbed);
  result->located_climb_turn_rad =
      Eigen::AngleAxisd(climbed.rotation * camera_T_model.rotation.transpose()).angle();
  return result->located_climb_turn_rad <= config_.located_climb_max_turn_rad;
}

// The middles of the model's vertical lines within `radius_m` of `centre` (seen from above), each
// model edge once, at most `cap`: the lines a turn of the matched scene may land on (symmetryPivot).
int Localizer::modelLinesAround(const Eigen::Vector3d& centre, const Eigen::Vector3d& up, double radius_m,
                                Eigen::Vector3d* out, int cap) {
  if (++edge_stamp_ == 0) {
    for (std::uint32_t& s : edge_stamps_) s = 0;
    edge_stamp_ = 1;
  }
  int n = 0;
  for (const DbLine& line : db_.lines) {
    std::uint32_t& stamp = edge_stamps_[std::size_t(line.edge) * 2];
    if (stamp == edge_stamp_ || n == cap) continue;
    const Eigen::Vector3d middle = lineMiddle(line);
    const Eigen::Vector3d away = middle - centre;
    if ((away - away.dot(up) * up).norm() > radius_m) continue;
    stamp = edge_stamp_;
    out[n++] = middle;
  }
  return n;
}

// LocalizerConfig::orbit_rival_ratio. The pivots: the centre of the matched lines, the building
// whose vertical lines the pose rests on, about whose axis its turned twin stands; and the centre
// of the turn that lands the matched lines on the model's lines (symmetryPivot), that axis itself
// when only some of the building's corners are matched (session 21: three of the tower's four put
// the mean 3 cm off it, too far for the climb). Each orbit is the camera carried round a pivot's
// vertical, camera_T_model o M with M(p) = turn^T (p - c) + c, so the matched lines land where the
// twin's would; the climb then corrects what the pivot's offset from the tower's real axis leaves.
// Compared climbed with climbed: an unclimbed orbit of the truth sits beside its edges as far as
// the wrong pose sat beside them.
bool Localizer::orbitsFallShort(const LocateQuery& query, const Pose& camera_T_model, LocateResult* result) {
  if (config_.orbit_rival_ratio <= 0 || query.kind != ViewKind::kPerspective ||
      query.image_support == nullptr || result->inlier_matches.empty())
    return true;
  EdgeSupportScore start;
  if (!outlineSupport(query, camera_T_model, &start)) return true;  // unknown: nothing changes
  const Eigen::Vector3d up = level_R_model_.transpose() * Eigen::Vector3d::UnitZ();
  Eigen::Vector3d matched[kOrbitPivotMaxLines];
  const std::size_t n = std::min<std::size_t>(result->inlier_matches.size(), kOrbitPivotMaxLines);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    matched[i] = lineMiddle(db_.lines[result->inlier_matches[i].line]);
    mean += matched[i] / double(n);
  }
  double spread = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d away = matched[i] - mean;
    spread = std::max(spread, 2 * (away - away.dot(up) * up).norm());
  }
  Eigen::Vector3d around[kOrbitPivotMaxTargets];
  const int targets = modelLinesAround(mean, up, spread, around, kOrbitPivotMaxTargets);
  const OutlineClimb climb = outlineClimb(camera_T_model, result->inlier_matches);
  const EdgeSupportScore best = climbOutline(*query.image_support, camera_T_model, start, climb, nullptr);
  // True when the located pose turned by `angle` about the vertical through `pivot`, climbed onto
  // the image's edges, shows orbit_rival_ratio x the located pose's (climbed) hits.
  const auto outshines = [&](const Eigen::Vector3d& pivot, double angle) {
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(angle, up).toRotationMatrix();
    const Pose orbit(
        camera_T_model.rotation * turn.transpose(),
        camera_T_model.rotation * (pivot - turn.transpose() * pivot) + camera_T_model.translation);
    EdgeSupportScore seen;
    if (!query.image_support->support(orbit, &seen)) return false;
    const EdgeSupportScore climbed = climbOutline(*query.image_support, orbit, seen, climb, nullptr);
    return double(climbed.hits) >= config_.orbit_rival_ratio * double(best.hits);
  };
  for (int quarter = 1; quarter <= 3; ++quarter) {
    const double angle = quarter * 1.5707963267948966;  // 90 deg steps
    if (outshines(mean, angle)) return false;
    // Also about the centre of the turn that lands the matched lines on model lines, when that is
    // not the mean: a repeating scene's own centre (orbit_pivot.hpp).
    Eigen::Vector3d centre;
    if (symmetryPivot(Span<const Eigen::Vector3d>(matched, n), Span<const Eigen::Vector3d>(around, targets),
                      up, angle, &centre) &&
        (centre - mean).norm() > 1e-9 && outshines(centre, angle))
      return false;
  }
  return true;
}

bool Localizer::outlineSupport(const LocateQuery& query, const Pose& camera_T_model,
                               EdgeSupportScore* score) {
  ScoredOutline& last = last_outline_;
  if (!last.valid || !samePose(last.camera_T_model, camera_T_model)) {
    last.answered = query.image_support->support(camera_T_model, &last.score);
    last.camera_T_model = camera_T_model;
    last.valid = true;
  }
  *score = last.score;
  return last.answered;
}

// A hypothesis's lines are matched in its database view's coordinates; the resection then moves the
// camera wherever their corner ends fit. Seed 7's verification implies those lines are seen from
// there too: the block's frame 40 (seed 44) was located 52.8 m off from view 41's lines, of which its
// own pose sees one outline piece (session 11, H8). Single frames only: a sweep's matches are spread
// over frames with their own poses.
bool Localizer::matchedLinesVisible(const LocateQuery& query, const Pose& camera_T_model,
                                    LocateResult* result) {
  const bool asked = config_.min_matched_visible_share > 0 || config_.report_matched_visibility;
  if (!asked || query.kind != ViewKind::kPerspective || query.image_support == nullptr) return true;
  if (!query.image_support->matchedVisibility(camera_T_model, db_.lines, result->inlier_matches,
                                              &result->matched_visibility)) {
    result->matched_visibility = MatchedVisibility();  // unknown: reported as not asked
    return true;
  }
  return config_.min_matched_visible_share <= 0 ||
         result->matched_visibility.share() >= config_.min_matched_visible_share;
}

}  // namespace mapfix
