#pragma once
// The rooms eval's match funnel (`rooms --funnel 1`): where the true line matches are lost between
// the query lines and the reported matches (docs/LOCALIZATION.md section 7, "Rooms", session 9).
#include <vector>

#include "mapfix/locate/hashing.hpp"
#include "mapfix/locate/localizer.hpp"
#include "similarity_causes.hpp"

namespace mapfix::locate_eval {

// Per stage, the query lines with a true match (trueMatch) still in play, counted once per query line
// like the truth table's `ok`: available (a true match in some view of the true room), hashed (the
// pair is in the hash table: conventional, a database basis of the room pairs that line with a true
// match of one of the query's picked bases; enhanced, both series are non-empty), voted (enhanced: the
// pair's similarity >= the least; conventional: not instrumented), candidate (in LocateResult::
// candidates), in view (the chosen view, when of the true room, has a true match of it), candidate
// in view, inlier (LocateResult::inlier_matches, the final hypothesis's consistency test); and the
// false pairs among the candidates and the inliers.
// is_true[r * lines + l]: query line r and database line l (of a view of the true room) match.
std::vector<char> truePairs(const LocateQuery& q, const LocateDb& db, const std::vector<int>& view_room,
                            int room, const LevelPose& truth, const Eigen::Matrix3d& level_R_model);

// Enhanced: the localizer's similarity of query line r's series with database line l's (recomputed
// with the same functions and options).
struct EnhancedScorer {
  const LocateDb& db;
  const LocalizerConfig& config;
  std::vector<std::uint8_t> query;  // per query line: counts (coverage) or smoothed series (NCC)
  std::vector<double> chance;
  EnhancedScorer(const LocateDb& d, const LocalizerConfig& c, const std::vector<HashLine>& h);
  double operator()(std::uint32_t line, std::size_t r) const;
};

struct MatchFunnel {
  int available = 0, hashed = 0, voted = -1, candidate = 0, in_view = 0, candidate_in_view = 0, inlier = 0;
  int false_candidates = 0, false_inliers = 0, sweeps = 0, right_view = 0;
  int guided_true = 0, false_guided = 0;  // LocateResult::guided_matches (LocalizerConfig::guided_matches)
  int lost_taken = 0, lost_near = 0, lost_far = 0;  // true in the chosen view, not an inlier: why
  SimilarityCauses causes;                          // enhanced: hashed, not voted: why
  void add(const LocateQuery& query, const LocateDb& db, const LocalizerConfig& config, LocateMethod method,
           const LocateResult& result, const std::vector<int>& view_room, int room, const LevelPose& truth,
           const Eigen::Matrix3d& level_R_model);
  void print(const char* name) const;
};

}  // namespace mapfix::locate_eval
