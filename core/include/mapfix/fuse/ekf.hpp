#pragma once
// Error-state EKF of the camera's pose in the model frame, for the tracker (docs/FUSION.md).
//
// State: model_T_camera as camera centre p_model, velocity v_model, model_R_camera (right
// perturbation), body rate w_camera, and the AHRS yaw offset (estimated, so the AHRS heading is
// used for its relative information only). Layout and retraction: ekf_state.hpp; measurement
// models: aid_sources.hpp. Fixed-size Eigen throughout: no call allocates.
//
// Per frame the tracker calls predict() (or predictWithAttitude()) to the frame time, gates its
// pose hypotheses with insideGate(), then updatePose() with the accepted resection. Updates
// never advance time: predict to the measurement's time first.
#include <Eigen/Core>
#include <cstdint>

#include "mapfix/base/status.hpp"
#include "mapfix/fuse/ekf_state.hpp"
#include "mapfix/fuse/increment_scatter.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/pose.hpp"

namespace mapfix {

struct EkfConfig {
  // Process noise as continuous white-noise densities (standard deviations per sqrt(second)).
  double accel_noise_mps2 = 2.0;              // acceleration, m/s^2/sqrt(Hz): constant-velocity model
  double angular_accel_noise_radps2 = 1.0;    // angular acceleration, rad/s^2/sqrt(Hz)
  double attitude_increment_std_rad = 0.002;  // per predictWithAttitude() step (AHRS relative noise)
  // The increment noise estimated from the AHRS stream itself, averaged over this many samples
  // (0: off, attitude_increment_std_rad alone). White AHRS noise of sigma gives increments of
  // variance 2 sigma^2 and second differences (an increment minus the one before) of 6 sigma^2,
  // while a smooth motion changes its increment little from frame to frame: a third of the second
  // differences' mean square estimates the increment's variance. attitude_increment_std_rad stays
  // its floor. With it, predictWithAttitude() fuses the increment as a measurement of the body
  // rate (noise: the estimate over dt^2), then predicts with the rate, so a noisy AHRS is
  // weighed against the rate the poses gave instead of replacing it (Castle-simu with 1 degree of
  // white noise per frame); without it the increment replaces the rotation step.
  double attitude_increment_window = 0.0;
  double yaw_offset_drift_radps = 1e-4;  // random walk of the AHRS yaw offset, rad/sqrt(s)
  // Velocity decay: the velocity relaxes to zero with this time constant (a first-order
  // Gauss-Markov velocity), so a long prediction does not run away from a vehicle that hovers or
  // stops; 0 keeps the plain constant-velocity model.
  double velocity_decay_s = 0.0;
  // Initial uncertainty of the parts a pose measurement does not give.
  double init_velocity_std_mps = 1.0;
  double init_rate_std_radps = 0.5;
  // AHRS attitude noise (the ZYX angles of the camera's forward-right-down frame).
  double ahrs_tilt_std_rad = 0.0175;  // ~1 degree
  double ahrs_yaw_std_rad = 0.035;    // relative yaw noise; the constant offset is a state
  // Correlation time of the AHRS attitude error. A real AHRS error is a slowly wandering bias, not
  // white noise: fusing it every frame as independent would average it away in the filter's eyes
  // and make it trust a 1-degree bias to a fraction of a degree. Each update's noise variance is
  // scaled by correlation / (time since the last update), so one correlation time of samples
  // carries the information of one sample. 0: white noise (no scaling).
  double ahrs_correlation_s = 0.0;
  // The same for GPS fixes: a receiver's error is a bias that wanders over seconds (multipath,
  // atmosphere; the simulator's: 1.7 s Gauss-Markov), so a fix per frame is not 30 independent
  // fixes a second. Only the update's weight is scaled: the gate tests each fix against its own
  // (unscaled) noise, so a far-off fix is refused however often fixes come. 0: white noise.
  double gps_correlation_s = 0.0;
  Eigen::Matrix3d level_R_model = Eigen::Matrix3d::Identity();  // levelRModel(up), level_frame.hpp
  // Mahalanobis gate: a measurement is rejected when its squared Mahalanobis distance exceeds the
  // chi-square quantile of this probability (degrees of freedom = measurement dimension).
  double gate_probability = 0.999;
  // Lost: the largest position or attitude standard deviation (along any axis) past these.
  double lost_position_std_m = 1.0;
  double lost_attitude_std_rad = 0.17;  // ~10 degrees
};

// What the last update of one aid source did (PX4's estimator_aid_source message, in short).
struct AidStatus {
  std::int64_t t_us = 0;
  Vector6d innovation = Vector6d::Zero();  // first `dim` entries used
  std::int32_t dim = 0;
  double mahalanobis_sq = 0.0;
  double test_ratio = 0.0;  // mahalanobis_sq / gate threshold; > 1 means rejected
  bool fused = false;
  bool rejected = false;
};

// A GNSS fix of the camera centre in the model frame, with its covariance (m^2, model axes).
struct GpsFix {
  Eigen::Vector3d p_model = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
};
// A fix given as north, east, down metres in the model's level frame (levelRModel(up), origin at
// the model origin) with the receiver's horizontal and vertical standard deviations.
GpsFix gpsFixFromLevel(const Eigen::Vector3d& p_level, double sigma_h_m, double sigma_v_m,
                       const Eigen::Matrix3d& level_R_model);

class PoseEkf {
 public:
  // Validates the configuration and precomputes the gate thresholds (iterative: call at init).
  [[nodiscard]] Status configure(const EkfConfig& config);
  // Starts the filter at a pose with its covariance in the pose-measurement parametrisation
  // (aid_sources.hpp: rotation-vector left perturbation of camera_R_model, then translation).
  [[nodiscard]] Status init(std::int64_t t_us, const Pose& camera_T_model, const Matrix6d& covariance);
  // The velocity is unknown: zero, with this std per axis, uncorrelated with the rest.
  void forgetVelocity(double std_mps);

