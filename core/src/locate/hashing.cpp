#include "mapfix/locate/hashing.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace mapfix {

Fixed toFixed(double value) {
  constexpr double kMax = 32767.0;
  if (!(value < kMax)) return Fixed(kMax * kFixedOne);  // also NaN
  if (value <= -kMax) return Fixed(-kMax * kFixedOne);
  return Fixed(std::lround(value * double(kFixedOne)));
}

Eigen::Vector2d viewCoordinates(ViewKind kind, const Eigen::Vector3d& r) {
  if (kind == ViewKind::kPerspective) return Eigen::Vector2d(r.y() / r.x(), r.z() / r.x());
  const double horizontal = std::hypot(r.x(), r.y());
  double az = std::atan2(r.y(), r.x());
  if (az < 0) az += kTwoPi;
  return Eigen::Vector2d(az, r.z() / std::max(horizontal, 1e-12));
}

bool inFront(ViewKind kind, const Eigen::Vector3d& r) {
  return kind == ViewKind::kPanorama ? std::hypot(r.x(), r.y()) > 1e-9 * r.norm() : r.x() > 1e-9 * r.norm();
}

HashLine hashLine(const DbLine& line) {
  HashLine h;
  h.top = Eigen::Vector2d(line.top_view[0], line.top_view[1]);
  h.bottom = Eigen::Vector2d(line.bottom_view[0], line.bottom_view[1]);
  h.side = VlfSide(line.side & 1u);
  return h;
}

HashLine hashLine(const QueryLine& line) {
  HashLine h;
  h.top = line.top_view;
  h.bottom = line.bottom_view;
  h.side = line.side;
  return h;
}

namespace {

// DLT for the four basis points with the source normalized (centroid, unit mean distance) so the
// 8x8 system is well conditioned in radians and in normalized image units alike.
bool homographyFromFour(const Eigen::Vector2d (&src)[4], const Eigen::Vector2d (&dst)[4],
                        Eigen::Matrix3d* H) {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : src) centre += 0.25 * p;
  double spread = 0;
  for (const Eigen::Vector2d& p : src) spread += 0.25 * (p - centre).norm();
  if (!(spread > 1e-12)) return false;
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
  T(0, 0) = T(1, 1) = 1.0 / spread;
  T.block<2, 1>(0, 2) = -centre / spread;
  Eigen::Matrix<double, 8, 8> A = Eigen::Matrix<double, 8, 8>::Zero();
  Eigen::Matrix<double, 8, 1> rhs;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d s = (src[i] - centre) / spread;
    const double X = dst[i].x(), Y = dst[i].y();
    A.row(2 * i) << s.x(), s.y(), 1, 0, 0, 0, -X * s.x(), -X * s.y();
    A.row(2 * i + 1) << 0, 0, 0, s.x(), s.y(), 1, -Y * s.x(), -Y * s.y();
    rhs(2 * i) = X;
    rhs(2 * i + 1) = Y;
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, 8, 8>> lu(A);
  if (lu.rank() < 8) return false;
  const Eigen::Matrix<double, 8, 1> h = lu.solve(rhs);
  Eigen::Matrix3d Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1.0;
  *H = Hn * T;
  return H->allFinite();
}

}  // namespace

bool basisHomography(const HashLine& a, const HashLine& b, Eigen::Matrix3d* H) {
  const Eigen::Vector2d src[4] = {a.top, a.bottom, b.top, b.bottom};
  const Eigen::Vector2d dst[4] = {{-0.5, 0.5}, {-0.5, -0.5}, {0.5, 0.5}, {0.5, -0.5}};
  return homographyFromFour(src, dst, H);
}

bool toCanonical(const Eigen::Matrix3d& H, const Eigen::Vector2d& p, Fixed* x, Fixed* y) {
  const Eigen::Vector3d q = H * Eigen::Vector3d(p.x(), p.y(), 1.0);
  if (!(std::abs(q.z()) > 1e-12)) return false;
  *x = toFixed(q.x() / q.z());
  *y = toFixed(q.y() / q.z());
  return true;
}

bool isBasisPair(const HashConfig& config, const HashLine& a, const HashLine& b) {
  return a.length() >= config.min_basis_length && b.length() >= config.min_basis_length &&
         b.mid().x() - a.mid().x() >= config.min_basis_separation;
}

double basisScore(const HashLine& a, const HashLine& b) {
  return std::min(a.length(), b.length()) * std::abs(b.mid().x() - a.mid().x());
}

std::size_t spreadBasesOverLines(Span<QueryBasis> ranked, std::size_t limit, std::uint32_t max_per_line,
                                 Span<std::uint8_t> uses) {
  for (std::uint8_t& u : uses) u = 0;
  const auto cap = std::uint8_t(std::min<std::uint32_t>(max_per_line, 255));
  std::size_t kept = 0;
  for (std::size_t i = 0; i < ranked.size() && kept < limit; ++i) {
    const QueryBasis q = ranked[i];
    if (q.a >= uses.size() || q.b >= uses.size() || uses[q.a] >= cap || uses[q.b] >= cap) continue;
    ++uses[q.a];
    ++uses[q.b];
    ranked[kept++] = q;
  }
  return kept;
}

