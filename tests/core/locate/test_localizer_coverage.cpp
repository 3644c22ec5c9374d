// The enhanced method's candidates with the seed's NCC and with the one-sided coverage, on a
// panorama database of one view and a query that sees the same lines turned by an unknown yaw
// among twice as many clutter lines (the rooms evaluation's situation, without the geometry).
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "initialized_localizer.hpp"
#include "mapfix/locate/localizer.hpp"
#include "mapfix_test.hpp"
#include "panorama_db.hpp"

using namespace mapfix;

namespace {

using Panorama = test::PanoramaDb;

QueryLine queryLine(double azimuth, double top, double bottom, VlfSide side) {
  QueryLine q;
  q.top_view = Eigen::Vector2d(azimuth, top);
  q.bottom_view = Eigen::Vector2d(azimuth, bottom);
  q.top_ray = Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), top).normalized();
  q.bottom_ray = Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), bottom).normalized();
  q.side = side;
  return q;
}

// Model lines on a circle of 3 m around the view (z up), 2.5 m high, camera at 1.5 m.
void buildPanorama(const std::vector<QueryLine>& model, Panorama* p) {
  for (std::size_t i = 0; i < model.size(); ++i) {
    DbLine l{};
    const double az = model[i].top_view.x();
    l.top_view[0] = l.bottom_view[0] = az;
    l.top_view[1] = model[i].top_view.y();
    l.bottom_view[1] = model[i].bottom_view.y();
    l.top_model[0] = l.bottom_model[0] = 3.0 * std::cos(az);
    l.top_model[1] = l.bottom_model[1] = 3.0 * std::sin(az);
    l.top_model[2] = 1.5 - 3.0 * l.top_view[1];
    l.bottom_model[2] = 1.5 - 3.0 * l.bottom_view[1];
    l.side = std::uint32_t(model[i].side);
    l.edge = std::uint32_t(i);
    p->lines.push_back(l);
  }
  test::bindPanorama(Eigen::Vector3d::Zero(), p);  // the model lines come sorted by azimuth
}

struct Run {
  std::size_t candidates = 0, true_pairs = 0, allocations = 0;
};

Run candidates(const Panorama& p, const std::vector<QueryLine>& query, const std::vector<int>& truth,
               SeriesSimilarity similarity) {
  LocalizerConfig config;
  config.similarity = similarity;
  test::InitializedLocalizer located(config, p.db);
  Localizer& localizer = located.localizer;
  const QueryFrame frame;
  LocateQuery q;
  q.kind = ViewKind::kPanorama;
  q.lines = Span<const QueryLine>(query.data(), query.size());
  q.frames = Span<const QueryFrame>(&frame, 1);
  LocateResult result;
  Run run;
  {
    mapfix::test::AllocationScope scope;
    const Status status = localizer.locate(q, LocateMethod::kEnhanced, &result);
    run.allocations = scope.count();
    REQUIRE(ok(status));
  }
  run.candidates = result.candidates.size();
  for (const LineCorrespondence& c : result.candidates) {
    if (truth[c.query] == int(c.line)) ++run.true_pairs;
  }
  return run;
}

}  // namespace

