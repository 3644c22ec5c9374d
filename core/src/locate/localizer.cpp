#include "mapfix/locate/localizer.hpp"

#include <algorithm>
#include <cmath>

#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/locate/dilated_votes.hpp"

namespace mapfix {

namespace {

std::size_t maxEdge(const LocateDb& db) {
  std::uint32_t e = 0;
  for (const DbLine& l : db.lines) e = std::max(e, l.edge);
  return e;
}

struct VoteCandidate {
  std::uint32_t votes = 0, basis = 0;
};

struct ViewRank {
  std::uint32_t count = 0, view = 0, first = 0;
};

// Keeps the best `limit` items of a small fixed vector, best first (insertion).
template <typename T, typename Better>
void keepBest(IVector<T>* list, std::size_t limit, const T& item, Better better) {
  if (list->size() == limit && !better(item, list->back())) return;
  if (list->size() == limit) list->pop_back();
  (void)list->push_back(item);
  for (std::size_t i = list->size() - 1; i > 0 && better((*list)[i], (*list)[i - 1]); --i)
    std::swap((*list)[i], (*list)[i - 1]);
}

// Appends to the first `count` bases of *picks those of `extra` not among them (in extra's order,
// while there is room); returns the new count. The cap's bases then the uncapped ones it left out.
std::size_t appendMissingBases(Span<const QueryBasis> extra, std::size_t count, IVector<QueryBasis>* picks) {
  const auto same = [](const QueryBasis& x, const QueryBasis& y) { return x.a == y.a && x.b == y.b; };
  for (const QueryBasis& e : extra) {
    if (count >= picks->size()) break;
    bool kept = false;
    for (std::size_t k = 0; k < count && !kept; ++k) kept = same((*picks)[k], e);
    if (!kept) (*picks)[count++] = e;
  }
  return count;
}

// Median over views of the distance to the nearest other view (0 with fewer than two views).
double medianViewSpacing(Span<const Eigen::Vector3d> centres, Span<double> scratch) {
  const std::size_t n = std::min(centres.size(), scratch.size());
  if (n < 2) return 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    double nearest = 1e300;
    for (std::size_t j = 0; j < n; ++j) {
      if (j != i) nearest = std::min(nearest, (centres[j] - centres[i]).squaredNorm());
    }
    scratch[i] = std::sqrt(nearest);
  }
  std::nth_element(scratch.begin(), scratch.begin() + n / 2, scratch.begin() + n);
  return scratch[n / 2];
}

// The vote_table_dilated copy of the conventional table (offsets, entries before repeats removed).
std::size_t dilatedTableBytes(const LocalizerConfig& c, const LocateDb& db) {
  if (!c.vote_table_dilated) return 0;
  return (std::size_t(conventionalKeyCount(db.hash)) + 1 + dilatedEntryBound(db, c.vote_radius_bins)) *
             sizeof(std::uint32_t) + 2 * 64;
}

// The rival checks (rival_rms_ratio, edge_check_ratio) resect the best hypothesis: a memo of it.
bool rivalChecked(const LocalizerConfig& c) { return c.rival_rms_ratio > 0 || c.edge_check_ratio > 0; }

}  // namespace

Pose LocateResult::framePose(const LocateQuery& query, std::uint32_t frame,
                             const Eigen::Matrix3d& level_R_model) const {
  if (frame < frame_poses.size()) return frame_poses[frame];
  if (frame == reference_frame) return camera_T_model;
  return level_pose.cameraTModel(level_R_model, query.frames[frame].camera_R_level);
}

double Localizer::covarianceMapSigma() const {
  return config_.covariance_map_sigma_m > 0.0 ? config_.covariance_map_sigma_m : db_.map_sigma_m;
}