std::int32_t conventionalBinsPerAxis(const HashConfig& config) {
  return std::int32_t(std::lround(2.0 * config.conventional_range / config.conventional_bin));
}

std::uint32_t conventionalKeyCount(const HashConfig& config) {
  const auto n = std::uint32_t(conventionalBinsPerAxis(config));
  return 8u * n * n;
}

std::int32_t conventionalBin(const HashConfig& config, Fixed c) {
  const std::int64_t lo = -std::int64_t(toFixed(config.conventional_range));
  const std::int64_t bin = std::max<std::int64_t>(1, toFixed(config.conventional_bin));
  const std::int64_t offset = std::int64_t(c) - lo;
  if (offset < 0) return -1;
  const std::int64_t index = offset / bin;
  return index < conventionalBinsPerAxis(config) ? std::int32_t(index) : -1;
}

std::int32_t conventionalKey(const HashConfig& config, VlfSide a, VlfSide b, VlfSide point, Fixed x,
                             Fixed y) {
  const std::int32_t bx = conventionalBin(config, x), by = conventionalBin(config, y);
  if (bx < 0 || by < 0) return -1;
  const std::int32_t n = conventionalBinsPerAxis(config);
  const std::int32_t classes = std::int32_t(a) * 4 + std::int32_t(b) * 2 + std::int32_t(point);
  return (classes * n + by) * n + bx;
}

void enhancedCounts(const HashConfig& config, Span<const HashLine> lines, std::size_t basis,
                    std::uint8_t* out) {
  const std::uint32_t bins = config.enhanced_bins;
  for (std::uint32_t i = 0; i < 2 * bins; ++i) out[i] = 0;
  HashLine duplicate = lines[basis];  // the same line one turn later in the concatenated panorama
  duplicate.top.x() += kTwoPi;
  duplicate.bottom.x() += kTwoPi;
  Eigen::Matrix3d H;
  if (!basisHomography(lines[basis], duplicate, &H)) return;
  const double base_az = lines[basis].mid().x();
  if (lines[basis].length() < config.min_series_length) return;  // an all-zero series never matches
  for (std::size_t j = 0; j < lines.size(); ++j) {
    if (j == basis || lines[j].length() < config.min_series_length) continue;
    Eigen::Vector2d m = lines[j].mid();
    if (m.x() <= base_az) m.x() += kTwoPi;  // between the basis and its duplicate
    Fixed x = 0, y = 0;
    if (!toCanonical(H, m, &x, &y)) continue;
    const std::int64_t from_left = std::int64_t(x) + kFixedOne / 2;  // [0, 1) in Q16.16
    if (from_left < 0 || from_left >= kFixedOne) continue;
    const auto bin = std::uint32_t(std::min<std::int64_t>(bins - 1, from_left * bins / kFixedOne));
    std::uint8_t& count = out[std::uint32_t(lines[j].side) * bins + bin];
    if (count < kMaxSeriesCount) ++count;
  }
}

void enhancedSeries(const HashConfig& config, Span<const HashLine> lines, std::size_t basis,
                    std::uint8_t* out) {
  std::uint8_t
      counts[2 * kMaxEnhancedBins];  // enhanced_bins <= kMaxEnhancedBins, checked where the database is bound
  enhancedCounts(config, lines, basis, counts);
  // Soft binning (1, 2, 1): a line a hair across a bin edge still correlates with its match, so
  // a query some distance from the grid point does not lose every shifted line.
  const std::uint32_t bins = config.enhanced_bins;
  for (std::uint32_t side = 0; side < 2; ++side) {
    const std::uint8_t* c = counts + side * bins;
    for (std::uint32_t i = 0; i < bins; ++i) {
      const int left = i > 0 ? c[i - 1] : 0, right = i + 1 < bins ? c[i + 1] : 0;
      out[side * bins + i] = std::uint8_t(left + 2 * c[i] + right);
    }
  }
}

