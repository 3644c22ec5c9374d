#pragma once
// Shared helpers for the geometry property tests: a seeded generator (tests are reproducible)
// and random rotations / Euler angles that include the gimbal-lock neighbourhoods.
#include <Eigen/Core>
#include <cmath>
#include <random>

#include "mapfix/geometry/rotation.hpp"
#include "mapfix/geometry/so3.hpp"

namespace mapfix::test {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

class Rng {
 public:
  explicit Rng(unsigned seed) : gen_(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen_); }
  Eigen::Vector3d unitVector() {
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::Vector3d v(n(gen_), n(gen_), n(gen_));
    return v.normalized();
  }
  // Uniform axis, angle uniform in [0, pi]: covers small angles and angles near pi.
  Eigen::Matrix3d rotation() { return expSO3(uniform(0.0, kPi) * unitVector()); }
  // Middle angle within `near_lock` of +-pi/2 every other call, else anywhere in (-pi/2, pi/2).
  Eigen::Vector3d eulerAngles(int i, double near_lock = 1e-6) {
    const double middle = (i % 2 == 0) ? uniform(-kPi / 2, kPi / 2)
                                       : (i % 4 == 1 ? 1.0 : -1.0) * (kPi / 2 - uniform(0.0, near_lock));
    return {uniform(-kPi, kPi), middle, uniform(-kPi, kPi)};
  }

 private:
  std::mt19937 gen_;
};

inline double maxAbsDiff(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

}  // namespace mapfix::test
