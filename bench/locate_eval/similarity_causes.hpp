#pragma once
// Why hashed true pairs fail the enhanced similarity test (`rooms --funnel 1`, coverage): for each
// query line whose true pairs all score below the least, its best-scoring true pair is taken apart
// against the truth, in the nearest grid view that has one (both lines long enough) (docs/LOCALIZATION.md section 7, "Rooms", session 10).
#include <functional>
#include <vector>

#include "mapfix/locate/localizer.hpp"

namespace mapfix::locate_eval {

struct SimilarityCauses {
  // The model series' lines of the failing pairs, by what the query's series has for each.
  enum Model { kSameBin, kOffset1, kOffset2, kShortInQuery, kOtherClass, kMissing, kModelKinds };
  // The query series' lines of the failing pairs that cover no model series line, by what they are.
  enum Query { kCovering, kModelShort, kOtherView, kClutter, kQueryKinds };
  int model[kModelKinds] = {}, query[kQueryKinds] = {};
  int offsets[6] = {};    // the covered model lines by bin offset 0, 1, ..., 5+
  int across_seam = 0;    // of the 5+: 1-2 bins apart across the basis (bin 0 and the last bin)
  int distance[4] = {};   // the failing lines by their nearest grid view: < 0.25, 0.5, 0.75, more m
  int by_reach[3][3] = {};  // covered model lines: bins from the basis (0-3, 4-7, 8-12) x offset (0, 1, 2+)
  int passing_distance[4] = {};  // the same for the hashed lines that pass
  int lines = 0;          // failing query lines analysed
  int dominant[kModelKinds] = {};  // per failing line, the most frequent cause among its uncovered model lines
  // The failing lines' pairs in the nearest view would pass (>= the least) if: offsets of 1-2 bins got full credit; the score were over the model
  // lines the query has at all (missing, other-class and short ones left out); no chance correction.
  int pass_offsets = 0, pass_seen = 0, pass_no_chance = 0;
  double sum_score = 0, sum_chance = 0;

  using Score = std::function<double(std::uint32_t line, std::size_t r)>;
  // is_true as MatchFunnel's (query line r x database line); failing[r]: hashed and not voted;
  // passing[r]: hashed and voted (only its nearest view's distance is counted); score: the localizer's similarity of database line `line` with query line r.
  void add(const LocateQuery& q, const LocateDb& db, const LocalizerConfig& config, const std::vector<char>& is_true,
           const std::vector<char>& failing, const std::vector<char>& passing, const Score& score, const LevelPose& truth,
           const Eigen::Matrix3d& level_R_model);
  void print(const char* name) const;
};

}  // namespace mapfix::locate_eval
