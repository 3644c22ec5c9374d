#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/rotation.hpp"
#include "mapfix/locate/hashing.hpp"
#include "mapfix/locate/level_pose.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

HashLine line(double x, double top, double bottom, VlfSide side = VlfSide::kLeft) {
  HashLine h;
  h.top = Eigen::Vector2d(x, top);
  h.bottom = Eigen::Vector2d(x, bottom);
  h.side = side;
  return h;
}

Eigen::Vector2d apply(const Eigen::Matrix3d& H, const Eigen::Vector2d& p) {
  const Eigen::Vector3d q = H * Eigen::Vector3d(p.x(), p.y(), 1.0);
  return q.head<2>() / q.z();
}

}  // namespace

TEST_CASE("Q16.16 canonical coordinates round and saturate") {
  CHECK(toFixed(0.5) == 32768);
  CHECK(toFixed(-0.25) == -16384);
  CHECK(toFixed(1.0 / 65536.0 * 0.6) == 1);
  CHECK(toFixed(1e9) == 32767 * 65536);
  CHECK(toFixed(-1e9) == -32767 * 65536);
  CHECK(toFixed(std::nan("")) == 32767 * 65536);
  CHECK(fromFixed(toFixed(1.25)) == doctest::Approx(1.25));
}

TEST_CASE(
    "the basis maps onto the canonical square and the canonical coordinates are projective invariants") {
  const HashLine a = line(-0.3, -0.2, 0.25), b = line(0.4, -0.15, 0.3), c = line(0.1, -0.1, 0.2);
  Eigen::Matrix3d H;
  REQUIRE(basisHomography(a, b, &H));
  Fixed x = 0, y = 0;
  REQUIRE(toCanonical(H, a.top, &x, &y));
  CHECK(x == toFixed(-0.5));
  CHECK(y == toFixed(0.5));
  REQUIRE(toCanonical(H, b.bottom, &x, &y));
  CHECK(x == toFixed(0.5));
  CHECK(y == toFixed(-0.5));
  Fixed cx = 0, cy = 0;
  REQUIRE(toCanonical(H, c.top, &cx, &cy));
  // Any other view of the same plane (a homography) gives the same canonical coordinates.
  Eigen::Matrix3d G;
  G << 1.1, 0.2, 0.05, -0.1, 0.9, 0.02, 0.3, -0.2, 1.0;
  HashLine a2 = a, b2 = b;
  a2.top = apply(G, a.top);
  a2.bottom = apply(G, a.bottom);
  b2.top = apply(G, b.top);
  b2.bottom = apply(G, b.bottom);
  Eigen::Matrix3d H2;
  REQUIRE(basisHomography(a2, b2, &H2));
  Fixed cx2 = 0, cy2 = 0;
  REQUIRE(toCanonical(H2, apply(G, c.top), &cx2, &cy2));
  CHECK(std::abs(cx2 - cx) <= 2);
  CHECK(std::abs(cy2 - cy) <= 2);
  // Three collinear basis points have no homography.
  CHECK_FALSE(basisHomography(a, line(-0.3, 0.3, 0.6), &H));
}

TEST_CASE("conventional keys keep Left and Right apart and refuse points outside the table") {
  HashConfig config;
  const Fixed x = toFixed(0.1), y = toFixed(-0.3);
  const std::int32_t ll = conventionalKey(config, VlfSide::kLeft, VlfSide::kLeft, VlfSide::kLeft, x, y);
  const std::int32_t lr = conventionalKey(config, VlfSide::kLeft, VlfSide::kLeft, VlfSide::kRight, x, y);
  const std::int32_t rl = conventionalKey(config, VlfSide::kRight, VlfSide::kLeft, VlfSide::kLeft, x, y);
  CHECK(ll >= 0);
  CHECK(ll != lr);
  CHECK(ll != rl);
  CHECK(std::uint32_t(std::max({ll, lr, rl})) < conventionalKeyCount(config));
  CHECK(conventionalKey(config, VlfSide::kLeft, VlfSide::kLeft, VlfSide::kLeft, toFixed(2.5), y) == -1);
  CHECK(conventionalKey(config, VlfSide::kLeft, VlfSide::kLeft, VlfSide::kLeft, x, toFixed(-2.01)) == -1);
  // Bins are integer divisions: a point a hair inside a bin edge stays in that bin.
  CHECK(conventionalBin(config, toFixed(-2.0)) == 0);
  CHECK(conventionalBin(config, toFixed(-2.0) - 1) == -1);
  CHECK(conventionalBin(config, toFixed(-1.95)) == 1);
}

