#include "mapfix/fuse/ekf.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "mapfix/fuse/aid_sources.hpp"
#include "mapfix/fuse/chi_square.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix/geometry/so3.hpp"

namespace mapfix {

namespace {

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

double largestStd(const Eigen::Matrix3d& covariance) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(covariance, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, solver.eigenvalues().maxCoeff()));
}

// Discretized white-noise acceleration for one (value, rate) pair of 3-vectors.
void addPairNoise(EkfMatrix& p, int value, int rate, double density_sq, double dt) {
  const Eigen::Matrix3d i3 = Eigen::Matrix3d::Identity();
  p.block<3, 3>(value, value) += density_sq * dt * dt * dt / 3.0 * i3;
  p.block<3, 3>(value, rate) += density_sq * dt * dt / 2.0 * i3;
  p.block<3, 3>(rate, value) += density_sq * dt * dt / 2.0 * i3;
  p.block<3, 3>(rate, rate) += density_sq * dt * i3;
}

}  // namespace

Status PoseEkf::configure(const EkfConfig& c) {
  const bool valid =
      std::isfinite(c.accel_noise_mps2) && c.accel_noise_mps2 >= 0.0 &&
      std::isfinite(c.angular_accel_noise_radps2) && c.angular_accel_noise_radps2 >= 0.0 &&
      positive(c.attitude_increment_std_rad) && std::isfinite(c.yaw_offset_drift_radps) &&
      positive(c.init_velocity_std_mps) && positive(c.init_rate_std_radps) && positive(c.ahrs_tilt_std_rad) &&
      positive(c.ahrs_yaw_std_rad) && c.gate_probability > 0.0 && c.gate_probability < 1.0 &&
      positive(c.lost_position_std_m) && positive(c.lost_attitude_std_rad) && c.level_R_model.allFinite() &&
      std::isfinite(c.velocity_decay_s) && c.velocity_decay_s >= 0.0 && std::isfinite(c.ahrs_correlation_s) &&
      c.ahrs_correlation_s >= 0.0 && std::isfinite(c.gps_correlation_s) && c.gps_correlation_s >= 0.0 &&
      std::isfinite(c.attitude_increment_window) && c.attitude_increment_window >= 0.0;
  if (!valid) return Status::kInvalidArgument;
  config_ = c;
  for (std::int32_t dof = 1; dof <= 6; ++dof) gate_[dof] = chiSquareQuantile(c.gate_probability, dof);
  configured_ = true;
  initialized_ = false;
  increment_scatter_ = IncrementScatter(c.attitude_increment_window);
  increment_std_rad_ = c.attitude_increment_std_rad;
  return Status::kOk;
}

Status PoseEkf::init(std::int64_t t_us, const Pose& camera_T_model, const Matrix6d& covariance) {
  if (!configured_ || !camera_T_model.isFinite() || !covariance.allFinite()) return Status::kInvalidArgument;
  if (covariance.llt().info() != Eigen::Success) return Status::kInvalidArgument;
  state_ = EkfState::fromCameraTModel(camera_T_model);
  t_us_ = t_us;
  p_.setZero();
  // The pose covariance comes in the measurement parametrisation: map it through the inverse of
  // the (p, theta) block of the pose measurement Jacobian, which is invertible at r = 0.
  const Eigen::Matrix<double, 6, 6> a_inv = poseBlockJacobian().inverse();
  const Eigen::Matrix<double, 6, 6> state_cov = a_inv * covariance * a_inv.transpose();
  const int idx[2] = {ekf::kPos, ekf::kAtt};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) p_.block<3, 3>(idx[i], idx[j]) = state_cov.block<3, 3>(3 * i, 3 * j);
  addDiagonalNoise(ekf::kVel, config_.init_velocity_std_mps * config_.init_velocity_std_mps);
  addDiagonalNoise(ekf::kRate, config_.init_rate_std_radps * config_.init_rate_std_radps);
  p_(ekf::kYawOffset, ekf::kYawOffset) = 1.0;  // replaced when the first AHRS sample arrives
  have_yaw_offset_ = false;
  have_previous_ahrs_ = false;
  increment_scatter_.breakChain();  // the next increment follows no earlier one; the estimate stays
  last_attitude_t_us_ = t_us;
  last_gps_t_us_ = t_us;
  pose_aid_ = attitude_aid_ = gps_aid_ = increment_aid_ = AidStatus();
  initialized_ = true;
  return Status::kOk;
}

