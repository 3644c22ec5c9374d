#include "rooms_lost.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "eval.hpp"
#include "rooms_funnel.hpp"

namespace mapfix::locate_eval {

namespace {

constexpr double kDeg = 3.14159265358979 / 180.0;

Eigen::Vector3d point(const double (&p)[3]) { return Eigen::Vector3d(p[0], p[1], p[2]); }

// The two-line level pose of tryHypothesis (localizer_verify.cpp): every end a point of the
// model edge's corner; with corners_only the ends cut by the frame, an occluder or low contrast
// left out (solveLevelPose needs three points, so a pair with fewer corner ends gives none).
bool twoLinePose(const LocateQuery& q, const LocateDb& db, const LineCorrespondence& x,
                 const LineCorrespondence& y, bool corners_only, const Eigen::Matrix3d& level_R_model,
                 LevelPose* pose) {
  BearingPoint points[4];
  std::size_t n = 0;
  for (const LineCorrespondence* c : {&x, &y}) {
    const QueryLine& ql = q.lines[c->query];
    const DbLine& ml = db.lines[c->line];
    if (!corners_only || (ql.corner_ends & kTopCorner) != 0) points[n++] = {ql.top_ray, point(ml.top_model)};
    if (!corners_only || (ql.corner_ends & kBottomCorner) != 0)
      points[n++] = {ql.bottom_ray, point(ml.bottom_model)};
  }
  return solveLevelPose(Span<const BearingPoint>(points, n), level_R_model, pose);
}

// Every pair of distinct correspondences' two-line poses against the truth.
LostStats hypotheses(const LocateQuery& q, const LocateDb& db, const std::vector<LineCorrespondence>& pairs,
                     bool corners_only, const LevelPose& truth, const Eigen::Matrix3d& level_R_model) {
  LostStats s;
  const Eigen::Vector3d centre = truth.centreModel(level_R_model);
  for (std::size_t a = 0; a < pairs.size(); ++a) {
    for (std::size_t b = a + 1; b < pairs.size(); ++b) {
      if (pairs[a].query == pairs[b].query || pairs[a].line == pairs[b].line) continue;
      LevelPose pose;
      if (!twoLinePose(q, db, pairs[a], pairs[b], corners_only, level_R_model, &pose)) continue;
      const double off_m = (pose.centreModel(level_R_model) - centre).norm();
      const double off_deg = std::abs(std::remainder(pose.yaw_rad - truth.yaw_rad, kTwoPi)) / kDeg;
      ++s.pairs;
      s.close += off_m < 0.5 && off_deg < 5.0 ? 1 : 0;
      s.best_m = std::min(s.best_m, off_m);
    }
  }
  return s;
}

void accumulate(const LostStats& s, LostStats* sum) {
  sum->pairs += s.pairs;
  sum->close += s.close;
  sum->best_m = std::min(sum->best_m, s.best_m);
}

Eigen::Vector3d viewCentre(const DbView& v) {
  const double* m = v.camera_T_model;
  Eigen::Matrix3d R;
  R << m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10];
  return -(R.transpose() * Eigen::Vector3d(m[3], m[7], m[11]));
}

int cornerEnds(const QueryLine& l) {
  return ((l.corner_ends & kTopCorner) != 0 ? 1 : 0) + ((l.corner_ends & kBottomCorner) != 0 ? 1 : 0);
}

}  // namespace