// Session 9 (docs/LOCALIZATION.md section 7, "Outdoor block"): the best-scored query bases of a
// block frame share one long line; the cap keeps score order and hands the slots to other lines.
TEST_CASE("spreading query bases over lines: each line in at most the cap, score order kept, up to the limit") {
  std::vector<QueryBasis> ranked = {{0.9, 0, 1}, {0.8, 0, 2}, {0.7, 0, 3}, {0.6, 1, 2},
                                    {0.5, 3, 4}, {0.4, 2, 4}, {0.3, 5, 6}, {0.2, 5, 7}};
  std::vector<std::uint8_t> uses(8, 9);  // stale counts from a previous query are cleared
  std::vector<QueryBasis> one = ranked;
  const std::size_t kept = spreadBasesOverLines(Span<QueryBasis>(one), 8, 1, Span<std::uint8_t>(uses));
  REQUIRE(kept == 3);
  const std::uint32_t expected_one[3][2] = {{0, 1}, {3, 4}, {5, 6}};
  for (std::size_t k = 0; k < kept; ++k) {
    CHECK(one[k].a == expected_one[k][0]);
    CHECK(one[k].b == expected_one[k][1]);
  }
  CHECK(uses[0] == 1);
  CHECK(uses[2] == 0);
  CHECK(uses[7] == 0);
  // Cap 2: line 0 in two bases, then (1, 2) ... in score order; the limit stops at 4.
  std::vector<QueryBasis> two = ranked;
  REQUIRE(spreadBasesOverLines(Span<QueryBasis>(two), 4, 2, Span<std::uint8_t>(uses)) == 4);
  const double expected_two[4] = {0.9, 0.8, 0.6, 0.5};
  for (std::size_t k = 0; k < 4; ++k) CHECK(two[k].score == expected_two[k]);
  // A basis naming a line outside the counts is never kept; a cap above 255 counts to 255.
  std::vector<QueryBasis> outside = {{1.0, 0, 9}, {0.5, 0, 1}};
  REQUIRE(spreadBasesOverLines(Span<QueryBasis>(outside), 2, 1000, Span<std::uint8_t>(uses)) == 1);
  CHECK(outside[0].b == 1);
}

TEST_CASE("enhanced series: a panorama turned by any yaw gives the same series, NCC ranks them") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> az(0.0, kTwoPi), h(-0.6, -0.1);
  std::vector<HashLine> lines;
  for (int i = 0; i < 14; ++i) {
    const double a = az(rng);
    lines.push_back(line(a, h(rng), 0.4, i % 3 == 0 ? VlfSide::kRight : VlfSide::kLeft));
  }
  std::vector<HashLine> turned = lines;
  for (HashLine& l : turned) {
    l.top.x() = std::fmod(l.top.x() + 2.0, kTwoPi);
    l.bottom.x() = l.top.x();
  }
  HashConfig config;
  std::vector<std::uint8_t> a(2 * config.enhanced_bins), b(2 * config.enhanced_bins),
      c(2 * config.enhanced_bins);
  enhancedSeries(config, Span<const HashLine>(lines), 4, a.data());
  enhancedSeries(config, Span<const HashLine>(turned), 4, b.data());
  enhancedSeries(config, Span<const HashLine>(lines), 9, c.data());
  int total = 0;
  for (std::uint8_t v : a) total += v;
  // Every other line lies between the basis and its duplicate; (1, 2, 1) smoothing makes each
  // count 4 (3 in an end bin).
  CHECK(total >= 3 * 13);
  CHECK(total <= 4 * 13);
  // Short lines neither fill series nor make them.
  std::vector<HashLine> with_short = lines;
  with_short.push_back(line(1.0, 0.3, 0.4));
  std::vector<std::uint8_t> d(2 * config.enhanced_bins);
  enhancedSeries(config, Span<const HashLine>(with_short), 4, d.data());
  CHECK(d == a);
  enhancedSeries(config, Span<const HashLine>(with_short), with_short.size() - 1, d.data());
  CHECK(std::count(d.begin(), d.end(), 0) == std::ptrdiff_t(d.size()));
  CHECK(a == b);
  CHECK(normalizedCrossCorrelation(a.data(), b.data(), a.size()) == doctest::Approx(1.0));
  CHECK(normalizedCrossCorrelation(a.data(), c.data(), a.size()) < 0.8);
  const std::vector<std::uint8_t> flat(a.size(), 3);
  CHECK(normalizedCrossCorrelation(a.data(), flat.data(), a.size()) == 0.0);
}

