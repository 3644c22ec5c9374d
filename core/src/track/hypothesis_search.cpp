#include "mapfix/track/hypothesis_search.hpp"

#include <algorithm>
#include <cmath>

#include "mapfix/geometry/so3.hpp"
#include "mapfix/resection/types.hpp"
#include "mapfix/track/tracker.hpp"

namespace mapfix {
namespace {

enum SetId { kImageV = 0, kImageH = 1, kModelV = 2, kModelH = 3 };
constexpr int kSpreadBins = 2;

std::size_t histogramBins(const HypothesisConfig& c, const Intrinsics& k) {
  return std::size_t(std::ceil(double(k.width) / c.shift_bin_px)) + 1;
}

// 0 vertical, 1 horizontal, -1 neither, for a segment from a to b in pixels (y down).
int orientationOf(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double max_angle_rad) {
  const Eigen::Vector2d d = b - a;
  const double len = d.norm();
  if (len <= 0.0) return -1;
  const double s = std::sin(max_angle_rad) * len;
  if (std::abs(d.x()) <= s) return 0;
  if (std::abs(d.y()) <= s) return 1;
  return -1;
}

// Keeps the `capacity` longest lines, longest first (insertion into a short sorted list).
void insertLongest(Span<HypothesisSearch::SetLine> set, std::size_t* size, const HypothesisSearch::SetLine& line) {
  std::size_t n = *size;
  if (n == set.size() && set[n - 1].length_px >= line.length_px) return;
  if (n < set.size()) ++n;
  std::size_t i = n - 1;
  while (i > 0 && set[i - 1].length_px < line.length_px) {
    set[i] = set[i - 1];
    --i;
  }
  set[i] = line;
  *size = n;
}

}  // namespace

std::size_t HypothesisSearch::arenaBytes(const HypothesisConfig& c, const Intrinsics& k, std::size_t max_visible,
                                         std::size_t max_matches) {
  const std::size_t slack = 64;
  const std::size_t per_set = std::size_t(std::max(c.max_lines_per_set, 2));
  return 4 * per_set * sizeof(SetLine) + 2 * per_set * per_set * sizeof(Pairing) + 2 * histogramBins(c, k) * sizeof(double) +
         max_visible * (sizeof(Segment2) + sizeof(std::uint8_t)) + max_matches * sizeof(LineMatch) +
         4 * sizeof(L2lResection::Segment) + 10 * slack;
}

Status HypothesisSearch::init(const HypothesisConfig& config, const LineMatchConfig& match, double min_point_sigma_px,
                              const Camera& camera, std::size_t max_visible, std::size_t max_matches, Arena& arena) {
  initialized_ = false;
  if (config.max_lines_per_set < 2 || !(config.shift_bin_px > 0) || max_visible == 0 || max_matches == 0) {
    return Status::kInvalidArgument;
  }
  config_ = config;
  match_ = match;
  match_.max_distance_px = config.score_distance_px;
  min_point_sigma_px_ = min_point_sigma_px;
  camera_ = camera;
  ResectionOptions options = TrackerConfig::defaultResectionOptions();
  options.loss = RobustLoss::kNone;  // four lines: nothing to down-weight
  Status s = l2l_.init(arena, 4, options);
  if (!ok(s)) return s;
  const std::size_t per_set = std::size_t(config.max_lines_per_set);
  for (Span<SetLine>& set : sets_) set = arena.allocate<SetLine>(per_set);
  for (Span<Pairing>& p : pairings_) p = arena.allocate<Pairing>(per_set * per_set);
  const std::size_t bins = histogramBins(config, camera.intrinsics());
  for (Span<double>& h : histogram_) h = arena.allocate<double>(bins);
  projected_.bind(arena.allocate<Segment2>(max_visible));
  matches_.bind(arena.allocate<LineMatch>(max_matches));
  hit_ = arena.allocate<std::uint8_t>(max_visible);
  if (arena.failed()) return Status::kCapacityExceeded;
  rng_ = config.seed;
  initialized_ = true;
  return Status::kOk;
}

// splitmix64: small, fast, and the same sequence on every target.
std::uint64_t HypothesisSearch::nextRandom() {
  std::uint64_t z = (rng_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

bool HypothesisSearch::buildSets(const HypothesisInput& in, double min_length_px, double margin) {
  std::fill(set_size_, set_size_ + 4, std::size_t(0));
  auto add = [&](int base, std::size_t i, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const int o = orientationOf(a, b, config_.line_angle_rad);
    const double len = (b - a).norm();
    if (o < 0 || len < min_length_px) return;
    insertLongest(sets_[base + o], &set_size_[base + o], SetLine{std::uint32_t(i), len, 0.5 * (a + b)});
  };
  // Only image lines near where the model is predicted can be its lines: its bounding box grown
  // by the largest shift searched (clutter elsewhere would otherwise fill the sets).
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (std::size_t i = 0; i < in.model_2d.size(); ++i) {
    add(kModelV, i, in.model_2d[i].a, in.model_2d[i].b);
    if (in.model_2d[i].a == in.model_2d[i].b) continue;
    lo = lo.cwiseMin(in.model_2d[i].a).cwiseMin(in.model_2d[i].b);
    hi = hi.cwiseMax(in.model_2d[i].a).cwiseMax(in.model_2d[i].b);
  }
  lo.array() -= margin;
  hi.array() += margin;
  for (std::size_t i = 0; i < in.image_2d.size(); ++i) {
    const Eigen::Vector2d mid = 0.5 * (in.image_2d[i].a + in.image_2d[i].b);
    if ((mid.array() >= lo.array()).all() && (mid.array() <= hi.array()).all()) {
      add(kImageV, i, in.image_2d[i].a, in.image_2d[i].b);
    }
  }
  return set_size_[0] >= 2 && set_size_[1] >= 2 && set_size_[2] >= 2 && set_size_[3] >= 2;
}

// Seed 6.4: the shift s maximising sum_x h_image(x) h_model(x - s), histograms of the verticals'
// centre columns weighted by length.
double HypothesisSearch::horizontalShift(double max_shift_px) const {
  for (int side = 0; side < 2; ++side) {
    Span<double> h = histogram_[side];
    std::fill(h.begin(), h.end(), 0.0);
    const int set = side == 0 ? kImageV : kModelV;
    // A triangular spread over neighbouring bins: perspective moves lines by a few pixels
    // relative to each other, and spikes one bin apart would not correlate at all.
    for (std::size_t i = 0; i < set_size_[set]; ++i) {
      const int bin = int(std::floor(sets_[set][i].mid.x() / config_.shift_bin_px));
      for (int d = -kSpreadBins; d <= kSpreadBins; ++d) {
        if (bin + d < 0 || bin + d >= int(h.size())) continue;
        h[std::size_t(bin + d)] += sets_[set][i].length_px * (1.0 - std::abs(d) / (kSpreadBins + 1.0));
      }
    }
  }
  const int n = int(histogram_[0].size());
  const int max_shift = int(max_shift_px / config_.shift_bin_px);
  double best = 0.0;
  int best_shift = 0;
  for (int s = -max_shift; s <= max_shift; ++s) {
    double c = 0.0;
    for (int x = std::max(0, s); x < std::min(n, n + s); ++x) c += histogram_[0][std::size_t(x)] * histogram_[1][std::size_t(x - s)];
    // Ties (and an empty correlation) keep the smallest shift: no evidence, no turn.
    if (c > best || (c == best && std::abs(s) < std::abs(best_shift))) {
      best = c;
      best_shift = s;
    }
  }
  return best_shift * config_.shift_bin_px;
}

// Every image-model pair of one kind whose positions agree: verticals' columns after the shift
// (within the pairing tolerance), horizontals' rows within the largest shift.
void HypothesisSearch::buildPairings(double shift_px, double max_shift_px) {
  const double width = camera_.intrinsics().width;
  const double vertical_tolerance =
      std::max(2.0 * config_.shift_bin_px, std::min(config_.pair_tolerance_frac * width, max_shift_px));
  for (int kind = 0; kind < 2; ++kind) {
    const Span<const SetLine> image = sets_[kImageV + kind], model = sets_[kModelV + kind];
    pairing_count_[kind] = 0;
    for (std::size_t i = 0; i < set_size_[kImageV + kind]; ++i) {
      for (std::size_t m = 0; m < set_size_[kModelV + kind]; ++m) {
        const double d = kind == 0 ? image[i].mid.x() - model[m].mid.x() - shift_px : image[i].mid.y() - model[m].mid.y();
        const double tolerance = kind == 0 ? vertical_tolerance : max_shift_px;
        if (std::abs(d) <= tolerance) pairings_[kind][pairing_count_[kind]++] = Pairing{std::uint16_t(i), std::uint16_t(m)};
      }
    }
  }
}

// Two pairings of a kind whose image lines and model lines are both `separation_px` apart across
// the kind's direction and in the same order (seed: sorted top to bottom / left to right, paired
// in that order). picks: image first, image second, model first, model second (set indices).
bool HypothesisSearch::drawKind(int kind, double separation_px, std::uint32_t* picks) {
  const std::size_t n = pairing_count_[kind];
  if (n < 2) return false;
  const std::uint64_t r = nextRandom();
  const Pairing p = pairings_[kind][r % n], q = pairings_[kind][(r >> 32) % n];
  const Span<const SetLine> image = sets_[kImageV + kind], model = sets_[kModelV + kind];
  const auto across = [kind](const SetLine& l) { return kind == 0 ? l.mid.x() : l.mid.y(); };
  const double di = across(image[q.image]) - across(image[p.image]);
  const double dm = across(model[q.model]) - across(model[p.model]);
  if (std::abs(di) < separation_px || std::abs(dm) < separation_px || (di > 0) != (dm > 0)) return false;
  const bool p_first = di > 0;
  picks[0] = p_first ? p.image : q.image;
  picks[1] = p_first ? q.image : p.image;
  picks[2] = p_first ? p.model : q.model;
  picks[3] = p_first ? q.model : p.model;
  return true;
}

// picks: image H top, bottom, image V left, right, then the model's in the same order (set indices).
bool HypothesisSearch::draw(double separation_px, std::uint32_t picks[8]) {
  std::uint32_t h[4], v[4];
  if (!drawKind(1, separation_px, h) || !drawKind(0, separation_px, v)) return false;
  const std::uint32_t order[8] = {h[0], h[1], v[0], v[1], h[2], h[3], v[2], v[3]};
  std::copy(order, order + 8, picks);
  return true;
}

bool HypothesisSearch::testHypothesis(const HypothesisInput& in, const std::uint32_t picks[8], const Pose& start,
                                      const PoseEkf& ekf, Pose* pose) {
  LineObservation obs[4];
  const int image_set[4] = {kImageH, kImageH, kImageV, kImageV};
  const int model_set[4] = {kModelH, kModelH, kModelV, kModelV};
  for (int k = 0; k < 4; ++k) {
    const LineSegment& seg = in.image[sets_[image_set[k]][picks[k]].index];
    const VisibleSegment& v = in.visible[sets_[model_set[k]][picks[4 + k]].index];
    Result<Line3> line = Line3::fromTwoPoints(v.p_model[0], v.p_model[1], &obs[k].t0, &obs[k].t1);
    Eigen::Vector2d u0, u1;
    if (!line.ok() || !camera_.undistort(seg.p0, &u0) || !camera_.undistort(seg.p1, &u1)) return false;
    obs[k].line_model = *line;
    obs[k].image_line = imageLineThrough(u0, u1);
    obs[k].sigma_px = std::max(min_point_sigma_px_, 2.0 * seg.sigma_px / std::sqrt(double(std::max(seg.support, 1))));
  }
  const ResectionResult r = l2l_.solve(camera_, Span<const LineObservation>(obs, 4), start);
  if (!r.ok() || !r.camera_T_model.isFinite()) return false;
  const double distance = std::max(r.camera_T_model.translation.norm(), 1e-3);
  if (r.std_dev.position_3d_m > config_.max_relative_position_std * distance) return false;
  if (r.std_dev.rotation_camera_rad.maxCoeff() > config_.max_rotation_std_rad) return false;
  if (!ekf.insideGate(r.camera_T_model, resectionToEkfCovariance(r.camera_T_model, r.covariance))) return false;
  *pose = r.camera_T_model;
  return true;
}

// Distinct visible segments that image segments match under `pose` (the hypothesis' consensus).
int HypothesisSearch::score(const HypothesisInput& in, const Pose& pose) {
  projected_.clear();
  for (const VisibleSegment& v : in.visible) {
    Segment2 s;
    if (!camera_.project(pose.apply(v.p_model[0]), &s.a) || !camera_.project(pose.apply(v.p_model[1]), &s.b)) s.b = s.a;
    (void)projected_.push_back(s);
  }
  (void)matchLines(projected_.span(), in.image_2d, match_, matches_);
  std::fill(hit_.begin(), hit_.begin() + in.visible.size(), std::uint8_t(0));
  int lines = 0;
  for (const LineMatch& m : matches_) {
    lines += hit_[m.model] == 0 ? 1 : 0;
    hit_[m.model] = 1;
  }
  return lines;
}

Status HypothesisSearch::search(const HypothesisInput& in, const PoseEkf& ekf, HypothesisResult* out) {
  *out = HypothesisResult();
  out->camera_T_model = in.predicted;
  if (!initialized_ || in.visible.size() != in.model_2d.size() || in.visible.size() > projected_.capacity() ||
      in.image.size() != in.image_2d.size()) {
    return Status::kInvalidArgument;
  }
  const double width = camera_.intrinsics().width;
  double length = config_.min_length_frac * width, separation = config_.min_separation_frac * width;
  const double max_shift = std::min(in.max_shift_px, config_.max_shift_frac * width);
  while (!buildSets(in, length, max_shift) && length > config_.min_length_floor_frac * width) {
    length = std::max(length * config_.relax_factor, config_.min_length_floor_frac * width);
    separation = std::max(separation * config_.relax_factor, config_.min_separation_floor_frac * width);
  }
  if (!buildSets(in, length, max_shift)) return Status::kDegenerate;
  out->shift_px = horizontalShift(max_shift);
  buildPairings(out->shift_px, max_shift);
  // A shift of s pixels is a turn of atan(s / f) about the camera's y axis.
  const double yaw = std::atan(out->shift_px / camera_.intrinsics().fx);
  const Pose start = Pose(expSO3(Eigen::Vector3d(0.0, yaw, 0.0)), Eigen::Vector3d::Zero()) * in.predicted;
  int best_score = -1;
  const int max_draws = 16 * config_.max_hypotheses;
  std::uint32_t picks[8];
  for (int d = 0; d < max_draws && out->tested < config_.max_hypotheses; ++d) {
    if (!draw(separation, picks)) continue;
    ++out->tested;
    Pose pose;
    if (!testHypothesis(in, picks, start, ekf, &pose)) continue;
    ++out->accepted;
    const int lines = score(in, pose);
    if (lines > best_score) {
      best_score = lines;
      out->camera_T_model = pose;
    }
  }
  out->score_lines = std::max(best_score, 0);
  return best_score >= 0 ? Status::kOk : Status::kNotFound;
}

}  // namespace mapfix
