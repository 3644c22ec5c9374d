// Accuracy on synthetic frames with known edges: anti-aliased polygons, Gaussian optical blur and
// Gaussian noise (sigma 5 grey levels). Issue 4's targets: >= 95 % of the edges longer than 40 px
// found, end-point error median <= 1.5 px, direction error median <= 0.5 deg.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "image_test_support.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;
using mapfix::test::Polygon;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Edge {
  Eigen::Vector2d a, b;
};

// One polygon per cell of a 4 x 3 grid (so none overlap): rectangles, rotated rectangles,
// triangles and quadrilaterals with random size, angle and grey level.
std::vector<Polygon> randomScene(std::uint64_t seed, int w, int h, double background) {
  mapfix::test::Lcg rng(seed);
  std::vector<Polygon> out;
  const double cw = w / 4.0, ch = h / 3.0;
  for (int gy = 0; gy < 3; ++gy)
    for (int gx = 0; gx < 4; ++gx) {
      const Eigen::Vector2d c((gx + 0.5) * cw + (rng.uniform() - 0.5) * 20.0, (gy + 0.5) * ch + (rng.uniform() - 0.5) * 20.0);
      const int kind = int(rng.next() % 3);
      const double grey = background + (rng.next() % 2 ? 1.0 : -1.0) * (50.0 + 60.0 * rng.uniform());
      Polygon p;
      if (kind == 0) {
        p = mapfix::test::rotatedRectangle(c, 30.0 + 25.0 * rng.uniform(), 30.0 + 25.0 * rng.uniform(),
                                           rng.uniform() * kPi, grey);
      } else {
        const int n = kind == 1 ? 3 : 4;
        const double start = rng.uniform() * 2.0 * kPi, r = 50.0 + 12.0 * rng.uniform();
        for (int i = 0; i < n; ++i) {
          const double t = start + 2.0 * kPi * (i + 0.25 * (rng.uniform() - 0.5)) / n;
          p.vertices.push_back(c + r * Eigen::Vector2d(std::cos(t), std::sin(t)));
        }
        p.grey = grey;
      }
      out.push_back(p);
    }
  return out;
}

double angleBetweenDeg(const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  const double c = std::abs(u.normalized().dot(v.normalized()));
  return std::acos(std::min(1.0, c)) * 180.0 / kPi;
}

// The detected segment that best covers edge e: within 2 deg, both ends within 2 px of e's line,
// covering at least 80 % of it; nullptr if none.
const LineSegment* match(const Edge& e, Span<const LineSegment> segments) {
  const Eigen::Vector2d d = e.b - e.a;
  const double len = d.norm();
  const Eigen::Vector2d u = d / len, n(-u.y(), u.x());
  const LineSegment* best = nullptr;
  double best_cover = 0.8 * len;
  for (const LineSegment& s : segments) {
    if (angleBetweenDeg(s.direction, u) > 2.0) continue;
    if (std::abs(n.dot(s.p0 - e.a)) > 2.0 || std::abs(n.dot(s.p1 - e.a)) > 2.0) continue;
    const double t0 = u.dot(s.p0 - e.a), t1 = u.dot(s.p1 - e.a);
    const double cover = std::min(std::max(t0, t1), len) - std::max(std::min(t0, t1), 0.0);
    if (cover >= best_cover) {
      best_cover = cover;
      best = &s;
    }
  }
  return best;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 1e9 : v[v.size() / 2];
}

}  // namespace

TEST_CASE("synthetic frames with blur and sigma-5 noise: recall, end points and directions") {
  const int w = 640, h = 480, frames = 2;
  int edges = 0, found = 0;
  std::vector<double> end_err, dir_err;
  mapfix::test::ExtractorFixture fx(w, h);
  REQUIRE(fx.init_status == Status::kOk);
  for (int f = 0; f < frames; ++f) {
    const double background = 110.0 + 30.0 * f;
    const std::vector<Polygon> scene = randomScene(std::uint64_t(100 + f), w, h, background);
    mapfix::test::RenderOptions o;
    o.background = background;
    o.blur_sigma_px = 1.0;
    o.noise_sigma = 5.0;
    o.seed = std::uint64_t(7 + f);
    const mapfix::test::GreyImage img = mapfix::test::renderPolygons(w, h, scene, o);
    REQUIRE(fx.extractor.extract(img.view()) == Status::kOk);
    for (const Polygon& p : scene)
      for (std::size_t i = 0; i < p.vertices.size(); ++i) {
        const Edge e{p.vertices[i], p.vertices[(i + 1) % p.vertices.size()]};
        if ((e.b - e.a).norm() <= 40.0) continue;
        ++edges;
        const LineSegment* s = match(e, fx.extractor.segments());
        if (s == nullptr) continue;
        ++found;
        dir_err.push_back(angleBetweenDeg(s->direction, e.b - e.a));
        for (const Eigen::Vector2d& v : {e.a, e.b}) end_err.push_back(std::min((s->p0 - v).norm(), (s->p1 - v).norm()));
      }
  }
  const double recall = double(found) / edges;
  std::printf("synthetic accuracy: %d / %d edges > 40 px found (%.1f %%), end-point error median %.2f px, "
              "direction error median %.3f deg\n",
              found, edges, 100.0 * recall, median(end_err), median(dir_err));
  CHECK(edges >= 60);
  CHECK(recall >= 0.95);
  CHECK(median(end_err) <= 1.5);
  CHECK(median(dir_err) <= 0.5);
}