// Reject rather than guess (docs/LOCALIZATION.md section 1): the resection may fit its points well
// and still not fix the position, when they are few, far and bunched (a sweep's one frame on a
// street) and the map is off by decimetres: the pose slides along what the map's error allows.
bool Localizer::positionFixed(double position_std_m, LocateResult* result) const {
  result->position_std_m = position_std_m;
  if (config_.max_position_std_m <= 0 || position_std_m <= config_.max_position_std_m) return true;
  result->reason = "the position is not fixed by its control points";
  return false;
}

std::size_t Localizer::arenaBytes(const LocalizerConfig& c, const LocateDb& db) {
  const std::size_t q = c.max_query_lines, m = std::max<std::size_t>(db.maxLinesPerView(), 1),
                    b = db.bases.size();
  const std::size_t bins = 2 * std::size_t(db.hash.enhanced_bins);
  return b * (sizeof(std::uint16_t) + 2 * sizeof(std::uint32_t)) +
         q * (sizeof(HashLine) + bins + 2 * sizeof(float)) + m * q * sizeof(float) +
         c.max_candidates * sizeof(LineCorrespondence) + (db.lines.size() + q) * sizeof(LineCorrespondence) +
         2 * (maxEdge(db) + 1) * sizeof(std::uint32_t) +
         db.views.size() * (sizeof(Eigen::Vector3d) + sizeof(double)) + q * sizeof(std::int32_t) +
         2 * q * (sizeof(BearingPoint) + sizeof(PointObservation)) +
         (c.similarity == SeriesSimilarity::kCoverage ? db.series.size() + 2 * q * sizeof(double) : 0) +
         SweepPose::arenaBytes(c.max_frames) + 2 * q * sizeof(SweepControlPoint) +
         q * sizeof(SweepLineObservation) + 3 * q +
         (c.sweep_vanishing_points ? c.max_query_segments * sizeof(SweepDirectionObservation) + 64 : 0) +
         std::size_t(c.max_frames) * (sizeof(Pose) + sizeof(Matrix6d) + 1) +
         (c.sweep_verify_frame_yaw
              ? q * sizeof(double) + c.max_frames * (sizeof(double) + sizeof(std::uint32_t))
              : 0) +
         (c.guided_matches ? q * sizeof(LineCorrespondence) : 0) + dilatedTableBytes(c, db) +
         (rivalChecked(c) ? 2 * q * sizeof(PointObservation) + 64 : 0) + 29 * 64;
}