TEST_CASE("enhanced counts: the stored smoothed series gives the counts back exactly") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> az(0.0, kTwoPi), h(-0.6, -0.1);
  std::vector<HashLine> lines;
  for (int i = 0; i < 40; ++i)
    lines.push_back(line(az(rng), h(rng), 0.4, i % 2 ? VlfSide::kRight : VlfSide::kLeft));
  HashConfig config;
  const std::size_t n = 2 * config.enhanced_bins;
  std::vector<std::uint8_t> counts(n), series(n), back(n);
  for (std::size_t basis = 0; basis < lines.size(); ++basis) {
    enhancedCounts(config, Span<const HashLine>(lines), basis, counts.data());
    enhancedSeries(config, Span<const HashLine>(lines), basis, series.data());
    REQUIRE(unsmoothSeries(series.data(), config.enhanced_bins, back.data()));
    CHECK(back == counts);
    int total = 0;
    for (std::uint8_t c : counts) total += c;
    CHECK(total == 39);  // every other line once
  }
  // Saturated counts (63 in one bin) still come back.
  std::fill(counts.begin(), counts.end(), 0);
  counts[0] = 63;
  counts[1] = 63;
  counts[n - 1] = 5;
  for (std::uint32_t side = 0; side < 2; ++side) {
    for (std::uint32_t i = 0; i < config.enhanced_bins; ++i) {
      const std::uint8_t* c = counts.data() + side * config.enhanced_bins;
      series[side * config.enhanced_bins + i] =
          std::uint8_t((i > 0 ? c[i - 1] : 0) + 2 * c[i] + (i + 1 < config.enhanced_bins ? c[i + 1] : 0));
    }
  }
  REQUIRE(unsmoothSeries(series.data(), config.enhanced_bins, back.data()));
  CHECK(back == counts);
  // A series that is no smoothing of counts (an odd value alone) is refused.
  std::fill(series.begin(), series.end(), 0);
  series[3] = 1;
  CHECK_FALSE(unsmoothSeries(series.data(), config.enhanced_bins, back.data()));
}

TEST_CASE(
    "coverage: clutter in the query costs nothing, missing model lines cost, a bin off earns the neighbour "
    "credit") {
  constexpr std::uint32_t bins = 25;
  std::vector<std::uint8_t> model(2 * bins, 0), query(2 * bins, 0);
  model[2] = 1;
  model[10] = 2;
  model[bins + 7] = 1;  // a Right line
  model[bins + 24] = 1;
  query = model;
  CHECK(seriesCoverage(model.data(), query.data(), bins, 0.5) == doctest::Approx(1.0));
  // Clutter: three times as many extra query lines. NCC (on the smoothed series) drops, coverage does not.
  std::vector<std::uint8_t> cluttered = query;
  for (std::uint32_t b :
       {0u, 5u, 6u, 14u, 15u, 20u, bins + 1, bins + 12, bins + 13, bins + 18, bins + 19, bins + 21})
    cluttered[b] += 1;
  CHECK(seriesCoverage(model.data(), cluttered.data(), bins, 0.5) == doctest::Approx(1.0));
  const auto smooth = [&](const std::vector<std::uint8_t>& c) {
    std::vector<std::uint8_t> s(c.size());
    for (std::uint32_t side = 0; side < 2; ++side) {
      for (std::uint32_t i = 0; i < bins; ++i) {
        const std::uint8_t* x = c.data() + side * bins;
        s[side * bins + i] = std::uint8_t((i > 0 ? x[i - 1] : 0) + 2 * x[i] + (i + 1 < bins ? x[i + 1] : 0));
      }
    }
    return s;
  };
  CHECK(normalizedCrossCorrelation(smooth(model).data(), smooth(cluttered).data(), 2 * bins) < 0.8);
  // A missing model line costs its share: one of five.
  std::vector<std::uint8_t> missing = cluttered;
  missing[bins + 7] = 0;
  CHECK(seriesCoverage(model.data(), missing.data(), bins, 0.5) == doctest::Approx(0.8));
  // One bin off earns the neighbour credit; a query line serves one model line only, and never
  // across the classes (bin `bins` is the Right class's first, not bin 24's neighbour).
  std::vector<std::uint8_t> shifted(2 * bins, 0);
  shifted[3] = 1;   // model[2]: a bin off
  shifted[11] = 1;  // one of model[10]'s two lines: a bin off; the other finds nothing
  shifted[bins + 7] = 1;
  shifted[bins] = 1;  // not the neighbour of model[bins + 24], nor of the Left bin 24
  CHECK(seriesCoverage(model.data(), shifted.data(), bins, 0.5) == doctest::Approx((0.5 + 0.5 + 1.0) / 5.0));
  CHECK(seriesCoverage(model.data(), shifted.data(), bins, 1.0) == doctest::Approx(3.0 / 5.0));
  // Two bins off is no match; an empty model series covers nothing.
  std::vector<std::uint8_t> far(2 * bins, 0);
  far[4] = 1;
  std::vector<std::uint8_t> one(2 * bins, 0);
  one[2] = 1;
  CHECK(seriesCoverage(one.data(), far.data(), bins, 0.5) == 0.0);
  const std::vector<std::uint8_t> empty(2 * bins, 0);
  CHECK(seriesCoverage(empty.data(), query.data(), bins, 0.5) == 0.0);
}

