#include "pose_output.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "mapfix/geometry/rotation.hpp"
#include "mapfix/geometry/so3.hpp"

namespace mapfix::node {

namespace {
Eigen::Matrix<double, 6, 1> outputVector(const Pose& ned_T_body) {
  const RollPitchYaw a = rollPitchYawFromRotation(ned_T_body.rotation.transpose());
  Eigen::Matrix<double, 6, 1> v;
  v << ned_T_body.translation, a.roll_rad, a.pitch_rad, a.yaw_rad;
  return v;
}

double wrapPi(double a) { return std::atan2(std::sin(a), std::cos(a)); }
}  // namespace

OutputFrames makeOutputFrames(const double rpy_deg[3], const double lever_arm_m[3], UpAxis model_up) {
  const double d2r = M_PI / 180.0;
  OutputFrames out;
  // Forward-looking base: camera x right -> body y, y down -> body z, z forward -> body x.
  const Eigen::Matrix3d body_R_cam0 = cameraRFrd().transpose();
  const RollPitchYaw mount{rpy_deg[0] * d2r, rpy_deg[1] * d2r, rpy_deg[2] * d2r};
  out.body_T_camera.rotation = rotationFromRollPitchYaw(mount).transpose() * body_R_cam0;
  out.body_T_camera.translation = Eigen::Vector3d(lever_arm_m[0], lever_arm_m[1], lever_arm_m[2]);
  out.ned_R_model = levelRModel(model_up);
  return out;
}

Pose nedTBody(const Pose& camera_T_model, const OutputFrames& f) {
  const Pose model_T_body = camera_T_model.inverse() * f.body_T_camera.inverse();
  return Pose(f.ned_R_model * model_T_body.rotation, f.ned_R_model * model_T_body.translation);
}

Eigen::Matrix3d levelRCameraFromAutopilot(const AutopilotState& a, const OutputFrames& f) {
  Eigen::Matrix3d ned_R_body;
  if (a.quaternion_newer) {
    ned_R_body = Eigen::Quaterniond(double(a.q[0]), double(a.q[1]), double(a.q[2]), double(a.q[3]))
                     .normalized()
                     .toRotationMatrix();
  } else {
    ned_R_body = rotationFromRollPitchYaw(RollPitchYaw{double(a.roll), double(a.pitch), double(a.yaw)}).transpose();
  }
  return ned_R_body * f.body_T_camera.rotation;
}

void outputCovariance(const Matrix6d& cov, const Pose& camera_T_model, const OutputFrames& f, float out[21]) {
  // Central differences over the tracker's parametrisation: the Euler-angle part has no tidy closed
  // form, and six pose compositions per frame cost microseconds.
  constexpr double h = 1e-6;
  Eigen::Matrix<double, 6, 6> J;
  for (int k = 0; k < 6; ++k) {
    Eigen::Matrix<double, 6, 1> e = Eigen::Matrix<double, 6, 1>::Zero();
    e[k] = h;
    auto perturbed = [&](double sign) {
      Pose p = camera_T_model;
      p.rotation = expSO3(sign * e.head<3>()) * p.rotation;
      p.translation += sign * e.tail<3>();
      return outputVector(nedTBody(p, f));
    };
    Eigen::Matrix<double, 6, 1> d = perturbed(1) - perturbed(-1);
    for (int i = 3; i < 6; ++i) d[i] = wrapPi(d[i]);
    J.col(k) = d / (2 * h);
  }
  const Matrix6d c = J * cov * J.transpose();
  int n = 0;
  for (int r = 0; r < 6; ++r) {
    for (int col = r; col < 6; ++col) out[n++] = float(c(r, col));
  }
}

std::int8_t qualityFromCovariance(const Matrix6d& cov) {
  const double pos_std_m = std::sqrt(std::max(0.0, cov.bottomRightCorner<3, 3>().trace()));
  const double rot_std_deg = std::sqrt(std::max(0.0, cov.topLeftCorner<3, 3>().trace())) * 180.0 / M_PI;
  const double decades = std::max(std::log10(std::max(pos_std_m, 1e-9) / 0.01), std::log10(std::max(rot_std_deg, 1e-9) / 0.1));
  const double q = 100.0 - 50.0 * std::max(0.0, decades);
  return std::int8_t(std::clamp(int(std::lround(q)), 1, 100));
}

mav::Odometry toOdometry(const PoseEstimate& e, const OutputFrames& f, std::uint64_t t_us, std::uint8_t frame_id,
                         std::uint8_t reset_counter) {
  const Pose p = nedTBody(e.camera_T_model, f);
  const Eigen::Quaterniond q(p.rotation);
  mav::Odometry m;
  m.time_usec = t_us;
  m.x = float(p.translation.x()), m.y = float(p.translation.y()), m.z = float(p.translation.z());
  m.q[0] = float(q.w()), m.q[1] = float(q.x()), m.q[2] = float(q.y()), m.q[3] = float(q.z());
  m.vx = m.vy = m.vz = NAN;  // no velocity estimate: unknown, as the message defines
  m.rollspeed = m.pitchspeed = m.yawspeed = NAN;
  for (int i = 0; i < 21; ++i) m.pose_covariance[i] = e.covariance[i];
  m.velocity_covariance[0] = NAN;
  m.frame_id = frame_id;
  m.child_frame_id = mav::kMavFrameBodyFrd;
  m.reset_counter = reset_counter;
  m.estimator_type = mav::kEstimatorTypeVision;
  m.quality = e.quality;
  return m;
}

mav::VisionPositionEstimate toVisionPosition(const PoseEstimate& e, const OutputFrames& f, std::uint64_t t_us,
                                             std::uint8_t reset_counter) {
  const Pose p = nedTBody(e.camera_T_model, f);
  const Eigen::Matrix<double, 6, 1> v = outputVector(p);
  mav::VisionPositionEstimate m;
  m.usec = t_us;
  m.x = float(v[0]), m.y = float(v[1]), m.z = float(v[2]);
  m.roll = float(v[3]), m.pitch = float(v[4]), m.yaw = float(v[5]);
  for (int i = 0; i < 21; ++i) m.covariance[i] = e.covariance[i];
  m.reset_counter = reset_counter;
  return m;
}

}  // namespace mapfix::node