  // Constant-velocity (and constant body rate) prediction to t_us; covariance grows.
  [[nodiscard]] Status predict(std::int64_t t_us);
  // Prediction whose rotation comes from the autopilot's attitude: the increment between this and
  // the previous call's level_R_camera (the yaw offset cancels in it); the first call only stores
  // it and predicts with the body rate. Position still follows the constant-velocity model.
  [[nodiscard]] Status predictWithAttitude(std::int64_t t_us, const Eigen::Matrix3d& level_R_camera_ahrs);

  // Updates. kOk when the measurement was processed, fused or gate-rejected (see the AidStatus
  // accessors); kInvalidArgument for non-finite input, a covariance that is not positive
  // definite, or a filter that is not initialized.
  [[nodiscard]] Status updatePose(const Pose& camera_T_model, const Matrix6d& covariance);
  // The first AHRS update sets the yaw offset from the measurement and fuses only the tilt.
  [[nodiscard]] Status updateAttitude(const Eigen::Matrix3d& level_R_camera_ahrs);
  // The same with the autopilot's ZYX angles of the camera's FRD frame (level_frame.hpp).
  [[nodiscard]] Status predictWithAttitude(std::int64_t t_us, const RollPitchYaw& ahrs) {
    return predictWithAttitude(t_us, cameraRLevel(ahrs).transpose());
  }
  [[nodiscard]] Status updateAttitude(const RollPitchYaw& ahrs) {
    return updateAttitude(cameraRLevel(ahrs).transpose());
  }
  // A GPS fix of the camera centre; its noise is scaled for the correlation (gps_correlation_s).
  [[nodiscard]] Status updateGps(const Eigen::Vector3d& p_model, const Eigen::Matrix3d& covariance);
  [[nodiscard]] Status updateGps(const GpsFix& fix) { return updateGps(fix.p_model, fix.covariance); }