void PoseEkf::forgetVelocity(double std_mps) {
  state_.v_model.setZero();
  p_.middleRows<3>(ekf::kVel).setZero();
  p_.middleCols<3>(ekf::kVel).setZero();
  addDiagonalNoise(ekf::kVel, std_mps * std_mps);
}

// Columns (p, theta) of the pose residual's Jacobian at the current state.
Eigen::Matrix<double, 6, 6> PoseEkf::poseBlockJacobian() const {
  PoseJacobian j;
  (void)poseResidual(state_, state_.cameraTModel(), &j);
  Eigen::Matrix<double, 6, 6> a;
  a << j.block<6, 3>(0, ekf::kPos), j.block<6, 3>(0, ekf::kAtt);
  return a;
}

void PoseEkf::addDiagonalNoise(int first, double variance) {
  p_.block<3, 3>(first, first) += variance * Eigen::Matrix3d::Identity();
}

Status PoseEkf::advance(std::int64_t t_us, double* dt_s) const {
  if (!initialized_ || t_us < t_us_) return Status::kInvalidArgument;
  *dt_s = static_cast<double>(t_us - t_us_) * 1e-6;
  return Status::kOk;
}

// p <- p + v tau (1 - a), v <- a v with a = exp(-dt / tau) (the exact integral of a decaying
// velocity); tau = 0 is the constant-velocity limit a = 1, p <- p + v dt.
void PoseEkf::predictTranslation(double dt_s) {
  const double tau = config_.velocity_decay_s;
  const double a = tau > 0.0 ? std::exp(-dt_s / tau) : 1.0;
  const double reach = tau > 0.0 ? tau * (1.0 - a) : dt_s;
  state_.p_model += state_.v_model * reach;
  state_.v_model *= a;
  EkfMatrix f = EkfMatrix::Identity();
  f.block<3, 3>(ekf::kPos, ekf::kVel) = reach * Eigen::Matrix3d::Identity();
  f.block<3, 3>(ekf::kVel, ekf::kVel) = a * Eigen::Matrix3d::Identity();
  p_ = f * p_ * f.transpose();
  addPairNoise(p_, ekf::kPos, ekf::kVel, config_.accel_noise_mps2 * config_.accel_noise_mps2, dt_s);
  p_(ekf::kYawOffset, ekf::kYawOffset) +=
      config_.yaw_offset_drift_radps * config_.yaw_offset_drift_radps * dt_s;
}

// R <- R exp(w dt): the old attitude error is seen through exp(-w dt), a rate error adds
// Jr(w dt) dt of attitude error.
void PoseEkf::predictRotationWithRate(double dt_s) {
  const Eigen::Vector3d step = state_.w_camera * dt_s;
  state_.model_R_camera = state_.model_R_camera * expSO3(step);
  EkfMatrix f = EkfMatrix::Identity();
  f.block<3, 3>(ekf::kAtt, ekf::kAtt) = expSO3(-step);
  f.block<3, 3>(ekf::kAtt, ekf::kRate) = rightJacobianSO3(step) * dt_s;
  p_ = f * p_ * f.transpose();
  const double q = config_.angular_accel_noise_radps2 * config_.angular_accel_noise_radps2;
  addPairNoise(p_, ekf::kAtt, ekf::kRate, q, dt_s);
}

Status PoseEkf::predict(std::int64_t t_us) {
  double dt_s = 0.0;
  if (!ok(advance(t_us, &dt_s))) return Status::kInvalidArgument;
  if (dt_s == 0.0) return Status::kOk;
  predictTranslation(dt_s);
  predictRotationWithRate(dt_s);
  t_us_ = t_us;
  return Status::kOk;
}

