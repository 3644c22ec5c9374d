#include "mapfix/geometry/level_frame.hpp"

namespace mapfix {

namespace {
struct UpAxisName {
  UpAxis axis;
  char sign;
  char letter;
};
constexpr UpAxisName kUpAxisNames[] = {{UpAxis::kPosX, '+', 'x'}, {UpAxis::kNegX, '-', 'x'},
                                       {UpAxis::kPosY, '+', 'y'}, {UpAxis::kNegY, '-', 'y'},
                                       {UpAxis::kPosZ, '+', 'z'}, {UpAxis::kNegZ, '-', 'z'}};
constexpr const char* kUpAxisStrings[] = {"+x", "-x", "+y", "-y", "+z", "-z"};

int axisIndex(UpAxis up) { return static_cast<int>(up) / 2; }
double axisSign(UpAxis up) { return static_cast<int>(up) % 2 == 0 ? 1.0 : -1.0; }
}  // namespace

Result<UpAxis> parseUpAxis(const char* text) {
  if (text == nullptr || text[0] == '\0' || text[1] == '\0' || text[2] != '\0') return Status::kParseError;
  for (const UpAxisName& n : kUpAxisNames) {
    if (text[0] == n.sign && text[1] == n.letter) return n.axis;
  }
  return Status::kParseError;
}

const char* upAxisString(UpAxis up) { return kUpAxisStrings[static_cast<int>(up)]; }

Eigen::Vector3d upVector(UpAxis up) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  v(axisIndex(up)) = axisSign(up);
  return v;
}

Eigen::Matrix3d levelRModel(UpAxis up) {
  const Eigen::Vector3d down = -upVector(up);
  const Eigen::Vector3d north = axisIndex(up) == 0 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
  Eigen::Matrix3d r;
  r.row(0) = north.transpose();
  r.row(1) = down.cross(north).transpose();
  r.row(2) = down.transpose();
  return r;
}

Eigen::Matrix3d cameraRFrd() {
  Eigen::Matrix3d r;
  // camera x = right = FRD y, camera y = down = FRD z, camera z = forward = FRD x.
  r << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  return r;
}

Eigen::Matrix3d cameraRLevel(const RollPitchYaw& ahrs) {
  return cameraRFrd() * rotationFromRollPitchYaw(ahrs);
}

RollPitchYaw ahrsFromCameraRLevel(const Eigen::Matrix3d& camera_R_level) {
  return rollPitchYawFromRotation(cameraRFrd().transpose() * camera_R_level);
}

Eigen::Matrix3d cameraRModel(const RollPitchYaw& ahrs, UpAxis up) {
  return cameraRLevel(ahrs) * levelRModel(up);
}

RollPitchYaw ahrsFromCameraRModel(const Eigen::Matrix3d& camera_R_model, UpAxis up) {
  return ahrsFromCameraRLevel(camera_R_model * levelRModel(up).transpose());
}

Eigen::Vector3d gravityDirectionInCamera(const Eigen::Matrix3d& camera_R_level) {
  return camera_R_level.col(2);  // camera_R_level * (0, 0, 1)
}

Eigen::Vector3d gravityDirectionInCamera(const Eigen::Matrix3d& camera_R_model, UpAxis up) {
  return -(camera_R_model * upVector(up));
}

}  // namespace mapfix