Status Localizer::init(const LocalizerConfig& config, const LocateDb& db, Arena* arena) {
  initialized_ = false;
  // A basis's vote counter is 16 bits and a query line gives it at most two votes (one per end):
  // more lines could wrap a counter to 0 and list its basis twice, past the end of touched_.
  if (arena == nullptr || config.max_query_lines == 0 || config.max_query_lines > kMaxQueryLines ||
      config.max_frames == 0)
    return Status::kInvalidArgument;
  // The located pose's climb test and the orbit rival climb with the rival's settings: no step, no
  // climb to measure or to compare by.
  if ((config.located_climb_max_turn_rad > 0 || config.orbit_rival_ratio > 0) &&
      config.outline_climb_step_rad <= 0)
    return Status::kInvalidArgument;
  config_ = config;
  db_ = db;
  level_R_model_ = mapfix::levelRModel(db.up);
  const std::size_t q = config.max_query_lines, m = std::max<std::size_t>(db.maxLinesPerView(), 1);
  votes_ = arena->allocate<std::uint16_t>(db.bases.size());
  stamps_ = arena->allocate<std::uint32_t>(db.bases.size());
  touched_ = arena->allocate<std::uint32_t>(db.bases.size());
  if (!initDilatedTable(arena)) return Status::kCapacityExceeded;
  hash_lines_ = arena->allocate<HashLine>(q);
  basis_line_uses_ = arena->allocate<std::uint8_t>(q);
  query_series_ = arena->allocate<std::uint8_t>(q * 2 * db.hash.enhanced_bins);
  ncc_ = arena->allocate<float>(m * q + 2 * q);
  candidates_ = arena->allocate<LineCorrespondence>(config.max_candidates);
  inliers_ = arena->allocate<LineCorrespondence>(db.lines.size() + q);
  edge_stamps_ = arena->allocate<std::uint32_t>(2 * (maxEdge(db) + 1));
  view_centres_ = arena->allocate<Eigen::Vector3d>(db.views.size());
  for (std::size_t v = 0; v < view_centres_.size(); ++v) {
    const double* p = db.views[v].camera_T_model;
    Eigen::Matrix3d R;
    R << p[0], p[1], p[2], p[4], p[5], p[6], p[8], p[9], p[10];
    view_centres_[v] = -(R.transpose() * Eigen::Vector3d(p[3], p[7], p[11]));
  }
  if (config_.verify_radius_m < 0) {
    const Span<double> spacing = arena->allocate<double>(db.views.size());
    spacing_radius_m_ =
        config_.verify_radius_spacings *
        medianViewSpacing(Span<const Eigen::Vector3d>(view_centres_.data(), view_centres_.size()), spacing);
  }
  query_used_ = arena->allocate<std::int32_t>(q);
  query_near_ = arena->allocate<std::uint8_t>(q);
  bearings_ = arena->allocate<BearingPoint>(2 * q);
  observations_ = arena->allocate<PointObservation>(2 * q);
  sweep_points_ = arena->allocate<SweepControlPoint>(2 * q);
  sweep_lines_ = arena->allocate<SweepLineObservation>(q);
  line_used_ = arena->allocate<std::uint8_t>(q);
  sweep_directions_ = config.sweep_vanishing_points
                          ? arena->allocate<SweepDirectionObservation>(config.max_query_segments)
                          : Span<SweepDirectionObservation>();
  frame_poses_ = arena->allocate<Pose>(config.max_frames);
  frame_covariances_ = arena->allocate<Matrix6d>(config.max_frames);
  frame_posed_ = arena->allocate<std::uint8_t>(config.max_frames);
  if (config.sweep_verify_frame_yaw) {
    query_dx_ = arena->allocate<double>(q);
    frame_yaw_ = arena->allocate<double>(config.max_frames);
    frame_yaw_lines_ = arena->allocate<std::uint32_t>(config.max_frames);
    for (double& yaw : frame_yaw_) yaw = 0.0;
  } else {  // a localizer initialized again without the option must not keep the old arena's buffers
    query_dx_ = Span<double>();
    frame_yaw_ = Span<double>();
    frame_yaw_lines_ = Span<std::uint32_t>();
  }
  // Like the frame-yaw buffers: without the option nothing of an old arena is kept.
  guided_ = config.guided_matches ? arena->allocate<LineCorrespondence>(q) : Span<LineCorrespondence>();
  guided_count_ = 0;
  // The rival checks' memo of the best's resection (resectBest); likewise nothing kept without them.
  best_resection_.bind(rivalChecked(config) ? arena->allocate<PointObservation>(2 * q)
                                            : Span<PointObservation>());
  if (!ok(sweep_.init(config.max_frames, arena))) return Status::kCapacityExceeded;
  if (config.similarity == SeriesSimilarity::kCoverage) {
    model_counts_ = arena->allocate<std::uint8_t>(db.series.size());
    query_chance_ = arena->allocate<double>(2 * q);
    if (arena->failed()) return Status::kCapacityExceeded;
    const std::size_t n = std::max<std::size_t>(db.series_length, 1);
    for (std::size_t k = 0; k + n <= db.series.size(); k += n) {
      // The database stores smoothed series (the seed's NCC wants them); coverage counts lines.
      if (!unsmoothSeries(db.series.data() + k, db.hash.enhanced_bins, model_counts_.data() + k))
        return Status::kInvalidArgument;
    }
  }
  if (arena->failed()) return Status::kCapacityExceeded;
  ResectionOptions options;
  options.loss = RobustLoss::kHuber;
  Status s = p2p_.init(2 * q, options);
  if (!ok(s)) return s;
  initialized_ = true;
  return Status::kOk;
}