// With an estimated increment noise the increment is a measurement of the body rate over the
// step (its noise over dt^2, plus the rate's own wander over the step, q dt / 3), fused into the
// rate before a constant-rate prediction: an AHRS as good as the floor steers the rotation as the
// plain increment does, and a noisy one is weighed against the rate the poses gave
// (attitudeIncrementAid() holds the innovation).
Status PoseEkf::predictWithRateMeasurement(std::int64_t t_us, double dt_s, const Eigen::Vector3d& increment,
                                           double inc_var) {
  if (dt_s > 0.0) {
    Vec3Jacobian j = Vec3Jacobian::Zero();
    j.block<3, 3>(0, ekf::kRate) = -Eigen::Matrix3d::Identity();
    const double q = config_.angular_accel_noise_radps2 * config_.angular_accel_noise_radps2;
    const Eigen::Matrix3d noise = (inc_var / (dt_s * dt_s) + q * dt_s / 3.0) * Eigen::Matrix3d::Identity();
    // Not gated: a turn or a reversal makes the rate jump where the constant-rate model expects
    // none, and a refused increment then kept the camera turning the old way (the node's Castle-simu
    // run played forward and back: 44 mm at the reversal, against 10 mm); the weights decide.
    constexpr double kNoGate = 1e-12;  // the gate's noise = noise / this: nothing is refused
    const Eigen::Vector3d r = increment / dt_s - state_.w_camera;
    const Status s = fuse<3>(r, j, noise, &increment_aid_, kNoGate);
    if (!ok(s)) return s;
  }
  return predict(t_us);
}

// The increment's variance per axis: the configured one, or the stream's estimate when larger
// (EkfConfig::attitude_increment_window and increment_scatter.hpp say why a third of the second
// differences' mean square).
double PoseEkf::incrementVariance(const Eigen::Vector3d& increment) {
  const double floor = config_.attitude_increment_std_rad * config_.attitude_increment_std_rad;
  if (config_.attitude_increment_window > 0.0) increment_scatter_.addIncrement(increment);
  const double var = std::max(floor, increment_scatter_.varianceRad2());
  increment_std_rad_ = std::sqrt(var);
  return var;
}

Status PoseEkf::predictWithAttitude(std::int64_t t_us, const Eigen::Matrix3d& level_R_camera_ahrs) {
  double dt_s = 0.0;
  if (!ok(advance(t_us, &dt_s)) || !level_R_camera_ahrs.allFinite()) return Status::kInvalidArgument;
  if (!have_previous_ahrs_) {
    const Status s = predict(t_us);
    previous_level_R_camera_ = level_R_camera_ahrs;
    have_previous_ahrs_ = true;
    return s;
  }
  const Eigen::Matrix3d delta = previous_level_R_camera_.transpose() * level_R_camera_ahrs;
  previous_level_R_camera_ = level_R_camera_ahrs;
  const double inc_var = incrementVariance(logSO3(delta));
  if (config_.attitude_increment_window > 0.0) {
    return predictWithRateMeasurement(t_us, dt_s, logSO3(delta), inc_var);
  }
  predictTranslation(dt_s);
  state_.model_R_camera = state_.model_R_camera * delta;
  EkfMatrix f = EkfMatrix::Identity();
  f.block<3, 3>(ekf::kAtt, ekf::kAtt) = delta.transpose();
  p_ = f * p_ * f.transpose();
  addDiagonalNoise(ekf::kAtt, inc_var);
  if (dt_s > 0.0) {
    // The rate is now measured, not predicted: its error is the increment's error over dt, and
    // no longer correlated with anything.
    state_.w_camera = logSO3(delta) / dt_s;
    p_.middleRows<3>(ekf::kRate).setZero();
    p_.middleCols<3>(ekf::kRate).setZero();
    addDiagonalNoise(ekf::kRate, inc_var / (dt_s * dt_s));
  }
  t_us_ = t_us;
  return Status::kOk;
}

