#include "geometry_test_util.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/geometry/rotation.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;
using mapfix::test::kPi;
using mapfix::test::maxAbsDiff;

namespace {
Pose randomPose(mapfix::test::Rng& rng) {
  return Pose(rng.rotation(), Eigen::Vector3d(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5)));
}
double poseDiff(const Pose& a, const Pose& b) {
  return std::max(maxAbsDiff(a.rotation, b.rotation), (a.translation - b.translation).cwiseAbs().maxCoeff());
}
}  // namespace

TEST_CASE("pose inverse and composition: a^-1 a = I, (c b) a = c (b a), matrices agree") {
  mapfix::test::Rng rng(21);
  double worst = 0;
  for (int i = 0; i < 500; ++i) {
    const Pose a = randomPose(rng), b = randomPose(rng), c = randomPose(rng);
    worst = std::max(worst, poseDiff(a.inverse() * a, Pose::identity()));
    worst = std::max(worst, poseDiff(a * a.inverse(), Pose::identity()));
    worst = std::max(worst, poseDiff((c * b) * a, c * (b * a)));
    worst = std::max(
        worst, (Pose::fromMatrix(b.matrix() * a.matrix()).matrix() - (b * a).matrix()).cwiseAbs().maxCoeff());
    const Eigen::Vector3d p(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3));
    worst = std::max(worst, ((b * a).apply(p) - b.apply(a.apply(p))).norm());
    worst = std::max(worst, (a.inverse().apply(a.apply(p)) - p).norm());
  }
  CHECK(worst < 1e-13);
}

TEST_CASE("camera centre: originOfInverse is where camera_T_model sends to the camera origin") {
  mapfix::test::Rng rng(22);
  for (int i = 0; i < 50; ++i) {
    const Pose camera_T_model = randomPose(rng);
    CHECK(camera_T_model.apply(camera_T_model.originOfInverse()).norm() < 1e-13);
  }
  // ViSP .pos order: translation, then theta-u.
  const Pose p = Pose::fromTranslationRotationVector({1, 2, 3}, {0, 0, kPi / 2});
  CHECK((p.apply(Eigen::Vector3d::UnitX()) - Eigen::Vector3d(1, 3, 3)).norm() < 1e-15);
}

TEST_CASE("interpolate: endpoints, midpoint on the geodesic, constant angular rate") {
  mapfix::test::Rng rng(23);
  for (int i = 0; i < 200; ++i) {
    const Pose a = randomPose(rng);
    // Relative rotations up to 3 rad, well inside the geodesic's uniqueness (pi).
    const Pose b(a.rotation * expSO3(rng.uniform(0, 3.0) * rng.unitVector()), randomPose(rng).translation);
    CHECK(poseDiff(interpolate(a, b, 0.0), a) < 1e-14);
    CHECK(poseDiff(interpolate(a, b, 1.0), b) < 1e-13);
    const Pose m = interpolate(a, b, 0.5);
    const double total = rotationErrorRad(a, b);
    CHECK(rotationErrorRad(a, m) == doctest::Approx(0.5 * total).epsilon(1e-9));
    CHECK(rotationErrorRad(m, b) == doctest::Approx(0.5 * total).epsilon(1e-9));
    CHECK((m.translation - 0.5 * (a.translation + b.translation)).norm() < 1e-14);
    CHECK(rotationErrorRad(a, interpolate(a, b, 0.25)) == doctest::Approx(0.25 * total).epsilon(1e-9));
  }
}

TEST_CASE("pose error metrics: camera-centre distance and rotation angle") {
  const Pose a = Pose::fromTranslationRotationVector({0, 0, 2}, {0, 0, 0});
  const Pose b = Pose::fromTranslationRotationVector({0, 0, 2}, {0, 0.1, 0});
  CHECK(rotationErrorRad(a, b) == doctest::Approx(0.1));
  // Same translation, different rotation: the camera centres -R^T t differ.
  CHECK(positionError(a, b) == doctest::Approx((a.originOfInverse() - b.originOfInverse()).norm()));
  CHECK(positionError(a, b) == doctest::Approx(2.0 * std::sqrt(2.0 - 2.0 * std::cos(0.1))));
  CHECK(positionError(a, a) == 0.0);
}
