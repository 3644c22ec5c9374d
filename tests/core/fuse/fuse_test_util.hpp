#pragma once
// Random states, poses and Gaussian samples shared by the fusion tests (deterministic seeds).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <random>

#include "mapfix/fuse/ekf_state.hpp"
#include "mapfix/geometry/so3.hpp"

namespace mapfix::test {

class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : rng_(seed) {}
  double operator()() { return normal_(rng_); }
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  template <int N>
  Eigen::Matrix<double, N, 1> vector() {
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v(i) = (*this)();
    return v;
  }
  // A sample of N(0, cov).
  template <int N>
  Eigen::Matrix<double, N, 1> sample(const Eigen::Matrix<double, N, N>& cov) {
    const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(cov);
    return llt.matrixL() * vector<N>();
  }
  // A random symmetric positive definite matrix with standard deviations about `scale`.
  template <int N>
  Eigen::Matrix<double, N, N> covariance(double scale) {
    Eigen::Matrix<double, N, N> a;
    for (int i = 0; i < N; ++i) a.col(i) = vector<N>();
    return scale * scale * (a * a.transpose() / N + 0.2 * Eigen::Matrix<double, N, N>::Identity());
  }
  EkfState state() {
    EkfState x;
    x.p_model = 5.0 * vector<3>();
    x.v_model = vector<3>();
    x.model_R_camera = expSO3(2.0 * vector<3>());
    x.w_camera = 0.3 * vector<3>();
    x.ahrs_yaw_offset_rad = uniform(-1.0, 1.0);
    return x;
  }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
};

// Error of an estimate with respect to the truth, in the filter's error-state coordinates, so
// truth = boxPlus(estimate, error).
inline EkfVector stateError(const EkfState& truth, const EkfState& estimate) {
  EkfVector e;
  e.segment<3>(ekf::kPos) = truth.p_model - estimate.p_model;
  e.segment<3>(ekf::kVel) = truth.v_model - estimate.v_model;
  e.segment<3>(ekf::kAtt) = logSO3(estimate.model_R_camera.transpose() * truth.model_R_camera);
  e.segment<3>(ekf::kRate) = truth.w_camera - estimate.w_camera;
  e(ekf::kYawOffset) = truth.ahrs_yaw_offset_rad - estimate.ahrs_yaw_offset_rad;
  return e;
}

// A pose measurement of the truth in the resection parametrisation (left rotation perturbation).
inline Pose measurePose(const EkfState& truth, const Vector6d& noise) {
  const Pose t = truth.cameraTModel();
  return Pose(expSO3(noise.head<3>()) * t.rotation, t.translation + noise.tail<3>());
}

}  // namespace mapfix::test
