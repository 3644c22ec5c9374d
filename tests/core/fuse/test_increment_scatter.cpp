// IncrementScatter and the noisy-AHRS rule mapfix-track and mapfix-node share
// (ahrsTooNoisyForIncrementStd): the same arithmetic PoseEkf weighs the increments with.
#include <cmath>

#include "alloc_counter.hpp"
#include "mapfix/fuse/ekf.hpp"
#include "mapfix/fuse/increment_scatter.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Increments alternating +a and -a about x: every second difference is 2a on one axis, so the
// scatter per axis is exactly sqrt(4 a^2 / 9) = 2a / 3.
IncrementScatter alternating(double a, int increments, double window = 0.0) {
  IncrementScatter s(window);
  for (int i = 0; i < increments; ++i) s.addIncrement(Eigen::Vector3d((i % 2 ? -a : a), 0, 0));
  return s;
}
}  // namespace

TEST_CASE("increment scatter: a third of the second differences' mean square, chains and windows") {
  const IncrementScatter s = alternating(0.3 * kDeg, 21);
  CHECK(s.samples() == 20);
  CHECK(s.stdRad() == doctest::Approx(0.2 * kDeg));
  // A constant rate changes nothing; a break drops the sample that would span it.
  IncrementScatter steady;
  for (int i = 0; i < 10; ++i) steady.addIncrement(Eigen::Vector3d(0.01, 0.02, -0.01));
  CHECK(steady.samples() == 9);
  CHECK(steady.stdRad() == 0.0);
  steady.breakChain();
  steady.addIncrement(Eigen::Vector3d(1, 1, 1));
  CHECK(steady.samples() == 9);
  // Attitudes give their increments: the same as the increments themselves.
  IncrementScatter from_attitudes;
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  from_attitudes.addAttitude(r);
  for (int i = 0; i < 21; ++i) {
    r = r * expSO3(Eigen::Vector3d((i % 2 ? -0.3 : 0.3) * kDeg, 0, 0));
    from_attitudes.addAttitude(r);
  }
  CHECK(from_attitudes.samples() == 20);
  CHECK(from_attitudes.stdRad() == doctest::Approx(s.stdRad()).epsilon(1e-6));
  // A window forgets: 200 quiet samples (0.02 degree) after 21 noisy ones (0.67 degree), the window
  // of 30 is near the quiet level (0.03 degree) while the plain mean still remembers the noise (0.21).
  IncrementScatter windowed(30.0), plain;
  for (int i = 0; i < 222; ++i) {
    const double a = (i <= 20 ? 1.0 : 0.03) * kDeg;
    const Eigen::Vector3d inc((i % 2 ? -a : a), 0, 0);
    windowed.addIncrement(inc);
    plain.addIncrement(inc);
  }
  CHECK(windowed.stdRad() < 0.05 * kDeg);
  CHECK(plain.stdRad() > 0.15 * kDeg);
}

TEST_CASE("noisy AHRS rule: past twice the increment std, enough samples, only with the window off") {
  EkfConfig c;
  c.attitude_increment_std_rad = 0.15 * kDeg;
  const double bound = kNoisyAhrsFactor * c.attitude_increment_std_rad;  // a scatter of 2a/3
  const IncrementScatter over = alternating(1.5 * 1.05 * bound, kNoisyAhrsStreamSamples + 1);
  const IncrementScatter under = alternating(1.5 * 0.95 * bound, kNoisyAhrsStreamSamples + 1);
  CHECK(ahrsTooNoisyForIncrementStd(c, over, kNoisyAhrsStreamSamples));
  CHECK_FALSE(ahrsTooNoisyForIncrementStd(c, under, kNoisyAhrsStreamSamples));
  const IncrementScatter few = alternating(1.5 * 1.05 * bound, kNoisyAhrsStreamSamples);  // one sample short
  CHECK_FALSE(ahrsTooNoisyForIncrementStd(c, few, kNoisyAhrsStreamSamples));
  CHECK(ahrsTooNoisyForIncrementStd(c, few, kNoisyAhrsLogSamples));
  c.attitude_increment_window = 30.0;  // the advice taken
  CHECK_FALSE(ahrsTooNoisyForIncrementStd(c, over, kNoisyAhrsStreamSamples));
}

TEST_CASE("increment scatter: no allocation") {
  IncrementScatter s(30.0);
  test::AllocationScope scope;
  for (int i = 0; i < 100; ++i) s.addAttitude(expSO3(Eigen::Vector3d(0.01 * i, 0.0, 0.002 * i * i)));
  CHECK(scope.count() == 0);
  CHECK(s.samples() == 98);
}
