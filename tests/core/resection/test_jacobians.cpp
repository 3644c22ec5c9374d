// Analytic Jacobians of the three resection residuals (the functions the solvers call) against
// central finite differences, for random poses and observations.
#include "mapfix/resection/projection.hpp"
#include "mapfix_test.hpp"
#include "scene.hpp"

namespace {

constexpr double kStep = 1e-6;

// Central differences of f over a 6-vector perturbation applied by apply(x, delta).
template <int R, typename F>
Eigen::Matrix<double, R, 6> numeric(const F& f) {
  Eigen::Matrix<double, R, 6> j;
  for (int i = 0; i < 6; ++i) {
    mapfix::Vector6d d = mapfix::Vector6d::Zero();
    d[i] = kStep;
    j.col(i) = (f(d) - f(-d)) / (2.0 * kStep);
  }
  return j;
}

// Relative agreement: finite differences carry ~1e-9 relative error at this step.
template <typename A, typename B>
bool close(const A& analytic, const B& num) {
  return (analytic - num).norm() <= 1e-6 * (1.0 + num.norm());
}

}  // namespace

TEST_CASE("P2P: reprojection Jacobians in the pose and the interior orientation equal finite differences") {
  std::mt19937 rng(11);
  const mapfix::Intrinsics k = rtest::intrinsics(true);
  for (int trial = 0; trial < 200; ++trial) {
    const mapfix::Pose pose = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
    std::uniform_real_distribution<double> u(0.0, 8.0);
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const Eigen::Vector2d obs(300, 200);
    Eigen::Vector2d r;
    mapfix::Matrix26d j_pose, j_k;
    REQUIRE(mapfix::reprojectionResidual(k, pose, p, obs, 1e-6, &r, &j_pose, &j_k));
    const auto f_pose = [&](const mapfix::Vector6d& d) {
      Eigen::Vector2d out;
      (void)mapfix::reprojectionResidual(k, mapfix::retract(pose, d), p, obs, 1e-6, &out, nullptr);
      return out;
    };
    const auto f_k = [&](const mapfix::Vector6d& d) {
      Eigen::Vector2d out;
      const mapfix::Vector6dIntrinsics v = mapfix::intrinsicsVector(k);
      // Scale the step to each unknown (f ~ 700 px, k3 ~ 1e-3).
      const mapfix::Intrinsics kd = mapfix::withIntrinsicsVector(k, v + d);
      (void)mapfix::reprojectionResidual(kd, pose, p, obs, 1e-6, &out, nullptr);
      return out;
    };
    CHECK(close(j_pose, numeric<2>(f_pose)));
    CHECK(close(j_k, numeric<2>(f_k)));
  }
}

TEST_CASE("P2L: Jacobians in the pose and in the line parameter t equal finite differences") {
  std::mt19937 rng(12);
  const mapfix::Intrinsics k = rtest::intrinsics(true);
  for (int trial = 0; trial < 200; ++trial) {
    const mapfix::Pose pose = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
    const auto e = rtest::Block::edges(12)[static_cast<std::size_t>(trial % 12)];
    const mapfix::Line3 line = *mapfix::Line3::fromTwoPoints(e.first, e.second);
    const double t = line.parameterOf(0.5 * (e.first + e.second)) + 0.7;
    const Eigen::Vector3d p0 = line.point(0.0), d = line.direction();
    const Eigen::Vector2d obs(100, 400);
    Eigen::Vector2d r, j_t;
    mapfix::Matrix26d j_pose;
    REQUIRE(mapfix::linePointResidual(k, pose, p0, d, t, obs, 1e-6, &r, &j_pose, &j_t));
    const auto f_pose = [&](const mapfix::Vector6d& dd) {
      Eigen::Vector2d out;
      (void)mapfix::linePointResidual(k, mapfix::retract(pose, dd), p0, d, t, obs, 1e-6, &out, nullptr, nullptr);
      return out;
    };
    Eigen::Vector2d plus, minus;
    (void)mapfix::linePointResidual(k, pose, p0, d, t + kStep, obs, 1e-6, &plus, nullptr, nullptr);
    (void)mapfix::linePointResidual(k, pose, p0, d, t - kStep, obs, 1e-6, &minus, nullptr, nullptr);
    CHECK(close(j_pose, numeric<2>(f_pose)));
    CHECK(close(j_t, (plus - minus) / (2.0 * kStep)));
    // The model point behind the residual is eq. 6.6, the line's point at t.
    Eigen::Vector2d direct;
    (void)mapfix::reprojectionResidual(k, pose, line.point(t), obs, 1e-6, &direct, nullptr);
    CHECK((direct - r).norm() < 1e-9);
  }
}

TEST_CASE("L2L: the signed-distance Jacobian equals finite differences, vertical image lines included") {
  std::mt19937 rng(13);
  const mapfix::Intrinsics k = rtest::intrinsics(false);
  for (int trial = 0; trial < 200; ++trial) {
    const mapfix::Pose pose = rtest::randomPose(rng, rtest::Block::centre(), 25.0);
    std::uniform_real_distribution<double> u(0.0, 8.0), a(0.0, 2.0 * rtest::kPi);
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const double angle = trial % 4 == 0 ? 0.0 : a(rng);  // every 4th: the vertical image line u = c
    const Eigen::Vector3d l(std::cos(angle), std::sin(angle), -320.0);
    double r = 0;
    Eigen::Matrix<double, 1, 6> j;
    REQUIRE(mapfix::lineDistanceResidual(k, pose, p, l, 1e-6, &r, &j));
    const auto f = [&](const mapfix::Vector6d& d) {
      Eigen::Matrix<double, 1, 1> out;
      (void)mapfix::lineDistanceResidual(k, mapfix::retract(pose, d), p, l, 1e-6, &out(0), nullptr);
      return out;
    };
    CHECK(close(j, numeric<1>(f)));
    CHECK(j.allFinite());
  }
}

TEST_CASE("points behind the camera are refused, outputs untouched") {
  const mapfix::Intrinsics k = rtest::intrinsics(false);
  Eigen::Vector2d r(7, 7);
  CHECK_FALSE(mapfix::reprojectionResidual(k, mapfix::Pose(), {0, 0, -1}, {0, 0}, 1e-6, &r, nullptr));
  CHECK(r == Eigen::Vector2d(7, 7));
}
