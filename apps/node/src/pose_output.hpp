#pragma once
// A camera pose in the model frame -> what the autopilot reads: the body (FRD) pose in the local
// NED (or FRD) frame, as ODOMETRY or VISION_POSITION_ESTIMATE. The camera-to-body mounting is
// configuration: a forward-looking camera (z forward, x right, y down) on an FRD body, then the
// configured roll/pitch/yaw (ZYX) and lever arm.
#include <string>

#include <Eigen/Core>

#include "mapfix/geometry/pose.hpp"
#include "mapfix/hal/mavlink_messages.hpp"
#include "pose_source.hpp"

namespace mapfix::node {

struct OutputFrames {
  Pose body_T_camera;        // camera frame -> body FRD
  Eigen::Matrix3d ned_R_model = Eigen::Matrix3d::Identity();
};

// mounting rpy (deg) and lever arm (m, body frame); model up axis "-z" (model is NED-like) or
// "+z" (ENU). false for another up axis.
bool makeOutputFrames(const double rpy_deg[3], const double lever_arm_m[3], const std::string& model_up,
                      OutputFrames* out);
// ned_T_body from a camera_T_model estimate.
Pose nedTBody(const PoseEstimate& estimate, const OutputFrames& frames);
mav::Odometry toOdometry(const PoseEstimate& e, const OutputFrames& f, std::uint64_t t_us, std::uint8_t frame_id,
                         std::uint8_t reset_counter);
mav::VisionPositionEstimate toVisionPosition(const PoseEstimate& e, const OutputFrames& f, std::uint64_t t_us,
                                             std::uint8_t reset_counter);

}  // namespace mapfix::node