template <int M>
Status PoseEkf::fuse(const Eigen::Matrix<double, M, 1>& residual,
                     const Eigen::Matrix<double, M, ekf::kDim>& jacobian,
                     const Eigen::Matrix<double, M, M>& noise, AidStatus* aid, double gate_noise_scale) {
  const Eigen::Matrix<double, ekf::kDim, M> pjt = p_ * jacobian.transpose();
  const Eigen::Matrix<double, M, M> s = jacobian * pjt + noise;
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(s);
  if (llt.info() != Eigen::Success) return Status::kInvalidArgument;
  // The gate's innovation covariance may carry less noise than the update's (correlated sources).
  const Eigen::LLT<Eigen::Matrix<double, M, M>> gate_llt(jacobian * pjt + noise / gate_noise_scale);
  if (gate_llt.info() != Eigen::Success) return Status::kInvalidArgument;
  aid->t_us = t_us_;
  aid->dim = M;
  aid->innovation.setZero();
  aid->innovation.template head<M>() = residual;
  aid->mahalanobis_sq = residual.dot(gate_llt.solve(residual));
  aid->test_ratio = aid->mahalanobis_sq / gate_[M];
  aid->rejected = !(aid->test_ratio <= 1.0);
  aid->fused = !aid->rejected;
  if (aid->rejected) return Status::kOk;
  // With h's Jacobian H = -J: K = P H^T S^-1, and Joseph form (I - K H) P (I - K H)^T + K R K^T
  // keeps P symmetric positive definite under rounding.
  const Eigen::Matrix<double, ekf::kDim, M> k = -llt.solve(pjt.transpose()).transpose();
  const EkfMatrix i_kh = EkfMatrix::Identity() + k * jacobian;
  p_ = i_kh * p_ * i_kh.transpose() + k * noise * k.transpose();
  p_ = 0.5 * (p_ + p_.transpose()).eval();
  state_ = boxPlus(state_, k * residual);
  return Status::kOk;
}

template Status PoseEkf::fuse<3>(const Eigen::Matrix<double, 3, 1>&,
                                 const Eigen::Matrix<double, 3, ekf::kDim>&,
                                 const Eigen::Matrix<double, 3, 3>&, AidStatus*, double);
template Status PoseEkf::fuse<6>(const Eigen::Matrix<double, 6, 1>&,
                                 const Eigen::Matrix<double, 6, ekf::kDim>&,
                                 const Eigen::Matrix<double, 6, 6>&, AidStatus*, double);

double PoseEkf::poseTestRatio(const Pose& candidate, const Matrix6d& cov) const {
  if (!initialized_ || !candidate.isFinite() || !cov.allFinite())
    return std::numeric_limits<double>::infinity();
  PoseJacobian j;
  const Vector6d r = poseResidual(state_, candidate, &j);
  const Matrix6d s = j * p_ * j.transpose() + cov;
  const Eigen::LLT<Matrix6d> llt(s);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return r.dot(llt.solve(r)) / gate_[6];
}

bool PoseEkf::insideGate(const Pose& candidate, const Matrix6d& cov) const {
  return poseTestRatio(candidate, cov) <= 1.0;
}

Matrix6d PoseEkf::poseCovariance() const {
  PoseJacobian j;
  (void)poseResidual(state_, state_.cameraTModel(), &j);
  return j * p_ * j.transpose();
}

double PoseEkf::positionStdM() const { return largestStd(p_.block<3, 3>(ekf::kPos, ekf::kPos)); }

double PoseEkf::attitudeStdRad() const { return largestStd(p_.block<3, 3>(ekf::kAtt, ekf::kAtt)); }

Eigen::Vector3d PoseEkf::gravityDirectionCamera() const {
  return gravityDirectionInCamera(state_.model_R_camera.transpose() * config_.level_R_model.transpose());
}

bool PoseEkf::isLost() const {
  return !initialized_ || positionStdM() > config_.lost_position_std_m ||
         attitudeStdRad() > config_.lost_attitude_std_rad;
}

}  // namespace mapfix
