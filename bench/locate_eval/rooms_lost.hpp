#pragma once
// `rooms --lost 1` (issue 7, session 12): where an enhanced sweep's true room is lost. For every
// view of the true room, the stages a true line pair passes (docs/LOCALIZATION.md section 7,
// "Rooms", "Session 12 (lost rooms)"): true pairs, both series long enough (hashed), similarity
// >= the least, candidates (row/column maximum and runner-up test); then the two-line hypotheses
// RANSAC would draw from the view's true candidates (and, as an oracle, from every true pair): how
// far their level pose is from the truth, solved from the four ends as the localizer does and from
// the corner ends only (a cut end is some point of the edge, not its corner).
#include <vector>

#include "mapfix/locate/localizer.hpp"

namespace mapfix::locate_eval {

struct LostStats {
  int pairs = 0, close = 0;  // two-line hypotheses, and those within 0.5 m / 5 deg of the truth
  double best_m = 1e9;       // the closest one's position error
};

struct LostDiagnosis {
  // Sums over the sweeps' true-room views with >= 2 true candidates: hypotheses and close ones,
  // from the true candidates with all four ends / corner ends only, and from every true pair.
  LostStats candidates_all_ends, candidates_corner_ends, oracle_all_ends, oracle_corner_ends;
  int sweeps = 0, sweeps_with_close_candidate_pose = 0, sweeps_with_close_candidate_pose_corners = 0;
  void add(int sweep, const LocateQuery& query, const LocateDb& db, const LocalizerConfig& config,
           const LocateResult& result, const std::vector<int>& view_room, int room, const LevelPose& truth,
           const Eigen::Matrix3d& level_R_model);
  void print() const;
};

}  // namespace mapfix::locate_eval