void Localizer::addCandidate(std::uint32_t q, std::uint32_t line, float score) {
  for (std::size_t i = 0; i < candidate_count_; ++i) {
    if (candidates_[i].query == q && candidates_[i].line == line) return;
  }
  if (candidate_count_ < candidates_.size())
    candidates_[candidate_count_++] = LineCorrespondence{q, line, score};
}

Status Localizer::locate(const LocateQuery& query, LocateMethod method, LocateResult* result) {
  if (!initialized_ || result == nullptr) return Status::kInvalidArgument;
  if (query.lines.size() > hash_lines_.size() || query.frame_lines.size() > line_used_.size() ||
      query.frames.empty() || query.frames.size() > frame_poses_.size())
    return Status::kCapacityExceeded;
  for (const Span<const QueryLine>& lines : {query.lines, query.frame_lines}) {
    for (const QueryLine& l : lines) {
      if (l.frame >= query.frames.size()) return Status::kInvalidArgument;
    }
  }
  *result = LocateResult();
  candidate_count_ = inlier_count_ = sweep_point_count_ = 0;
  best_ = runner_ = Hypothesis();
  view_best_.clear();
  verified_.clear();
  hypotheses_ = bases_voted_ = 0;
  vote_entries_ = 0;
  out_of_time_ = false;
  start_us_ = config_.clock_us != nullptr ? config_.clock_us() : 0;
  for (std::size_t i = 0; i < query.lines.size(); ++i) hash_lines_[i] = hashLine(query.lines[i]);
  if (method == LocateMethod::kConventional) {
    conventional(query);
  } else if (query.kind == ViewKind::kPanorama) {
    enhanced(query);
  } else {
    result->status = Status::kUnsupported;
    result->reason = "the enhanced method needs a 360-degree sweep";
    return Status::kOk;
  }
  finish(query, result);
  result->bases_voted = bases_voted_;
  result->vote_entries = vote_entries_;
  return Status::kOk;
}

void Localizer::conventional(const LocateQuery& query) {
  FixedVector<QueryBasis, kQueryBasisPool> picks;
  const std::size_t limit = std::min<std::size_t>(config_.max_query_bases, picks.capacity());
  const bool spread = config_.max_bases_per_query_line > 0;
  const std::size_t pool = spread ? picks.capacity() : limit;  // the cap chooses beyond the best `limit`
  const std::size_t n = query.lines.size();
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t j = 0; j < n; ++j) {
      if (i == j || !isBasisPair(db_.hash, hash_lines_[i], hash_lines_[j])) continue;
      keepBest(&picks, pool, QueryBasis{basisScore(hash_lines_[i], hash_lines_[j]), i, j},
               [](const QueryBasis& x, const QueryBasis& y) { return x.score > y.score; });
    }
  }
  FixedVector<QueryBasis, kQueryBasisPool> best;  // cap_adds_best_bases: the uncapped choice
  if (spread && config_.cap_adds_best_bases) {
    const std::size_t added =
        config_.cap_best_bases > 0 ? std::min<std::size_t>(config_.cap_best_bases, limit) : limit;
    for (std::size_t k = 0; k < picks.size() && k < added; ++k) (void)best.push_back(picks[k]);
  }
  std::size_t count =
      spread ? spreadBasesOverLines(picks.span(), limit, config_.max_bases_per_query_line,
                                    Span<std::uint8_t>(basis_line_uses_.data(), n))
             : picks.size();
  count = appendMissingBases(best.span(), count, &picks);
  for (std::size_t k = 0; k < count; ++k) {
    if (overBudget()) return;
    ++bases_voted_;
    voteBasis(query, picks[k].a, picks[k].b);
  }
}

bool Localizer::overBudget() {
  if (out_of_time_) return true;
  if (config_.time_budget_ms <= 0.0 || config_.clock_us == nullptr) return false;
  out_of_time_ = double(config_.clock_us() - start_us_) > 1000.0 * config_.time_budget_ms;
  return out_of_time_;
}