namespace {

// seriesCoverage by its definition, one model line at a time: a query line of its class in its own
// bin (credit 1), else in the bin before, else the bin after (neighbour credit), each query line once.
double coverageByDefinition(const std::vector<std::uint8_t>& model, std::vector<std::uint8_t> query,
                            std::uint32_t bins, double credit) {
  std::vector<std::uint8_t> want(model.size());
  double found = 0, total = 0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    const std::uint8_t same = std::min(model[i], query[i]);
    want[i] = std::uint8_t(model[i] - same);
    query[i] = std::uint8_t(query[i] - same);
    found += same;
    total += model[i];
  }
  for (std::size_t i = 0; i < model.size(); ++i) {
    const std::size_t side_first = i / bins * bins;
    for (const std::size_t n : {i - 1, i + 1}) {
      if (i == side_first && n == i - 1) continue;
      if (n == side_first + bins) continue;
      for (; want[i] > 0 && query[n] > 0; --want[i], --query[n]) found += credit;
    }
  }
  return total > 0 ? found / total : 0.0;
}

}  // namespace

TEST_CASE("coverage equals its one-line-at-a-time definition on random series, sparse and crowded") {
  std::mt19937 rng(5);
  for (const std::uint32_t bins : {5u, 25u, 40u}) {
    for (const int density : {1, 3, 8}) {
      std::uniform_int_distribution<int> count(-density, density);
      for (int trial = 0; trial < 200; ++trial) {
        std::vector<std::uint8_t> model(2 * bins), query(2 * bins);
        for (std::uint8_t& m : model) m = std::uint8_t(std::max(0, count(rng)));
        for (std::uint8_t& q : query) q = std::uint8_t(std::max(0, count(rng)));
        for (const double credit : {0.5, 0.3, 1.0}) {
          // The definition adds the credit line by line, seriesCoverage once per bin: a last-bit
          // difference for credits that are not binary fractions.
          CHECK(seriesCoverage(model.data(), query.data(), bins, credit) ==
                doctest::Approx(coverageByDefinition(model, query, bins, credit)).epsilon(1e-12));
        }
      }
    }
  }
}

