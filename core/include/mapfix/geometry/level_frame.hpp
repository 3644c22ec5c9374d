#pragma once
// The local-level (North-East-Down) frame of a model, and the AHRS attitude convention the
// tracker exchanges with the autopilot.
//
// A model states its up axis (--up +y for Castle-simu). Its level frame is
//   down  = -up,
//   north = the first model axis that is not the up axis (x, else y),
//   east  = down x north,
// so a NED model (up = -z) has level_R_model = I. The AHRS angles are ZYX Euler angles (roll,
// pitch, yaw; seed eq. 2.5-2.9) of the camera's forward-right-down (FRD) frame with respect to
// the level frame: forward = optical axis = camera z, right = camera x, down = camera y.
// A level camera looking north has roll = pitch = yaw = 0.
#include <Eigen/Core>
#include <cstdint>

#include "mapfix/base/status.hpp"
#include "mapfix/geometry/rotation.hpp"

namespace mapfix {

enum class UpAxis : std::uint8_t { kPosX, kNegX, kPosY, kNegY, kPosZ, kNegZ };

// Exactly one of "+x" "-x" "+y" "-y" "+z" "-z" (a NUL-terminated string; nullptr is rejected).
Result<UpAxis> parseUpAxis(const char* text);
const char* upAxisString(UpAxis up);
// Unit up direction in model coordinates.
Eigen::Vector3d upVector(UpAxis up);

// Rows are north, east, down in model coordinates: p_level = level_R_model * p_model.
Eigen::Matrix3d levelRModel(UpAxis up);

// Constant permutation from FRD coordinates to camera (right, down, forward) coordinates.
Eigen::Matrix3d cameraRFrd();

// camera_R_level = cameraRFrd() * Rx(roll) Ry(pitch) Rz(yaw).
Eigen::Matrix3d cameraRLevel(const RollPitchYaw& ahrs);
RollPitchYaw ahrsFromCameraRLevel(const Eigen::Matrix3d& camera_R_level);

// camera_R_model = camera_R_level(ahrs) * level_R_model(up), and back.
Eigen::Matrix3d cameraRModel(const RollPitchYaw& ahrs, UpAxis up);
RollPitchYaw ahrsFromCameraRModel(const Eigen::Matrix3d& camera_R_model, UpAxis up);

// Unit direction of gravity (level "down") in camera coordinates.
Eigen::Vector3d gravityDirectionInCamera(const Eigen::Matrix3d& camera_R_level);
Eigen::Vector3d gravityDirectionInCamera(const Eigen::Matrix3d& camera_R_model, UpAxis up);

}  // namespace mapfix