void LostDiagnosis::add(int sweep, const LocateQuery& q, const LocateDb& db, const LocalizerConfig& config,
                        const LocateResult& result, const std::vector<int>& view_room, int room,
                        const LevelPose& truth, const Eigen::Matrix3d& level_R_model) {
  const std::size_t n = db.lines.size();
  const std::vector<char> is_true = truePairs(q, db, view_room, room, truth, level_R_model);
  std::vector<HashLine> h;
  for (const QueryLine& l : q.lines) h.push_back(hashLine(l));
  const EnhancedScorer score(db, config, h);
  const double least =
      config.similarity == SeriesSimilarity::kCoverage ? config.min_coverage : config.min_ncc;
  std::vector<int> per_view(db.views.size(), 0);
  for (const LineCorrespondence& c : result.candidates) ++per_view[db.viewOfLine(c.line)];
  const bool chosen_ok = result.hypotheses > 0 && result.inliers > 0 && view_room[result.view] == room;
  int line_corners[3] = {0, 0, 0};  // query lines with 0, 1, 2 corner ends
  for (const QueryLine& l : q.lines) ++line_corners[cornerEnds(l)];
  std::printf(
      "lost sweep %d room %d: chosen view %u (room %d, %u/%u)%s; query lines with 0/1/2 corner ends "
      "%d/%d/%d\n",
      sweep, room + 1, result.view, view_room[result.view] + 1, result.inliers, result.expected,
      chosen_ok ? " right" : " WRONG", line_corners[0], line_corners[1], line_corners[2]);
  ++sweeps;
  bool close_all = false, close_corners = false;
  for (std::uint32_t v = 0; v < db.views.size(); ++v) {
    if (view_room[v] != room) continue;
    const DbView& view = db.views[v];
    std::vector<LineCorrespondence> true_pairs, true_candidates;
    int hashed = 0, passing = 0, false_candidates = 0, model_seen = 0;
    for (std::uint32_t l = view.first_line; l < view.first_line + view.line_count; ++l) {
      bool seen = false;
      for (std::size_t r = 0; r < q.lines.size(); ++r) {
        if (!is_true[r * n + l]) continue;
        seen = true;
        true_pairs.push_back({std::uint32_t(r), l, 0.0f});
        const bool series = h[r].length() >= db.hash.min_series_length &&
                            hashLine(db.lines[l]).length() >= db.hash.min_series_length;
        hashed += series ? 1 : 0;
        passing += series && score(l, r) >= least ? 1 : 0;
      }
      model_seen += seen ? 1 : 0;
    }
    if (true_pairs.empty()) continue;
    for (const LineCorrespondence& c : result.candidates) {
      if (db.viewOfLine(c.line) != v) continue;
      if (is_true[c.query * n + c.line]) {
        true_candidates.push_back(c);
      } else {
        ++false_candidates;
      }
    }
    const int rank =
        1 + int(std::count_if(per_view.begin(), per_view.end(), [&](int k) { return k > per_view[v]; }));
    int corner_ends[3] = {0, 0, 0};  // true candidates' query lines with 0, 1, 2 corner ends
    for (const LineCorrespondence& c : true_candidates) ++corner_ends[cornerEnds(q.lines[c.query])];
    const LostStats ca = hypotheses(q, db, true_candidates, false, truth, level_R_model);
    const LostStats cc = hypotheses(q, db, true_candidates, true, truth, level_R_model);
    const LostStats oa = hypotheses(q, db, true_pairs, false, truth, level_R_model);
    const LostStats oc = hypotheses(q, db, true_pairs, true, truth, level_R_model);
    std::printf(
        "  view %u (%.2f m from the truth): %u lines, %d with a true query line; true pairs %zu, hashed %d, "
        ">= "
        "least %d, candidates %zu true (corner ends 0/1/2: %d/%d/%d) + %d false = %d (rank %d by count); "
        "two-line poses within 0.5 m / 5 deg, true candidates: all ends %d/%d (best %.2f m), corner ends "
        "%d/%d; "
        "every true pair: all ends %d/%d, corner ends %d/%d\n",
        v, (viewCentre(view) - truth.centreModel(level_R_model)).norm(), view.line_count, model_seen,
        true_pairs.size(), hashed, passing, true_candidates.size(), corner_ends[0], corner_ends[1],
        corner_ends[2], false_candidates, per_view[v], rank, ca.close, ca.pairs,
        ca.pairs > 0 ? ca.best_m : 0.0, cc.close, cc.pairs, oa.close, oa.pairs, oc.close, oc.pairs);
    if (true_candidates.size() >= 2) {
      accumulate(ca, &candidates_all_ends);
      accumulate(cc, &candidates_corner_ends);
    }
    accumulate(oa, &oracle_all_ends);
    accumulate(oc, &oracle_corner_ends);
    close_all = close_all || ca.close > 0;
    close_corners = close_corners || cc.close > 0;
  }
  sweeps_with_close_candidate_pose += close_all ? 1 : 0;
  sweeps_with_close_candidate_pose_corners += close_corners ? 1 : 0;
}

void LostDiagnosis::print() const {
  std::printf(
      "lost: %d enhanced sweeps; true-room two-line poses within 0.5 m / 5 deg of the truth: from the views' "
      "true "
      "candidates, all ends %d/%d, corner ends only %d/%d (sweeps with one: %d, %d); from every true pair, "
      "all "
      "ends %d/%d, corner ends only %d/%d\n",
      sweeps, candidates_all_ends.close, candidates_all_ends.pairs, candidates_corner_ends.close,
      candidates_corner_ends.pairs, sweeps_with_close_candidate_pose,
      sweeps_with_close_candidate_pose_corners, oracle_all_ends.close, oracle_all_ends.pairs,
      oracle_corner_ends.close, oracle_corner_ends.pairs);
}

}  // namespace mapfix::locate_eval