TEST_CASE("coverage above chance: a query crowded with lines earns less for the same coverage") {
  constexpr std::uint32_t bins = 25;
  std::vector<std::uint8_t> model(2 * bins, 0), sparse(2 * bins, 0), crowded(2 * bins, 0);
  model[4] = model[12] = model[bins + 20] = 1;
  sparse = model;  // the three model lines only
  crowded = model;
  for (std::uint32_t b = 0; b < bins; b += 2) crowded[b] += 1;  // a Left line in every other bin
  double chance_sparse[2], chance_crowded[2];
  seriesChance(sparse.data(), bins, 0.5, chance_sparse);
  seriesChance(crowded.data(), bins, 0.5, chance_crowded);
  // Sparse Left: bins 4 and 12 hold a line, 3, 5, 11, 13 are next to one: (2 + 0.5 x 4) / 25.
  CHECK(chance_sparse[0] == doctest::Approx(4.0 / 25.0));
  CHECK(chance_sparse[1] == doctest::Approx((1.0 + 0.5 * 2) / 25.0));
  // Crowded Left: every bin holds a line or is next to one (13 even + 12 odd at 0.5, bin 4 and 12 even).
  CHECK(chance_crowded[0] == doctest::Approx((13.0 + 0.5 * 12) / 25.0));
  // Both cover the model fully; above chance the crowded query earns less, and a query that covers
  // every bin of every class earns nothing.
  CHECK(seriesCoverage(model.data(), crowded.data(), bins, 0.5) == doctest::Approx(1.0));
  const double a = seriesCoverageAboveChance(model.data(), sparse.data(), bins, 0.5, chance_sparse);
  const double b = seriesCoverageAboveChance(model.data(), crowded.data(), bins, 0.5, chance_crowded);
  CHECK(a == doctest::Approx(1.0));
  CHECK(b == doctest::Approx(1.0));  // full coverage is full above any chance below 1
  std::vector<std::uint8_t> half = crowded;
  half[12] = 0;  // one of the three model lines only a bin off now (bins 11 and 13 are empty: none)
  half[bins + 20] = 0;
  seriesChance(half.data(), bins, 0.5, chance_crowded);
  const double raw = seriesCoverage(model.data(), half.data(), bins, 0.5);
  CHECK(raw == doctest::Approx(1.0 / 3.0));
  const double expected_chance = (2.0 * chance_crowded[0] + chance_crowded[1]) / 3.0;
  CHECK(seriesCoverageAboveChance(model.data(), half.data(), bins, 0.5, chance_crowded) ==
        doctest::Approx((raw - expected_chance) / (1.0 - expected_chance)));
  CHECK(seriesCoverageAboveChance(model.data(), half.data(), bins, 0.5, chance_crowded) < raw);
  const std::vector<std::uint8_t> full(2 * bins, 1);
  double chance_full[2];
  seriesChance(full.data(), bins, 0.5, chance_full);
  CHECK(chance_full[0] == 1.0);
  CHECK(seriesCoverageAboveChance(model.data(), full.data(), bins, 0.5, chance_full) == 0.0);
}

TEST_CASE("level pose: two vertical lines give the exact 4-DoF pose of a tilted camera") {
  const Eigen::Matrix3d level_R_model = levelRModel(UpAxis::kPosY);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const RollPitchYaw ahrs{0.2 * u(rng), 0.3 * u(rng), 3.0 * u(rng)};
    const Eigen::Matrix3d camera_R_model = cameraRModel(ahrs, UpAxis::kPosY);
    const Eigen::Vector3d centre(u(rng), 1.5 + 0.3 * u(rng), u(rng));
    const Pose truth(camera_R_model, -(camera_R_model * centre));
    // The AHRS frame: roll and pitch right, yaw off by an unknown offset.
    RollPitchYaw measured = ahrs;
    measured.yaw_rad += 0.9;
    const Eigen::Matrix3d camera_R_level = cameraRLevel(measured);
    BearingPoint points[4];
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector3d base =
          truth.inverse().apply(Eigen::Vector3d((i ? 0.8 : -0.7) + 0.1 * u(rng), 0.2 * u(rng), 3.0 + u(rng)));
      const Eigen::Vector3d ends[2] = {base + Eigen::Vector3d(0, 0.6, 0), base - Eigen::Vector3d(0, 0.5, 0)};
      for (int e = 0; e < 2; ++e) {
        points[2 * i + e].p_model = ends[e];
        points[2 * i + e].ray_level = (camera_R_level.transpose() * truth.apply(ends[e])).normalized();
      }
    }
    LevelPose pose;
    REQUIRE(solveLevelPose(Span<const BearingPoint>(points, 4), level_R_model, &pose));
    const Pose got = pose.cameraTModel(level_R_model, camera_R_level);
    CHECK(positionError(got, truth) < 1e-9);
    CHECK(rotationErrorRad(got, truth) < 1e-9);
    CHECK((pose.centreModel(level_R_model) - centre).norm() < 1e-9);
  }
  BearingPoint few[2];
  LevelPose pose;
  CHECK_FALSE(solveLevelPose(Span<const BearingPoint>(few, 2), level_R_model, &pose));
}