bool unsmoothSeries(const std::uint8_t* series, std::uint32_t bins, std::uint8_t* counts) {
  // The (1, 2, 1) smoothing is a symmetric tridiagonal system with eigenvalues 2 + 2 cos(k pi / (bins + 1))
  // > 0, so the counts are unique; the Thomas algorithm in doubles recovers the integers exactly
  // (condition ~ bins^2, values <= 4 x 63).
  if (bins == 0 || bins > kMaxEnhancedBins) return false;
  double c_prime[kMaxEnhancedBins], d_prime[kMaxEnhancedBins];
  bool exact = true;
  for (std::uint32_t side = 0; side < 2; ++side) {
    const std::uint8_t* s = series + side * bins;
    for (std::uint32_t i = 0; i < bins; ++i) {
      const double denominator = 2.0 - (i > 0 ? c_prime[i - 1] : 0.0);
      c_prime[i] = 1.0 / denominator;
      d_prime[i] = (double(s[i]) - (i > 0 ? d_prime[i - 1] : 0.0)) / denominator;
    }
    double next = 0.0;
    for (std::uint32_t k = bins; k-- > 0;) {
      next = d_prime[k] - (k + 1 < bins ? c_prime[k] * next : 0.0);
      const double rounded = std::round(next);
      exact = exact && std::abs(next - rounded) < 1e-6 && rounded >= 0 && rounded <= kMaxSeriesCount;
      counts[side * bins + k] = std::uint8_t(std::clamp(rounded, 0.0, double(kMaxSeriesCount)));
      next = rounded;
    }
  }
  return exact;
}

double seriesCoverage(const std::uint8_t* model, const std::uint8_t* query, std::uint32_t bins,
                      double neighbour_credit) {
  // Hot: called for every (view line, query line) pair of one class (rooms: ~30k per sweep), so the
  // first pass is branch-free (it vectorizes) and the neighbour pass runs only when it can give.
  std::uint8_t left[2 * kMaxEnhancedBins], want[2 * kMaxEnhancedBins];
  unsigned same_total = 0, model_total = 0, query_total = 0;
  for (std::uint32_t i = 0; i < 2 * bins; ++i) {
    const std::uint8_t same = std::min(model[i], query[i]);
    want[i] = std::uint8_t(model[i] - same);
    left[i] = std::uint8_t(query[i] - same);
    same_total += same;
    model_total += model[i];
    query_total += query[i];
  }
  if (model_total == 0) return 0.0;
  double found = same_total;
  if (same_total == model_total || same_total == query_total) return found / model_total;
  // Then the model lines still missing take a query line left over in a neighbouring bin of the
  // same class (a query off the grid point shifts lines by up to a bin), each query line once.
  for (std::uint32_t side = 0; side < 2; ++side) {
    std::uint8_t* w = want + side * bins;
    std::uint8_t* l = left + side * bins;
    for (std::uint32_t b = 0; b < bins; ++b) {
      if (w[b] == 0) continue;
      if (b > 0 && l[b - 1] > 0) {
        const std::uint8_t take = std::min(w[b], l[b - 1]);
        w[b] = std::uint8_t(w[b] - take);
        l[b - 1] = std::uint8_t(l[b - 1] - take);
        found += neighbour_credit * take;
      }
      if (b + 1 < bins && w[b] > 0 && l[b + 1] > 0) {
        const std::uint8_t take = std::min(w[b], l[b + 1]);
        w[b] = std::uint8_t(w[b] - take);
        l[b + 1] = std::uint8_t(l[b + 1] - take);
        found += neighbour_credit * take;
      }
    }
  }
  return found / model_total;
}

void seriesChance(const std::uint8_t* query, std::uint32_t bins, double neighbour_credit, double* chance) {
  for (std::uint32_t side = 0; side < 2; ++side) {
    const std::uint8_t* q = query + side * bins;
    double sum = 0;
    for (std::uint32_t b = 0; b < bins; ++b) {
      const bool next = (b > 0 && q[b - 1] > 0) || (b + 1 < bins && q[b + 1] > 0);
      sum += q[b] > 0 ? 1.0 : next ? neighbour_credit : 0.0;
    }
    chance[side] = bins > 0 ? sum / double(bins) : 0.0;
  }
}

double seriesCoverageAboveChance(const std::uint8_t* model, const std::uint8_t* query, std::uint32_t bins,
                                 double neighbour_credit, const double* chance) {
  unsigned lines[2] = {0, 0};
  for (std::uint32_t side = 0; side < 2; ++side) {
    for (std::uint32_t b = 0; b < bins; ++b) lines[side] += model[side * bins + b];
  }
  const double total = double(lines[0]) + double(lines[1]);
  if (!(total > 0)) return 0.0;
  const double by_chance = (lines[0] * chance[0] + lines[1] * chance[1]) / total;
  if (!(by_chance < 1.0)) return 0.0;
  return (seriesCoverage(model, query, bins, neighbour_credit) - by_chance) / (1.0 - by_chance);
}

double normalizedCrossCorrelation(const std::uint8_t* a, const std::uint8_t* b, std::size_t n) {
  double sa = 0, sb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sa += a[i];
    sb += b[i];
  }
  const double ma = sa / double(n), mb = sb / double(n);
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double da = a[i] - ma, db = b[i] - mb;
    ab += da * db;
    aa += da * da;
    bb += db * db;
  }
  return aa > 0 && bb > 0 ? ab / std::sqrt(aa * bb) : 0.0;
}

}  // namespace mapfix