void Localizer::voteBasis(const LocateQuery& query, std::uint32_t qa, std::uint32_t qb) {
  Eigen::Matrix3d H;
  if (!basisHomography(hash_lines_[qa], hash_lines_[qb], &H)) return;
  const VlfSide sa = hash_lines_[qa].side, sb = hash_lines_[qb].side;
  const std::int32_t bins = conventionalBinsPerAxis(db_.hash);
  std::size_t touched = 0;
  for (std::uint32_t k = 0; k < query.lines.size(); ++k) {
    if (k == qa || k == qb) continue;
    for (const Eigen::Vector2d& p : {hash_lines_[k].top, hash_lines_[k].bottom}) {
      Fixed x = 0, y = 0;
      if (!toCanonical(H, p, &x, &y)) continue;
      const std::int32_t bx = conventionalBin(db_.hash, x), by = conventionalBin(db_.hash, y);
      if (bx < 0 || by < 0) continue;
      const std::int32_t key0 = conventionalKey(db_.hash, sa, sb, hash_lines_[k].side, x, y) - by * bins - bx;
      touched = dilated_entries_.empty() ? votePoint(key0, bx, by, touched)
                                         : votePointDilated(key0, bx, by, touched);
    }
  }
  // Seed 7.4.1: a fraction of the votes the database basis can get (its view's other end points);
  // clutter in the query adds points that vote for nothing, so the query side is no measure.
  FixedVector<VoteCandidate, 32> best;
  const std::size_t limit = std::min<std::size_t>(config_.candidates_per_basis, best.capacity());
  for (std::size_t t = 0; t < touched; ++t) {
    const std::uint32_t basis = touched_[t];
    const double expected = 2.0 * (double(db_.views[db_.bases[basis].view].line_count) - 2.0);
    const double threshold = std::max<double>(config_.min_votes, config_.min_vote_fraction * expected);
    if (votes_[basis] >= threshold) {
      keepBest(&best, limit, VoteCandidate{votes_[basis], basis},
               [](const VoteCandidate& x, const VoteCandidate& y) { return x.votes > y.votes; });
    }
    votes_[basis] = 0;
  }
  for (const VoteCandidate& c : best) {
    if (overBudget()) return;
    const DbBasis& b = db_.bases[c.basis];
    const std::uint32_t first = db_.views[b.view].first_line;
    const std::uint32_t q[2] = {qa, qb}, m[2] = {first + b.a, first + b.b};
    addCandidate(qa, m[0], float(c.votes));
    addCandidate(qb, m[1], float(c.votes));
    tryHypothesis(query, b.view, q, m);
  }
}

// One query point's votes: one per basis met in the bins around (bx, by) of the class sub-table at key0.
std::size_t Localizer::votePoint(std::int32_t key0, std::int32_t bx, std::int32_t by, std::size_t touched) {
  if (++stamp_ == 0) {
    for (std::uint32_t& s : stamps_) s = 0;
    stamp_ = 1;
  }
  const auto r = std::int32_t(config_.vote_radius_bins);
  const std::int32_t bins = conventionalBinsPerAxis(db_.hash);
  for (std::int32_t yy = std::max(0, by - r); yy <= std::min(bins - 1, by + r); ++yy) {
    for (std::int32_t xx = std::max(0, bx - r); xx <= std::min(bins - 1, bx + r); ++xx) {
      const auto key = std::size_t(key0 + yy * bins + xx);
      vote_entries_ += db_.key_offsets[key + 1] - db_.key_offsets[key];
      for (std::uint32_t e = db_.key_offsets[key]; e < db_.key_offsets[key + 1]; ++e) {
        const std::uint32_t basis = db_.entries[e];
        if (stamps_[basis] == stamp_) continue;
        stamps_[basis] = stamp_;
        if (votes_[basis]++ == 0) touched_[touched++] = basis;
      }
    }
  }
  return touched;
}