  // The tracker's hypothesis gate: is a candidate pose (with its own covariance, same
  // parametrisation) inside the predicted pose's error ellipsoid (chi-square, 6 dof)?
  bool insideGate(const Pose& candidate, const Matrix6d& cov) const;
  double poseTestRatio(const Pose& candidate, const Matrix6d& cov) const;

  Pose cameraTModel() const { return state_.cameraTModel(); }
  // The pose covariance in the pose-measurement parametrisation (what the tracker reports).
  Matrix6d poseCovariance() const;
  // Largest standard deviation along any axis of the camera centre (m) / of the attitude (rad).
  double positionStdM() const;
  double attitudeStdRad() const;
  bool isLost() const;
  // Unit gravity direction (level "down") in camera coordinates at the current attitude: the
  // vertical the line features need.
  Eigen::Vector3d gravityDirectionCamera() const;

  bool initialized() const { return initialized_; }
  std::int64_t timeUs() const { return t_us_; }
  const EkfState& state() const { return state_; }
  const EkfMatrix& covariance() const { return p_; }
  const EkfConfig& config() const { return config_; }
  double gateThreshold(std::int32_t dof) const { return gate_[dof]; }
  const AidStatus& poseAid() const { return pose_aid_; }
  const AidStatus& attitudeAid() const { return attitude_aid_; }
  const AidStatus& gpsAid() const { return gps_aid_; }
  // The AHRS increment standard deviation the last predictWithAttitude() used (rad).
  double attitudeIncrementStdRad() const { return increment_std_rad_; }
  // The last AHRS increment fused as a body-rate measurement (attitude_increment_window > 0).
  const AidStatus& attitudeIncrementAid() const { return increment_aid_; }

 private:
  [[nodiscard]] Status advance(std::int64_t t_us, double* dt_s) const;
  void predictTranslation(double dt_s);
  void predictRotationWithRate(double dt_s);
  void addDiagonalNoise(int first, double variance);
  template <int M>
  [[nodiscard]] Status fuse(const Eigen::Matrix<double, M, 1>& residual,
                            const Eigen::Matrix<double, M, ekf::kDim>& jacobian,
                            const Eigen::Matrix<double, M, M>& noise, AidStatus* aid,
                            double gate_noise_scale = 1.0);
  double correlationScale(double correlation_s, std::int64_t last_t_us) const;
  double incrementVariance(const Eigen::Vector3d& increment);
  [[nodiscard]] Status predictWithRateMeasurement(std::int64_t t_us, double dt_s,
                                                  const Eigen::Vector3d& increment, double inc_var);
  Eigen::Matrix<double, 6, 6> poseBlockJacobian() const;
  void initYawOffset(const Eigen::Matrix3d& level_R_camera_ahrs);

  // Measurement variance that makes a row of an update carry no information.
  static constexpr double kUnusedVariance = 1e12;

  EkfConfig config_;
  double gate_[7] = {0, 0, 0, 0, 0, 0, 0};
  bool configured_ = false;
  bool initialized_ = false;
  bool have_yaw_offset_ = false;
  bool have_previous_ahrs_ = false;
  std::int64_t t_us_ = 0;
  std::int64_t last_attitude_t_us_ = 0;
  std::int64_t last_gps_t_us_ = 0;  // the last fix, or init()
  EkfState state_;
  EkfMatrix p_ = EkfMatrix::Zero();
  Eigen::Matrix3d previous_level_R_camera_ = Eigen::Matrix3d::Identity();
  // The AHRS increment noise estimate (attitude_increment_window); kept over (re)starts.
  IncrementScatter increment_scatter_;
  double increment_std_rad_ = 0.0;
  AidStatus pose_aid_;
  AidStatus attitude_aid_;
  AidStatus gps_aid_;
  AidStatus increment_aid_;  // the AHRS increment as a rate measurement (attitude_increment_window)
};

}  // namespace mapfix
