// The seed's 4-parameter line (eq. 6.3-6.5) and its conversions to and from two points.
#include <Eigen/LU>
#include <cmath>
#include <random>

#include "mapfix/geometry/line3.hpp"
#include "mapfix_test.hpp"

using mapfix::Line3;

namespace {
constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d randomPoint(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}
}  // namespace

TEST_CASE("eq. 6.3 is a rotation that maps the line direction onto +Z") {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> a(0.0, 2.0 * kPi), t(0.0, kPi / 2);
  for (int i = 0; i < 100; ++i) {
    Line3 line;
    line.alpha_rad = a(rng);
    line.theta_rad = t(rng);
    const Eigen::Matrix3d r = mapfix::lineRotation(line.alpha_rad, line.theta_rad);
    CHECK((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-14);
    CHECK(r.determinant() == doctest::Approx(1.0));
    CHECK((r * line.direction() - Eigen::Vector3d::UnitZ()).norm() < 1e-14);
  }
}

TEST_CASE("eq. 6.5 written out equals R^T (Xs, Ys, t), with the + Ys cos(alpha) that eq. 6.10's B lacks") {
  const Line3 line{1.5, -0.7, 0.9, 0.4};
  const double t = 2.3;
  const double ca = std::cos(line.alpha_rad), sa = std::sin(line.alpha_rad);
  const double ct = std::cos(line.theta_rad), st = std::sin(line.theta_rad);
  const Eigen::Vector3d eq65(line.xs * ca * ct - line.ys * sa + t * ca * st,
                             line.xs * sa * ct + line.ys * ca + t * sa * st, -line.xs * st + t * ct);
  CHECK((line.point(t) - eq65).norm() < 1e-14);
  // Eq. 6.10's (A, B, C) is the t = 0 point; B with the seed's "- Ys cos(alpha)" is off the line.
  const Eigen::Vector3d abc_fixed(line.xs * ca * ct - line.ys * sa, line.xs * sa * ct + line.ys * ca, -line.xs * st);
  const Eigen::Vector3d abc_typo(line.xs * ca * ct - line.ys * sa, line.xs * sa * ct - line.ys * ca, -line.xs * st);
  CHECK((line.closestToOrigin() - abc_fixed).norm() < 1e-14);
  CHECK(line.distanceTo(abc_fixed) < 1e-14);
  CHECK(line.distanceTo(abc_typo) > 0.1);
}

TEST_CASE("the t = 0 point is the line's closest point to the origin") {
  const Line3 line{2.0, 3.0, 1.1, 0.7};
  CHECK(std::abs(line.closestToOrigin().dot(line.direction())) < 1e-14);
  CHECK(line.closestToOrigin().norm() == doctest::Approx(std::sqrt(13.0)));
}

TEST_CASE("two points -> line -> two points round trips, and the parameters are unique") {
  std::mt19937 rng(7);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d a = randomPoint(rng, 50.0), b = randomPoint(rng, 50.0);
    double ta = 0, tb = 0;
    const mapfix::Result<Line3> line = Line3::fromTwoPoints(a, b, &ta, &tb);
    REQUIRE(line.ok());
    Eigen::Vector3d a2, b2;
    mapfix::toTwoPoints(*line, ta, tb, &a2, &b2);
    CHECK((a2 - a).norm() < 1e-12);
    CHECK((b2 - b).norm() < 1e-12);
    CHECK(line->theta_rad >= 0.0);
    CHECK(line->theta_rad <= kPi / 2);
    CHECK(line->alpha_rad >= 0.0);
    CHECK(line->alpha_rad < 2.0 * kPi);
    // The same line from the points in the other order has the same four parameters.
    const mapfix::Result<Line3> back = Line3::fromTwoPoints(b, a);
    REQUIRE(back.ok());
    CHECK(back->xs == doctest::Approx(line->xs).epsilon(1e-9));
    CHECK(back->ys == doctest::Approx(line->ys).epsilon(1e-9));
    CHECK(back->alpha_rad == doctest::Approx(line->alpha_rad).epsilon(1e-9));
    CHECK(back->theta_rad == doctest::Approx(line->theta_rad).epsilon(1e-9));
  }
}

TEST_CASE("vertical and horizontal lines have one representation each") {
  const mapfix::Result<Line3> up = Line3::fromTwoPoints({1, 2, 0}, {1, 2, 5});
  const mapfix::Result<Line3> down = Line3::fromTwoPoints({1, 2, 5}, {1, 2, 0});
  REQUIRE(up.ok());
  REQUIRE(down.ok());
  CHECK(up->theta_rad == 0.0);
  CHECK(up->alpha_rad == 0.0);
  CHECK(down->xs == doctest::Approx(up->xs));
  CHECK(down->ys == doctest::Approx(up->ys));
  CHECK(up->distanceTo({1, 2, -7}) < 1e-14);
  const mapfix::Result<Line3> east = Line3::fromTwoPoints({0, 1, 3}, {4, 1, 3});
  const mapfix::Result<Line3> west = Line3::fromTwoPoints({4, 1, 3}, {0, 1, 3});
  REQUIRE(east.ok());
  REQUIRE(west.ok());
  CHECK(east->theta_rad == doctest::Approx(kPi / 2));
  CHECK(west->alpha_rad == doctest::Approx(east->alpha_rad));
  CHECK(east->alpha_rad < kPi);
  CHECK(east->distanceTo({-9, 1, 3}) < 1e-12);
}

TEST_CASE("coincident or non-finite points are degenerate, never NaN") {
  CHECK(Line3::fromTwoPoints({1, 1, 1}, {1, 1, 1}).status() == mapfix::Status::kDegenerate);
  CHECK(Line3::fromPointDirection({0, 0, 0}, {0, 0, 0}).status() == mapfix::Status::kDegenerate);
  const double nan = std::nan("");
  CHECK(Line3::fromTwoPoints({nan, 0, 0}, {1, 1, 1}).status() == mapfix::Status::kDegenerate);
  CHECK(Line3::fromPointDirection({0, 0, 0}, {1e300, 1e300, 0}).status() == mapfix::Status::kDegenerate);
}