// The same votes from the dilated run of the point's own bin (its bases listed once already);
// vote_entries_ still counts the table's entries the neighbourhood holds, as votePoint does.
std::size_t Localizer::votePointDilated(std::int32_t key0, std::int32_t bx, std::int32_t by,
                                        std::size_t touched) {
  const auto r = std::int32_t(config_.vote_radius_bins);
  const std::int32_t bins = conventionalBinsPerAxis(db_.hash);
  for (std::int32_t yy = std::max(0, by - r); yy <= std::min(bins - 1, by + r); ++yy) {
    const auto row = std::size_t(key0 + yy * bins);
    vote_entries_ += db_.key_offsets[row + std::size_t(std::min(bins - 1, bx + r)) + 1] -
                     db_.key_offsets[row + std::size_t(std::max(0, bx - r))];
  }
  const auto key = std::size_t(key0 + by * bins + bx);
  const std::uint32_t end = dilated_offsets_[key + 1];
  for (std::uint32_t e = dilated_offsets_[key]; e < end; ++e) {
    const std::uint32_t basis = dilated_entries_[e];
    if (votes_[basis]++ == 0) touched_[touched++] = basis;
  }
  return touched;
}

bool Localizer::initDilatedTable(Arena* arena) {
  dilated_offsets_ = dilated_entries_ = Span<std::uint32_t>();  // nothing of an old arena is kept
  if (!config_.vote_table_dilated) return true;
  dilated_offsets_ = arena->allocate<std::uint32_t>(std::size_t(conventionalKeyCount(db_.hash)) + 1);
  dilated_entries_ = arena->allocate<std::uint32_t>(dilatedEntryBound(db_, config_.vote_radius_bins));
  if (arena->failed()) return false;
  const std::size_t used =
      buildDilatedTable(db_, config_.vote_radius_bins, stamps_, dilated_offsets_, dilated_entries_);
  if (used == 0 && !db_.entries.empty()) return false;
  dilated_entries_ = dilated_entries_.subspan(0, used);
  stamp_ = 0;
  return true;
}

void Localizer::enhanced(const LocateQuery& query) {
  const std::size_t bins2 = 2 * std::size_t(db_.hash.enhanced_bins);
  const Span<const HashLine> lines(hash_lines_.data(), query.lines.size());
  const bool counts = config_.similarity == SeriesSimilarity::kCoverage;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::uint8_t* out = query_series_.data() + i * bins2;
    if (counts) {
      enhancedCounts(db_.hash, lines, i, out);
      seriesChance(out, db_.hash.enhanced_bins, config_.coverage_neighbour_credit,
                   query_chance_.data() + 2 * i);
    } else {
      enhancedSeries(db_.hash, lines, i, out);
    }
  }
  FixedVector<ViewRank, 16> ranks;
  const std::size_t limit = std::min<std::size_t>(config_.views_to_verify, ranks.capacity());
  for (std::uint32_t v = 0; v < db_.views.size(); ++v) {
    if (overBudget()) return;
    if (db_.views[v].kind != std::uint32_t(ViewKind::kPanorama)) continue;
    const auto first = std::uint32_t(candidate_count_);
    const std::uint32_t count = matchView(query, v);
    if (count >= 2) {
      keepBest(&ranks, limit, ViewRank{count, v, first},
               [](const ViewRank& x, const ViewRank& y) { return x.count > y.count; });
    }
  }
  for (const ViewRank& r : ranks) {
    if (overBudget()) return;
    ransacView(query, r.view, r.first, r.count);
  }
}

