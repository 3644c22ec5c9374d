#include "rooms_funnel.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cmath>

#include "eval.hpp"
#include "mapfix/locate/hashing.hpp"

namespace mapfix::locate_eval {

namespace {

// Conventional: the query lines of the bases the localizer picks (its rule: isBasisPair, best
// basisScore first, at most max_query_bases) whose database basis of the room has true matches at
// both ends.
void conventionalHashed(const std::vector<HashLine>& h, const LocateDb& db, const LocalizerConfig& config,
                        const std::vector<char>& is_true, std::vector<char>* hashed) {
  struct Pick {
    double score;
    std::uint32_t a, b;
  };
  std::vector<Pick> picks;
  for (std::uint32_t i = 0; i < h.size(); ++i) {
    for (std::uint32_t j = 0; j < h.size(); ++j) {
      if (i != j && isBasisPair(db.hash, h[i], h[j])) picks.push_back(Pick{basisScore(h[i], h[j]), i, j});
    }
  }
  std::stable_sort(picks.begin(), picks.end(), [](const Pick& x, const Pick& y) { return x.score > y.score; });
  picks.resize(std::min<std::size_t>(picks.size(), std::min<std::size_t>(config.max_query_bases, 256)));
  const std::size_t n = db.lines.size();
  for (const DbBasis& b : db.bases) {
    const std::uint32_t first = db.views[b.view].first_line;
    for (const Pick& p : picks) {
      if (is_true[p.a * n + first + b.a] && is_true[p.b * n + first + b.b]) (*hashed)[p.a] = (*hashed)[p.b] = 1;
    }
  }
}

int count(const std::vector<char>& flags) { return int(std::count(flags.begin(), flags.end(), 1)); }

}  // namespace

std::vector<char> truePairs(const LocateQuery& q, const LocateDb& db, const std::vector<int>& view_room,
                            int room, const LevelPose& truth, const Eigen::Matrix3d& level_R_model) {
  const std::size_t n = db.lines.size();
  std::vector<char> is_true(q.lines.size() * n, 0);
  for (std::uint32_t v = 0; v < db.views.size(); ++v) {
    if (view_room[v] != room) continue;
    const DbView& view = db.views[v];
    for (std::uint32_t i = view.first_line; i < view.first_line + view.line_count; ++i) {
      for (std::size_t r = 0; r < q.lines.size(); ++r)
        is_true[r * n + i] = trueMatch(q.lines[r], db.lines[i], truth, level_R_model) ? 1 : 0;
    }
  }
  return is_true;
}

EnhancedScorer::EnhancedScorer(const LocateDb& d, const LocalizerConfig& c, const std::vector<HashLine>& h)
    : db(d), config(c) {
  const std::size_t bins2 = 2 * std::size_t(db.hash.enhanced_bins);
  query.resize(h.size() * bins2);
  chance.resize(2 * h.size());
  for (std::size_t r = 0; r < h.size(); ++r) {
    std::uint8_t* out = query.data() + r * bins2;
    if (config.similarity == SeriesSimilarity::kCoverage) {
      enhancedCounts(db.hash, Span<const HashLine>(h), r, out);
      seriesChance(out, db.hash.enhanced_bins, config.coverage_neighbour_credit, chance.data() + 2 * r);
    } else {
      enhancedSeries(db.hash, Span<const HashLine>(h), r, out);
    }
  }
}

double EnhancedScorer::operator()(std::uint32_t line, std::size_t r) const {
  const std::uint32_t view = db.viewOfLine(line);
  const std::uint8_t* series = db.lineSeries(view, line - db.views[view].first_line);
  const std::uint32_t bins = db.hash.enhanced_bins;
  const std::uint8_t* q = query.data() + r * 2 * bins;
  if (config.similarity == SeriesSimilarity::kNcc) return normalizedCrossCorrelation(series, q, 2 * bins);
  std::uint8_t model[2 * kMaxEnhancedBins];
  (void)unsmoothSeries(series, bins, model);
  if (config.coverage_above_chance)
    return seriesCoverageAboveChance(model, q, bins, config.coverage_neighbour_credit, chance.data() + 2 * r);
  return seriesCoverage(model, q, bins, config.coverage_neighbour_credit);
}

void MatchFunnel::add(const LocateQuery& q, const LocateDb& db, const LocalizerConfig& config, LocateMethod method,
                      const LocateResult& result, const std::vector<int>& view_room, int room,
                      const LevelPose& truth, const Eigen::Matrix3d& level_R_model) {
  const std::size_t nq = q.lines.size(), n = db.lines.size();
  const std::vector<char> is_true = truePairs(q, db, view_room, room, truth, level_R_model);
  std::vector<HashLine> h;
  for (const QueryLine& l : q.lines) h.push_back(hashLine(l));
  std::vector<char> avail(nq, 0), is_hashed(nq, 0), is_voted(nq, 0), cand(nq, 0), in_v(nq, 0), cand_v(nq, 0),
      inl(nq, 0);
  const bool view_ok = result.hypotheses > 0 && result.inliers > 0 && view_room[result.view] == room;
  const DbView& chosen = db.views[result.view];
  const bool enhanced = method == LocateMethod::kEnhanced;
  const EnhancedScorer score(db, config, enhanced ? h : std::vector<HashLine>());
  const double least = config.similarity == SeriesSimilarity::kCoverage ? config.min_coverage : config.min_ncc;
  for (std::size_t r = 0; r < nq; ++r) {
    for (std::uint32_t l = 0; l < n; ++l) {
      if (!is_true[r * n + l]) continue;
      avail[r] = 1;
      const bool in_chosen = view_ok && l >= chosen.first_line && l < chosen.first_line + chosen.line_count;
      in_v[r] = in_v[r] || in_chosen;
      if (!enhanced) continue;
      const bool series = h[r].length() >= db.hash.min_series_length &&
                          hashLine(db.lines[l]).length() >= db.hash.min_series_length;
      is_hashed[r] = is_hashed[r] || series;
      is_voted[r] = is_voted[r] || (series && score(l, r) >= least);
    }
  }
  if (!enhanced) conventionalHashed(h, db, config, is_true, &is_hashed);
  if (enhanced && config.similarity == SeriesSimilarity::kCoverage) {
    std::vector<char> failing(nq, 0), passing(nq, 0);
    for (std::size_t r = 0; r < nq; ++r) failing[r] = is_hashed[r] && !is_voted[r], passing[r] = is_voted[r];
    causes.add(q, db, config, is_true, failing, passing, [&score](std::uint32_t l, std::size_t r) { return score(l, r); },
               truth, level_R_model);
  }
  for (const LineCorrespondence& c : result.candidates) {
    const bool t = is_true[c.query * n + c.line] != 0;
    false_candidates += t ? 0 : 1;
    if (!t) continue;
    cand[c.query] = 1;
    const bool in_chosen = view_ok && db.viewOfLine(c.line) == result.view;
    cand_v[c.query] = cand_v[c.query] || in_chosen;
  }
  std::vector<char> guided(nq, 0);
  for (const LineCorrespondence& c : result.guided_matches) {
    const bool t = is_true[c.query * n + c.line] != 0;
    false_guided += t ? 0 : 1;
    guided[c.query] = guided[c.query] || t;
  }
  guided_true += count(guided);
  std::vector<char> edge_taken(2 * (n + 1), 0);
  for (const LineCorrespondence& c : result.inlier_matches) {
    const bool t = is_true[c.query * n + c.line] != 0;
    false_inliers += t ? 0 : 1;
    inl[c.query] = inl[c.query] || t;
    const DbLine& l = db.lines[c.line];
    if (l.edge < n) edge_taken[2 * l.edge + (l.side & 1u)] = 1;
  }
  for (std::size_t r = 0; r < nq && view_ok; ++r) {
    if (!in_v[r] || inl[r]) continue;
    bool taken = false;
    double best_dx = 9, truth_dx = 9, depth = 0;
    bool guided_r = false;
    for (const LineCorrespondence& c : result.guided_matches) guided_r = guided_r || (c.query == r && is_true[r * n + c.line]);
    for (std::uint32_t l = chosen.first_line; l < chosen.first_line + chosen.line_count; ++l) {
      if (!is_true[r * n + l]) continue;
      const DbLine& ml = db.lines[l];
      taken = taken || (ml.edge < n && edge_taken[2 * ml.edge + (ml.side & 1u)]);
      const Eigen::Vector3d top(ml.top_model[0], ml.top_model[1], ml.top_model[2]),
          bottom(ml.bottom_model[0], ml.bottom_model[1], ml.bottom_model[2]);
      const double az = 0.5 * (viewCoordinates(ViewKind::kPanorama, result.level_pose.toQuery(level_R_model, top)).x() +
                               viewCoordinates(ViewKind::kPanorama, result.level_pose.toQuery(level_R_model, bottom)).x());
      best_dx = std::min(best_dx, std::abs(std::remainder(az - h[r].mid().x(), kTwoPi)));
      const double az_t = 0.5 * (viewCoordinates(ViewKind::kPanorama, truth.toQuery(level_R_model, top)).x() +
                                 viewCoordinates(ViewKind::kPanorama, truth.toQuery(level_R_model, bottom)).x());
      truth_dx = std::min(truth_dx, std::abs(std::remainder(az_t - h[r].mid().x(), kTwoPi)));
      depth = std::hypot(truth.toQuery(level_R_model, top).x(), truth.toQuery(level_R_model, top).y());
    }
    const double tolerance = config.refined_tolerance * config.sweep_tolerance_scale;
    lost_taken += taken ? 1 : 0;
    lost_near += !taken && best_dx < tolerance ? 1 : 0;
    lost_far += !taken && best_dx >= tolerance ? 1 : 0;
    if (std::getenv("MAPFIX_FUNNEL_DEBUG") != nullptr)
      std::printf("funnel lost room %d q%zu guided %d depth %.2f truth dx %.4f taken %d dx %.4f pose off %.3f m %.2f deg, guided pose %.3f m %.2f deg\n", room + 1, r, int(guided_r), depth, truth_dx, int(taken), best_dx,
                  (result.level_pose.centreModel(level_R_model) - truth.centreModel(level_R_model)).norm(),
                  std::abs(std::remainder(result.level_pose.yaw_rad - truth.yaw_rad, kTwoPi)) * 57.3,
                  (result.guided_pose.centreModel(level_R_model) - truth.centreModel(level_R_model)).norm(),
                  std::abs(std::remainder(result.guided_pose.yaw_rad - truth.yaw_rad, kTwoPi)) * 57.3);
  }
  ++sweeps;
  right_view += view_ok ? 1 : 0;
  available += count(avail);
  hashed += count(is_hashed);
  if (enhanced) voted = std::max(voted, 0) + count(is_voted);
  candidate += count(cand);
  in_view += count(in_v);
  candidate_in_view += count(cand_v);
  inlier += count(inl);
}

void MatchFunnel::print(const char* name) const {
  const auto pct = [this](int k) { return available > 0 ? 100.0 * k / available : 0.0; };
  std::printf(
      "%s funnel (query lines with a true match, %d sweeps, right view %d): available %d, hashed %d (%.0f %%), "
      "voted ",
      name, sweeps, right_view, available, hashed, pct(hashed));
  if (voted >= 0) {
    std::printf("%d (%.0f %%)", voted, pct(voted));
  } else {
    std::printf("-");
  }
  std::printf(
      ", candidates %d (%.0f %%), in the chosen view %d (%.0f %%), candidates there %d (%.0f %%), inliers %d "
      "(%.0f %%); false candidates %d, false inliers %d; in the view but no inlier: model line taken by "
      "another query line %d, within the tolerance under the pose %d, outside it %d\n",
      candidate, pct(candidate), in_view, pct(in_view), candidate_in_view, pct(candidate_in_view), inlier,
      pct(inlier), false_candidates, false_inliers, lost_taken, lost_near, lost_far);
  std::printf("%s funnel: guided matches (--guided-matches 1) %d (%.0f %%), false %d\n", name, guided_true,
              pct(guided_true), false_guided);
  causes.print(name);
}

}  // namespace mapfix::locate_eval
