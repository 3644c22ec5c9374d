#include "similarity_causes.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "eval.hpp"
#include "mapfix/locate/hashing.hpp"

namespace mapfix::locate_eval {

namespace {

// The enhanced bin of `line` in the series of `basis` (-1 when it is in none): enhancedCounts of the
// two lines alone, so the same arithmetic as the localizer's.
int binOf(const HashConfig& hash, const HashLine& basis, const HashLine& line) {
  const HashLine pair[2] = {basis, line};
  std::uint8_t counts[2 * kMaxEnhancedBins];
  enhancedCounts(hash, Span<const HashLine>(pair, 2), 0, counts);
  for (std::uint32_t i = 0; i < 2 * hash.enhanced_bins; ++i) {
    if (counts[i] > 0) return int(i % hash.enhanced_bins);
  }
  return -1;
}

struct SeriesLine {
  std::uint32_t index;  // database line or query line
  int bin;
};

std::vector<SeriesLine> seriesLines(const HashConfig& hash, const std::vector<HashLine>& lines, std::size_t basis,
                                    std::uint32_t first) {
  std::vector<SeriesLine> out;
  for (std::size_t j = 0; j < lines.size(); ++j) {
    if (j == basis || lines[j].length() < hash.min_series_length) continue;
    const int bin = binOf(hash, lines[basis], lines[j]);
    if (bin >= 0) out.push_back(SeriesLine{first + std::uint32_t(j), bin});
  }
  return out;
}

Eigen::Vector3d viewCentre(const DbView& v) {
  const double* T = v.camera_T_model;
  Eigen::Matrix3d R;
  R << T[0], T[1], T[2], T[4], T[5], T[6], T[8], T[9], T[10];
  return -(R.transpose() * Eigen::Vector3d(T[3], T[7], T[11]));
}

// Of the views with a true pair of query line r (both lines long enough), the nearest's distance.
double nearestTrueView(const LocateDb& db, const std::vector<char>& is_true, std::size_t r, const Eigen::Vector3d& at) {
  double nearest = -1;
  for (std::uint32_t l = 0; l < db.lines.size(); ++l) {
    if (!is_true[r * db.lines.size() + l] || hashLine(db.lines[l]).length() < db.hash.min_series_length) continue;
    const double d = (viewCentre(db.views[db.viewOfLine(l)]) - at).head<2>().norm();
    nearest = nearest < 0 ? d : std::min(nearest, d);
  }
  return nearest;
}

// The true pair of query line r in the nearest grid view that has one (both lines long enough for a
// series): the pair that should pass. score < -1 when there is none.
struct NearestPair {
  std::uint32_t line = 0;
  double score = -2, distance = 1e9;
};
NearestPair nearestTruePair(const LocateDb& db, const std::vector<char>& is_true, std::size_t r,
                            const Eigen::Vector3d& at, const SimilarityCauses::Score& score) {
  NearestPair best;
  for (std::uint32_t l = 0; l < db.lines.size(); ++l) {
    if (!is_true[r * db.lines.size() + l] || hashLine(db.lines[l]).length() < db.hash.min_series_length) continue;
    const double d = (viewCentre(db.views[db.viewOfLine(l)]) - at).head<2>().norm();
    if (d > best.distance + 1e-9 || (d > best.distance - 1e-9 && score(l, r) <= best.score)) continue;
    best = NearestPair{l, score(l, r), d};
  }
  return best;
}

// What the query (basis r, series qs) has for model series line m: the least bin offset of its true
// query lines in the series (*offset, -1 if none; they are marked in *covering), else a true line
// too short for the series, else a line of the other class on it, else nothing.
SimilarityCauses::Model lookUp(const LocateQuery& q, const LocateDb& db, const std::vector<char>& is_true,
                               std::size_t r, const SeriesLine& m, const std::vector<SeriesLine>& qs,
                               const LevelPose& truth, const Eigen::Matrix3d& level_R_model, int* offset,
                               std::vector<char>* covering) {
  const std::size_t n = db.lines.size();
  bool any_same = false, other = false;
  for (std::size_t s = 0; s < q.lines.size(); ++s) {
    if (s == r) continue;
    if (is_true[s * n + m.index]) {
      any_same = true;
      for (const SeriesLine& x : qs) {
        if (x.index != s) continue;
        const int d = std::abs(x.bin - m.bin);
        *offset = *offset < 0 ? d : std::min(*offset, d);
        (*covering)[s] = 1;
      }
    } else {
      QueryLine flipped = q.lines[s];
      flipped.side = flipped.side == VlfSide::kLeft ? VlfSide::kRight : VlfSide::kLeft;
      other = other || trueMatch(flipped, db.lines[m.index], truth, level_R_model);
    }
  }
  using C = SimilarityCauses;
  return *offset == 0 ? C::kSameBin
         : *offset == 1 ? C::kOffset1
         : *offset >= 2 ? C::kOffset2
         : any_same     ? C::kShortInQuery
         : other        ? C::kOtherClass
                        : C::kMissing;
}

// A query series line that covers no model series line: the true match of a line of the view (too
// short for the series), of another view's line only, or clutter.
SimilarityCauses::Query queryKind(const LocateDb& db, const std::vector<char>& is_true, const DbView& view,
                                  std::uint32_t s, bool covering) {
  bool in_view = false, in_room = false;
  for (std::uint32_t l = 0; l < db.lines.size(); ++l) {
    if (!is_true[s * db.lines.size() + l]) continue;
    in_room = true;
    in_view = in_view || (l >= view.first_line && l < view.first_line + view.line_count);
  }
  using C = SimilarityCauses;
  return covering ? C::kCovering : in_view ? C::kModelShort : in_room ? C::kOtherView : C::kClutter;
}

double aboveChance(double coverage, double chance) { return chance < 1.0 ? (coverage - chance) / (1.0 - chance) : 0.0; }

}  // namespace

void SimilarityCauses::add(const LocateQuery& q, const LocateDb& db, const LocalizerConfig& config,
                           const std::vector<char>& is_true, const std::vector<char>& failing,
                           const std::vector<char>& passing, const Score& score,
                           const LevelPose& truth, const Eigen::Matrix3d& level_R_model) {
  const std::size_t nq = q.lines.size();
  const HashConfig& hash = db.hash;
  std::vector<HashLine> h;
  for (const QueryLine& l : q.lines) h.push_back(hashLine(l));
  const bool debug = std::getenv("MAPFIX_SIMILARITY_DEBUG") != nullptr;
  for (std::size_t r = 0; r < nq; ++r) {
    if (!failing[r]) {
      const double d = passing[r] ? nearestTrueView(db, is_true, r, truth.centreModel(level_R_model)) : -1;
      if (d >= 0) ++passing_distance[std::min(3, int(d / 0.25))];
      continue;
    }
    const NearestPair pair = nearestTruePair(db, is_true, r, truth.centreModel(level_R_model), score);
    const std::uint32_t best = pair.line;
    const double best_score = pair.score, nearest = pair.distance;
    if (best_score < -1) continue;
    ++distance[std::min(3, int(nearest / 0.25))];
    const DbView& view = db.views[db.viewOfLine(best)];
    std::vector<HashLine> vh;
    for (std::uint32_t i = 0; i < view.line_count; ++i) vh.push_back(hashLine(db.lines[view.first_line + i]));
    const std::vector<SeriesLine> ms = seriesLines(hash, vh, best - view.first_line, view.first_line);
    const std::vector<SeriesLine> qs = seriesLines(hash, h, r, 0);
    std::vector<char> covering(nq, 0);
    int mine[kModelKinds] = {};
    for (const SeriesLine& m : ms) {
      int offset = -1;
      const Model kind = lookUp(q, db, is_true, r, m, qs, truth, level_R_model, &offset, &covering);
      ++mine[kind];
      if (offset >= 0) ++offsets[std::min(offset, 5)];
      // Across the seam: the parallax carried the line past the basis (bin 0 <-> bin 24).
      if (offset >= 5 && int(hash.enhanced_bins) - offset <= 2) ++across_seam;
      const int from_basis = std::min(m.bin, int(hash.enhanced_bins) - 1 - m.bin);  // in bins, either side
      if (offset >= 0) ++by_reach[std::min(from_basis / 4, 2)][std::min(offset, 2)];
    }
    for (const SeriesLine& x : qs) ++query[queryKind(db, is_true, view, x.index, covering[x.index] != 0)];
    // The coverage and the chance the localizer scored, recomputed from the two series.
    std::uint8_t mc[2 * kMaxEnhancedBins], qc[2 * kMaxEnhancedBins];
    enhancedCounts(hash, Span<const HashLine>(vh), best - view.first_line, mc);
    enhancedCounts(hash, Span<const HashLine>(h), r, qc);
    double chance[2];
    seriesChance(qc, hash.enhanced_bins, config.coverage_neighbour_credit, chance);
    int per_class[2] = {0, 0};
    for (std::uint32_t i = 0; i < 2 * hash.enhanced_bins; ++i) per_class[i / hash.enhanced_bins] += mc[i];
    const int total = per_class[0] + per_class[1];
    const double ch = total > 0 ? (per_class[0] * chance[0] + per_class[1] * chance[1]) / total : 0.0;
    const double raw = seriesCoverage(mc, qc, hash.enhanced_bins, config.coverage_neighbour_credit);
    const double least = config.min_coverage;
    const int found = mine[kSameBin] + mine[kOffset1] + mine[kOffset2];
    const int seen = found;
    const int unseen = mine[kShortInQuery] + mine[kOtherClass] + mine[kMissing];
    pass_offsets += total > 0 && aboveChance(double(found) / total, ch) >= least ? 1 : 0;
    pass_seen += seen > 0 && aboveChance(std::min(1.0, raw * total / double(total - unseen)), ch) >= least ? 1 : 0;
    pass_no_chance += raw >= least ? 1 : 0;
    int top = kOffset1;
    for (int k = kOffset1; k < kModelKinds; ++k) top = mine[k] > mine[top] ? k : top;
    ++dominant[top];
    for (int k = 0; k < kModelKinds; ++k) model[k] += mine[k];
    ++lines;
    sum_score += best_score;
    sum_chance += ch;
    if (debug)
      std::printf("similarity fail q%zu line %u (view %.2f m away): score %.2f coverage %.2f chance %.2f model %zu (same %d off1 %d off2+ %d "
                  "short %d class %d missing %d), query %zu\n",
                  r, best, nearest, best_score, raw, ch, ms.size(), mine[0], mine[1], mine[2], mine[3], mine[4], mine[5],
                  qs.size());
  }
}

void SimilarityCauses::print(const char* name) const {
  if (lines == 0) return;
  std::printf("%s similarity causes: covered model lines by bins from the basis (0-3, 4-7, 8-12) x offset (0, 1, 2+):",
              name);
  for (const auto& row : by_reach) std::printf(" [%d %d %d]", row[0], row[1], row[2]);
  std::printf("\n");
  std::printf(
      "%s similarity causes (%d hashed true query lines below the least, the pair in the nearest view each; mean score %.2f, mean "
      "chance %.2f): model series lines: same bin %d, 1 bin off %d, 2+ bins off %d, short in the query %d, other class "
      "only %d, not in the query %d; query series lines: covering %d, model line short %d, other view's line %d, "
      "clutter %d; dominant cause per line: 1 bin %d, 2+ bins %d, short %d, class %d, missing %d; would pass with "
      "offsets credited %d, over the seen model lines %d, without the chance %d; bin offsets 0-5+: %d %d %d %d %d %d; (across the basis, 1-2 bins: %d); nearest view 0-0.25-0.5-0.75- m: %d %d %d %d (the lines that pass: %d %d %d %d)\n",
      name, lines, sum_score / lines, sum_chance / lines, model[kSameBin], model[kOffset1], model[kOffset2],
      model[kShortInQuery], model[kOtherClass], model[kMissing], query[kCovering], query[kModelShort],
      query[kOtherView], query[kClutter], dominant[kOffset1], dominant[kOffset2], dominant[kShortInQuery],
      dominant[kOtherClass], dominant[kMissing], pass_offsets, pass_seen, pass_no_chance, offsets[0], offsets[1],
      offsets[2], offsets[3], offsets[4], offsets[5], across_seam, distance[0], distance[1], distance[2], distance[3], passing_distance[0], passing_distance[1], passing_distance[2],
      passing_distance[3]);
}

}  // namespace mapfix::locate_eval