std::uint32_t Localizer::matchView(const LocateQuery& query, std::uint32_t view) {
  const DbView& v = db_.views[view];
  const std::size_t nq = query.lines.size();
  float* col_best = ncc_.data() + std::size_t(v.line_count) * nq;
  float* col_second = col_best + nq;
  for (std::size_t r = 0; r < nq; ++r) col_best[r] = col_second[r] = -1.0f;
  for (std::uint32_t i = 0; i < v.line_count; ++i) {
    const std::uint32_t side = db_.lines[v.first_line + i].side;
    for (std::size_t r = 0; r < nq; ++r) {
      const bool same = std::uint32_t(query.lines[r].side) == side;
      const float c = same ? similarity(view, i, r) : -1.0f;
      ncc_[i * nq + r] = c;
      if (c > col_best[r]) {
        col_second[r] = col_best[r];
        col_best[r] = c;
      } else if (c > col_second[r]) {
        col_second[r] = c;
      }
    }
  }
  std::uint32_t count = 0;
  const bool coverage = config_.similarity == SeriesSimilarity::kCoverage;
  const auto ratio = float(coverage ? config_.coverage_runner_up_ratio : config_.runner_up_ratio);
  const auto least = float(coverage ? config_.min_coverage : config_.min_ncc);
  for (std::uint32_t i = 0; i < v.line_count; ++i) {
    const float* row = ncc_.data() + i * nq;
    std::size_t arg = 0;
    float second = -1.0f;
    for (std::size_t r = 1; r < nq; ++r) {
      if (row[r] > row[arg]) {
        second = row[arg];
        arg = r;
      } else if (row[r] > second) {
        second = row[r];
      }
    }
    const float c = nq > 0 ? row[arg] : -1.0f;
    const bool column_max = nq > 0 && c >= col_best[arg];
    const bool clear = c >= ratio * second && c >= ratio * col_second[arg];
    if (c >= least && column_max && clear && candidate_count_ < candidates_.size()) {
      candidates_[candidate_count_++] = LineCorrespondence{std::uint32_t(arg), v.first_line + i, c};
      ++count;
    }
  }
  return count;
}

float Localizer::similarity(std::uint32_t view, std::uint32_t line_in_view, std::size_t query_line) const {
  const std::size_t bins2 = 2 * std::size_t(db_.hash.enhanced_bins);
  const std::uint8_t* query = query_series_.data() + query_line * bins2;
  if (config_.similarity == SeriesSimilarity::kNcc)
    return float(normalizedCrossCorrelation(db_.lineSeries(view, line_in_view), query, bins2));
  const std::uint8_t* model = model_counts_.data() + (db_.lineSeries(view, line_in_view) - db_.series.data());
  if (config_.coverage_above_chance) {
    return float(seriesCoverageAboveChance(model, query, db_.hash.enhanced_bins,
                                           config_.coverage_neighbour_credit,
                                           query_chance_.data() + 2 * query_line));
  }
  return float(seriesCoverage(model, query, db_.hash.enhanced_bins, config_.coverage_neighbour_credit));
}

void Localizer::ransacView(const LocateQuery& query, std::uint32_t view, std::uint32_t first,
                           std::uint32_t count) {
  const std::uint64_t pairs = std::uint64_t(count) * (count - 1) / 2;
  const bool all = pairs <= config_.ransac_iterations;
  const std::uint64_t rounds = all ? pairs : config_.ransac_iterations;
  std::uint64_t state = 0x9E3779B97F4A7C15ull ^ view;  // deterministic: the same query, the same answer
  std::uint32_t a = 0, b = 1;
  for (std::uint64_t k = 0; k < rounds; ++k) {
    if ((k & 15u) == 0 && overBudget()) return;
    if (!all) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      a = std::uint32_t((state >> 33) % count);
      b = std::uint32_t((state >> 13) % count);
      if (a == b) continue;
    }
    const LineCorrespondence& x = candidates_[first + a];
    const LineCorrespondence& y = candidates_[first + b];
    if (x.query != y.query && x.line != y.line) {
      const std::uint32_t q[2] = {x.query, y.query}, m[2] = {x.line, y.line};
      tryHypothesis(query, view, q, m);
    }
    if (all && ++b == count) {
      ++a;
      b = a + 1;
    }
  }
}

}  // namespace mapfix
