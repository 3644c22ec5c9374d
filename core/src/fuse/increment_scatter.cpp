#include "mapfix/fuse/increment_scatter.hpp"

#include <algorithm>
#include <cmath>

#include "mapfix/fuse/ekf.hpp"
#include "mapfix/geometry/so3.hpp"

namespace mapfix {

void IncrementScatter::addIncrement(const Eigen::Vector3d& increment) {
  if (have_previous_increment_) {
    const double sample = (increment - previous_increment_).squaredNorm() / 9.0;  // 3 axes, 6 sigma^2 / 2 sigma^2
    ++samples_;
    const double n = double(samples_);
    const double weight = 1.0 / (window_ > 0.0 ? std::min(n, window_) : n);
    variance_ += weight * (sample - variance_);
  }
  previous_increment_ = increment;
  have_previous_increment_ = true;
}

void IncrementScatter::addAttitude(const Eigen::Matrix3d& level_R_camera) {
  if (have_previous_attitude_) addIncrement(logSO3(previous_attitude_.transpose() * level_R_camera));
  previous_attitude_ = level_R_camera;
  have_previous_attitude_ = true;
}

double IncrementScatter::stdRad() const { return std::sqrt(variance_); }

bool ahrsTooNoisyForIncrementStd(const EkfConfig& config, const IncrementScatter& scatter, int min_samples) {
  if (config.attitude_increment_window > 0.0 || scatter.samples() < min_samples) return false;
  return scatter.stdRad() > kNoisyAhrsFactor * config.attitude_increment_std_rad;
}

}  // namespace mapfix
