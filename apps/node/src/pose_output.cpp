#include "pose_output.hpp"

#include <cmath>

#include <Eigen/Geometry>

namespace mapfix::node {

namespace {
Eigen::Matrix3d rotationZyx(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}
}  // namespace

bool makeOutputFrames(const double rpy_deg[3], const double lever_arm_m[3], const std::string& model_up,
                      OutputFrames* out) {
  const double d2r = M_PI / 180.0;
  Eigen::Matrix3d body_R_cam0;  // camera x right -> body y, y down -> body z, z forward -> body x
  body_R_cam0 << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  out->body_T_camera.rotation = rotationZyx(rpy_deg[0] * d2r, rpy_deg[1] * d2r, rpy_deg[2] * d2r) * body_R_cam0;
  out->body_T_camera.translation = Eigen::Vector3d(lever_arm_m[0], lever_arm_m[1], lever_arm_m[2]);
  if (model_up == "-z") {
    out->ned_R_model = Eigen::Matrix3d::Identity();
  } else if (model_up == "+z") {
    out->ned_R_model << 0, 1, 0, 1, 0, 0, 0, 0, -1;  // ENU -> NED
  } else {
    return false;
  }
  return true;
}

Pose nedTBody(const PoseEstimate& e, const OutputFrames& f) {
  const Pose model_T_body = e.camera_T_model.inverse() * f.body_T_camera.inverse();
  return Pose(f.ned_R_model * model_T_body.rotation, f.ned_R_model * model_T_body.translation);
}

mav::Odometry toOdometry(const PoseEstimate& e, const OutputFrames& f, std::uint64_t t_us, std::uint8_t frame_id,
                         std::uint8_t reset_counter) {
  const Pose p = nedTBody(e, f);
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
  const Pose p = nedTBody(e, f);
  const Eigen::Matrix3d& r = p.rotation;
  mav::VisionPositionEstimate m;
  m.usec = t_us;
  m.x = float(p.translation.x()), m.y = float(p.translation.y()), m.z = float(p.translation.z());
  m.roll = float(std::atan2(r(2, 1), r(2, 2)));
  m.pitch = float(-std::asin(std::fmax(-1.0, std::fmin(1.0, r(2, 0)))));
  m.yaw = float(std::atan2(r(1, 0), r(0, 0)));
  for (int i = 0; i < 21; ++i) m.covariance[i] = e.covariance[i];
  m.reset_counter = reset_counter;
  return m;
}

}  // namespace mapfix::node
