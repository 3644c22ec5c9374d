// MAPFIX_LOCATE_TRACE: one line per query with every decision and the pose bit for bit
// (hex floats), so a change meant to keep all decisions (a faster verification) is checked by
// diffing two runs' stderr, not by the summary counts alone.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "eval.hpp"

namespace mapfix::locate_eval {

namespace {

// The hypothesis's centre distance from the true one (the yaw error would need the query's level frame).
void traceTruth(const char* name, const LevelPose& pose, const Pose& truth, const Eigen::Matrix3d& level_R_model) {
  std::fprintf(stderr, " %s from truth %.2f m |", name,
               (pose.centreModel(level_R_model) - truth.originOfInverse()).norm());
}

}  // namespace

void traceOutcome(const char* label, int index, const io::LocateOutcome& out, const Pose* truth,
                  const Eigen::Matrix3d& level_R_model) {
  static const bool on = std::getenv("MAPFIX_LOCATE_TRACE") != nullptr;
  if (!on) return;
  const LocateResult& r = out.result;
  std::fprintf(stderr, "trace %s %d: %s | view %u inliers %u/%u runner %u (view %u) hyp %u cand %zu matches %zu |",
               label, index, r.reason, r.view, r.inliers, r.expected, r.runner_up, r.runner_up_view,
               r.hypotheses, r.candidates.size(), r.inlier_matches.size());
  if (r.runner_up > 0) {
    // The rival's distance from the best (centres: any level rotation keeps it) and yaw gap.
    const Eigen::Matrix3d any = Eigen::Matrix3d::Identity();
    const double d = (r.runner_up_pose.centreModel(any) - r.level_pose.centreModel(any)).norm();
    const double gap = std::remainder(r.runner_up_pose.yaw_rad - r.level_pose.yaw_rad, 6.283185307179586);
    std::fprintf(stderr, " rival %.2f m %.1f deg |", d, gap * 57.29577951308232);
    if (r.runner_up_rms_px > 0 || r.runner_up_resected > 0)
      std::fprintf(stderr, " rival resected %u lines rms %.2f px%s points %u best resected %u lines rms %.2f px points %u |",
                   r.runner_up_resected, r.runner_up_rms_px, r.runner_up_moved ? " MOVED" : "",
                   r.runner_up_control_points, r.resected_inliers, r.rms_px, r.control_points);
  }
  if (r.edge_support.segments > 0 || r.runner_up_edge_support.segments > 0)
    std::fprintf(stderr, " edge support best %.3f (%u of %u, %u pieces) rival %.3f (%u of %u, %u pieces) |",
                 r.edge_support.share(), r.edge_support.hits, r.edge_support.samples, r.edge_support.segments,
                 r.runner_up_edge_support.share(), r.runner_up_edge_support.hits, r.runner_up_edge_support.samples,
                 r.runner_up_edge_support.segments);
  if (r.pose_edge_support.segments > 0)
    std::fprintf(stderr, " pose edge share %.3f (%u of %u, %u pieces) |", r.pose_edge_support.share(),
                 r.pose_edge_support.hits, r.pose_edge_support.samples, r.pose_edge_support.segments);
  if (r.located_climb_turn_rad >= 0)
    std::fprintf(stderr, " located climb turn %.3f deg |",
                 r.located_climb_turn_rad * 180.0 / 3.14159265358979);
  const MatchedVisibility& mv = r.matched_visibility;
  if (mv.lines > 0)
    std::fprintf(stderr, " matched visible %.3f (%.1f of %.1f m, %u of %u lines) |", mv.share(), mv.visible_m,
                 mv.length_m, mv.seen_lines, mv.lines);
  if (truth != nullptr) {
    traceTruth("best", r.level_pose, *truth, level_R_model);
    if (r.runner_up > 0) traceTruth("rival", r.runner_up_pose, *truth, level_R_model);
  }
  if (r.rms_px > 0)
    std::fprintf(stderr, " resection moved %.3f m %.3f deg kept %u wide %u std %.3f |", r.resection_shift_m,
                 r.resection_turn_rad * 57.29577951308232, r.resection_kept, r.resection_kept_wide, r.position_std_m);
  if (r.leave_line_out_lines > 0)
    std::fprintf(stderr, " leave line out %u lines turn %.3f deg shift %.4f m |", r.leave_line_out_lines,
                 r.leave_line_out_turn_rad * 57.29577951308232, r.leave_line_out_shift_m);
  for (const ViewEvidence& e : r.verified) std::fprintf(stderr, " %u:%u/%u", e.view, e.inliers, e.expected);
  std::fprintf(stderr, " | yaw %a t %a %a %a | cam %a %a %a rms %a\n", r.level_pose.yaw_rad, r.level_pose.t.x(),
               r.level_pose.t.y(), r.level_pose.t.z(), r.camera_T_model.translation.x(),
               r.camera_T_model.translation.y(), r.camera_T_model.translation.z(), r.rms_px);
}

}  // namespace mapfix::locate_eval
