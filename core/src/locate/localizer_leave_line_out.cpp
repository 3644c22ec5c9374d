// Leave one line out (LocalizerConfig::single_leave_line_out_max_turn_rad, docs/LOCALIZATION.md
// section 7 "Castle-simu", session 13): a single frame's resection again without each matched
// line's control points. A near-wrong pose on Castle-simu is a right-place hypothesis with one or
// more lines matched to the wrong model edge, whose corners pull the few-point resection some
// degrees off; the other lines alone put the camera elsewhere, so one line decides the pose.
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "mapfix/locate/localizer.hpp"

namespace mapfix {

namespace {

double turnRad(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.rotation.transpose() * b.rotation).angle();
}

}  // namespace

// Sets result->leave_line_out_*; false (and the reason) when leaving one line out turns the pose
// more than the limit or leaves fewer than 4 points. Rebuilds the full n points in observations_.
bool Localizer::agreesWithoutEachLine(const LocateQuery& query, std::uint32_t frame, const Pose& initial,
                                      const Pose& resected, std::size_t n, LocateResult* result) {
  const Span<const LineCorrespondence> matches = result->inlier_matches;
  const Eigen::Vector3d centre = resected.originOfInverse();
  double turn = 0.0, shift = 0.0;
  std::uint32_t lines = 0;
  for (std::size_t m = 0; m < matches.size(); ++m) {
    const std::size_t kept = singleControlPoints(query, frame, best_.pose, matches, m);
    if (kept == n) continue;  // the line has no control point here
    ++lines;
    const ResectionResult r =
        kept >= 4 ? p2p_.solve(query.camera, Span<const PointObservation>(observations_.data(), kept), initial)
                  : ResectionResult();
    if (kept < 4 || !r.ok()) {
      turn = shift = std::numeric_limits<double>::infinity();
      continue;
    }
    turn = std::max(turn, turnRad(r.camera_T_model, resected));
    shift = std::max(shift, (r.camera_T_model.originOfInverse() - centre).norm());
  }
  (void)singleControlPoints(query, frame, best_.pose, matches);
  result->leave_line_out_turn_rad = turn;
  result->leave_line_out_shift_m = shift;
  result->leave_line_out_lines = lines;
  if (turn <= config_.single_leave_line_out_max_turn_rad) return true;
  result->reason = std::isinf(turn) ? "the pose rests on one line's corners" : "leaving one line out turns the pose";
  return false;
}

}  // namespace mapfix
