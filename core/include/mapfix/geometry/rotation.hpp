#pragma once
// Rotation parametrisations and their conversions (docs/CONVENTIONS.md has the formulas).
//
// The seed's elementary matrices (eq. 2.6-2.8) are FRAME rotations: frameRotX(a) maps coordinates
// in a frame into the frame turned by +a about x, so frameRotX(a) = expSO3(a e_x)^T. Both Euler
// sets below are products of them, exactly as the seed writes them:
//   roll-pitch-yaw (eq. 2.5, 2.9):   body_R_level  = Rx(roll) Ry(pitch) Rz(yaw)   (ZYX aerospace)
//   omega-phi-kappa (eq. 2.11, 2.12): camera_R_model = Rz(kappa) Ry(phi) Rx(omega)
// Quaternions are Eigen::Quaterniond, component order (w, x, y, z), scalar FIRST, and
// q.toRotationMatrix() is the same matrix as the rotation it is converted from. Rotation vectors
// are axis * angle (ViSP's theta-u), R = expSO3(v).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mapfix {

Eigen::Matrix3d frameRotX(double angle_rad);
Eigen::Matrix3d frameRotY(double angle_rad);
Eigen::Matrix3d frameRotZ(double angle_rad);

struct RollPitchYaw {
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
};

struct OmegaPhiKappa {
  double omega_rad = 0, phi_rad = 0, kappa_rad = 0;
};

// Rx(roll) Ry(pitch) Rz(yaw): maps level (NED) coordinates into body (FRD) coordinates.
Eigen::Matrix3d rotationFromRollPitchYaw(const RollPitchYaw& rpy);
// Inverse with pitch in [-pi/2, pi/2], roll and yaw in (-pi, pi]. Yaw comes from the first row;
// roll is then solved from the de-yawed matrix, so the matrix round-trips to machine precision
// even at gimbal lock (pitch = +-90 deg, a nadir camera), where only roll -+ yaw is defined.
RollPitchYaw rollPitchYawFromRotation(const Eigen::Matrix3d& body_R_level);

// Rz(kappa) Ry(phi) Rx(omega).
Eigen::Matrix3d rotationFromOmegaPhiKappa(const OmegaPhiKappa& opk);
// Inverse with phi in [-pi/2, pi/2]; round-trips the matrix at gimbal lock like the above.
OmegaPhiKappa omegaPhiKappaFromRotation(const Eigen::Matrix3d& r);

// Unit quaternion with w >= 0 (the sign is a double cover; w >= 0 makes the choice unique).
Eigen::Quaterniond quaternionFromRotation(const Eigen::Matrix3d& r);
Eigen::Matrix3d rotationFromQuaternion(const Eigen::Quaterniond& q);
// Explicit component orders for interfaces that serialise quaternions (MAVLink and PX4 are
// w, x, y, z; the seed's eq. A.1 is x, y, z, w).
Eigen::Vector4d quaternionToWxyz(const Eigen::Quaterniond& q);
Eigen::Quaterniond quaternionFromWxyz(const Eigen::Vector4d& wxyz);
Eigen::Vector4d quaternionToXyzw(const Eigen::Quaterniond& q);
Eigen::Quaterniond quaternionFromXyzw(const Eigen::Vector4d& xyzw);

// Attitude quaternion of roll-pitch-yaw as autopilots exchange it (MAVLink ATTITUDE_QUATERNION,
// PX4, and the seed's eq. A.4): the rotation taking body (FRD) vectors into the level frame, so
// attitudeQuaternion(rpy).toRotationMatrix() = rotationFromRollPitchYaw(rpy)^T. (The seed's eq.
// A.6 writes the transpose of that matrix, body_R_level, from the same q.)
Eigen::Quaterniond attitudeQuaternion(const RollPitchYaw& rpy);
RollPitchYaw rollPitchYawFromAttitudeQuaternion(const Eigen::Quaterniond& level_q_body);

// Rotation vector <-> quaternion without going through a matrix (exact near 0 and near pi).
Eigen::Quaterniond quaternionFromRotationVector(const Eigen::Vector3d& v);
Eigen::Vector3d rotationVectorFromQuaternion(const Eigen::Quaterniond& q);

// Angle of the rotation a^T b (radians, in [0, pi]).
double angleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

}  // namespace mapfix
