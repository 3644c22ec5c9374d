#pragma once
// A camera pose in the model frame -> what the autopilot reads: the body (FRD) pose in the local
// NED frame, as ODOMETRY or VISION_POSITION_ESTIMATE. The local NED frame is the model's level
// frame (geometry/level_frame.hpp: down = -up, north = the first model axis that is not the up
// axis), with its origin at the model origin, which sits at the configured geodetic origin. The
// camera-to-body mounting is configuration: a forward-looking camera (z forward, x right, y down)
// on an FRD body, then the configured roll/pitch/yaw (ZYX) and lever arm.
#include <cstdint>

#include <Eigen/Core>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/hal/mavlink_messages.hpp"
#include "pose_source.hpp"

namespace mapfix::node {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct OutputFrames {
  Pose body_T_camera;  // camera frame -> body FRD
  Eigen::Matrix3d ned_R_model = Eigen::Matrix3d::Identity();
};

// mounting rpy (deg) and lever arm (m, body frame); the model's up axis.
OutputFrames makeOutputFrames(const double rpy_deg[3], const double lever_arm_m[3], UpAxis model_up);
// ned_T_body from a camera_T_model estimate.
Pose nedTBody(const Pose& camera_T_model, const OutputFrames& frames);
// The camera's attitude in the level (NED) frame from the autopilot's body attitude and the mounting.
Eigen::Matrix3d levelRCameraFromAutopilot(const AutopilotState& autopilot, const OutputFrames& frames);

// The tracker's covariance ([e_rot, e_trans] of camera_T_model, fuse/aid_sources.hpp) as MAVLink's
// pose covariance: upper triangle, row-major, of the 6x6 over (x, y, z in NED, m; roll, pitch, yaw
// of ned_T_body, rad), by first-order propagation.
void outputCovariance(const Matrix6d& tracker_covariance, const Pose& camera_T_model, const OutputFrames& frames,
                      float out[21]);
// ODOMETRY quality (1 worst .. 100 best) from the position and rotation standard deviations:
// 100 at 1 cm / 0.1 degree or better, falling by 50 per decade of the worse of the two.
std::int8_t qualityFromCovariance(const Matrix6d& tracker_covariance);

mav::Odometry toOdometry(const PoseEstimate& e, const OutputFrames& f, std::uint64_t t_us, std::uint8_t frame_id,
                         std::uint8_t reset_counter);
mav::VisionPositionEstimate toVisionPosition(const PoseEstimate& e, const OutputFrames& f, std::uint64_t t_us,
                                             std::uint8_t reset_counter);

}  // namespace mapfix::node