TEST_CASE("enhanced candidates: coverage finds the turned panorama's lines among clutter, NCC does not") {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> az(0.0, kTwoPi), top(-0.5, -0.3), bottom(0.2, 0.45);
  std::vector<QueryLine> model;
  for (int i = 0; i < 12; ++i) model.push_back(queryLine(az(rng), top(rng), bottom(rng), VlfSide(i % 2)));
  std::sort(model.begin(), model.end(),
            [](const QueryLine& a, const QueryLine& b) { return a.top_view.x() < b.top_view.x(); });
  Panorama p;
  buildPanorama(model, &p);
  // The query: the same lines turned by an unknown yaw, plus 24 clutter lines, sorted by azimuth.
  const double yaw = 1.3;
  std::vector<QueryLine> query;
  std::vector<int> truth;
  for (std::size_t i = 0; i < model.size(); ++i) {
    query.push_back(queryLine(std::fmod(model[i].top_view.x() + yaw, kTwoPi), model[i].top_view.y(),
                              model[i].bottom_view.y(), model[i].side));
    truth.push_back(int(i));
  }
  for (int i = 0; i < 24; ++i) {
    query.push_back(queryLine(az(rng), top(rng), bottom(rng), VlfSide(i % 2)));
    truth.push_back(-1);
  }
  std::vector<std::size_t> order(query.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return query[a].top_view.x() < query[b].top_view.x(); });
  std::vector<QueryLine> sorted;
  std::vector<int> sorted_truth;
  for (std::size_t i : order) {
    sorted.push_back(query[i]);
    sorted_truth.push_back(truth[i]);
  }
  // Without clutter both methods find every line (each series is its match's, turned).
  std::vector<QueryLine> clean(sorted);
  std::vector<int> clean_truth(sorted_truth);
  for (std::size_t i = clean.size(); i-- > 0;) {
    if (clean_truth[i] < 0) {
      clean.erase(clean.begin() + std::ptrdiff_t(i));
      clean_truth.erase(clean_truth.begin() + std::ptrdiff_t(i));
    }
  }
  const Run ncc_clean = candidates(p, clean, clean_truth, SeriesSimilarity::kNcc);
  const Run coverage_clean = candidates(p, clean, clean_truth, SeriesSimilarity::kCoverage);
  CHECK(ncc_clean.true_pairs == 12);
  CHECK(coverage_clean.true_pairs == 12);
  // With two clutter lines per model line NCC's series no longer correlate; coverage still finds
  // two thirds of the pairs and proposes almost no wrong one.
  const Run ncc = candidates(p, sorted, sorted_truth, SeriesSimilarity::kNcc);
  const Run coverage = candidates(p, sorted, sorted_truth, SeriesSimilarity::kCoverage);
  // Measured with this seed: NCC 0 candidates; coverage 8 of the 12 pairs and no wrong one.
  CHECK(ncc.true_pairs <= 2);
  CHECK(coverage.true_pairs >= 8);
  CHECK(coverage.candidates - coverage.true_pairs <= 1);
  // The queries allocate nothing (the database's counts were decoded at init).
  CHECK(ncc.allocations == 0);
  CHECK(coverage.allocations == 0);
}

namespace {

// A small database for the init tests: four lines around one spot.
void buildFourLinePanorama(Panorama* p) {
  buildPanorama({queryLine(0.1, -0.3, 0.2, VlfSide::kLeft), queryLine(1.2, -0.3, 0.2, VlfSide::kRight),
                 queryLine(2.5, -0.2, 0.3, VlfSide::kLeft), queryLine(4.0, -0.3, 0.2, VlfSide::kRight)},
                p);
}

}  // namespace

TEST_CASE("a localizer sized for more query lines than its 16-bit votes can count is refused") {
  Panorama p;
  buildFourLinePanorama(&p);
  for (const std::uint32_t lines : {Localizer::kMaxQueryLines, Localizer::kMaxQueryLines + 1, 65535u}) {
    LocalizerConfig config;
    config.max_query_lines = lines;
    std::vector<unsigned char> memory(Localizer::arenaBytes(config, p.db));
    Arena arena(memory.data(), memory.size());
    Localizer localizer;
    const bool accepted = ok(localizer.init(config, p.db, &arena));
    CHECK(accepted == (lines <= Localizer::kMaxQueryLines));
  }
}

TEST_CASE(
    "a localizer asked for the located pose's climb test or the orbit rival without the climb's step is "
    "refused") {
  Panorama p;
  buildFourLinePanorama(&p);
  for (const bool orbit : {false, true}) {
    for (const double step : {0.0, 0.0087}) {
      LocalizerConfig config;
      (orbit ? config.orbit_rival_ratio : config.located_climb_max_turn_rad) = orbit ? 0.8 : 0.0175;
      config.outline_climb_step_rad = step;
      std::vector<unsigned char> memory(Localizer::arenaBytes(config, p.db));
      Arena arena(memory.data(), memory.size());
      Localizer localizer;
      CAPTURE(orbit);
      CHECK(ok(localizer.init(config, p.db, &arena)) == (step > 0));
    }
  }
}
