#pragma once
// Turning image Vertical Line Features (core/image/line_features.hpp) into a localization query:
// one frame in level-perspective coordinates, or a yaw sweep merged by azimuth into a panorama
// (no pixel stitching: the AHRS attitude of each frame places its lines).
#include <cstdint>

#include <Eigen/Core>

#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/rotation.hpp"
#include "mapfix/image/line_features.hpp"
#include "mapfix/locate/locate_types.hpp"

namespace mapfix {

// camera_R_level of a level frame whose north is the camera's heading (yaw 0), from the gravity
// direction in the camera (need not be unit; must not be parallel to the optical axis).
Eigen::Matrix3d cameraRLevelFromGravity(const Eigen::Vector3d& gravity_camera);
// The same from AHRS angles, yaw dropped (single frames: the heading is what is searched for).
Eigen::Matrix3d cameraRLevelHeadingFree(const RollPitchYaw& ahrs);

// Appends the frame's vertical features at least min_length_px long; kCapacityExceeded when
// `out` filled up (what fits is kept).
[[nodiscard]] Status addFrameLines(Span<const LineFeature> features, const Camera& camera,
                                   const Eigen::Matrix3d& camera_R_level, std::uint16_t frame, ViewKind kind,
                                   double min_length_px, IVector<QueryLine>* out);

// Sweeps: lines seen in two overlapping frames are one (same class, azimuths within
// tolerance_rad, overlapping heights): the longer is kept. Then sorted by azimuth.
void mergeSweepLines(IVector<QueryLine>* lines, double tolerance_rad);

}  // namespace mapfix
