// MAPFIX_LOCATE_TRACE: one line per query with every decision and the pose bit for bit
// (hex floats), so a change meant to keep all decisions (a faster verification) is checked by
// diffing two runs' stderr, not by the summary counts alone.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "eval.hpp"

namespace mapfix::locate_eval {

void traceOutcome(const char* label, int index, const io::LocateOutcome& out) {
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
  }
  for (const ViewEvidence& e : r.verified) std::fprintf(stderr, " %u:%u/%u", e.view, e.inliers, e.expected);
  std::fprintf(stderr, " | yaw %a t %a %a %a | cam %a %a %a rms %a\n", r.level_pose.yaw_rad, r.level_pose.t.x(),
               r.level_pose.t.y(), r.level_pose.t.z(), r.camera_T_model.translation.x(),
               r.camera_T_model.translation.y(), r.camera_T_model.translation.z(), r.rms_px);
}

}  // namespace mapfix::locate_eval
