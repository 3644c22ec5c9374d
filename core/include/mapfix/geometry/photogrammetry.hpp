#pragma once
// The seed's photogrammetric camera convention (section 2.3-2.4) and converters to the
// computer-vision one used everywhere else (camera.hpp, pose.hpp). Algorithms never mix the two:
// data in the photogrammetric form is converted at the boundary.
//
// Photogrammetric camera frame: x right, y UP, z toward the photographer (the optical axis points
// along -z); an image point is (x_p, y_p, -f) in sensor units (mm, say). Exterior orientation:
// perspective centre (Xc, Yc, Zc) in the model and omega-phi-kappa with photo_R_model =
// Rz(kappa) Ry(phi) Rx(omega) (eq. 2.11). Image measurements (column c, row r, pixels) relate to
// the sensor plane by eq. 2.10: x_p = (c - ox) sx, y_p = -(r - oy) sy.
#include <Eigen/Core>

#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/geometry/rotation.hpp"

namespace mapfix {

// camera (x right, y down, z forward) -> photogrammetric camera: diag(1, -1, -1), its own inverse.
Eigen::Matrix3d photoRCamera();

struct ExteriorOrientation {
  Eigen::Vector3d centre_model = Eigen::Vector3d::Zero();  // (Xc, Yc, Zc)
  OmegaPhiKappa angles;                                    // photo_R_model = Rz Ry Rx
};

Pose cameraTModelFromExterior(const ExteriorOrientation& eo);
ExteriorOrientation exteriorFromCameraTModel(const Pose& camera_T_model);

// Interior orientation in sensor units: focal length f, pixel pitch (sx, sy), principal point
// (ox, oy) in pixels, and the seed's Brown coefficients of eq. 2.19 in sensor units (k1 per
// unit^2, p1 per unit, ...), applied to the ideal (undistorted) sensor coordinates.
struct InteriorOrientation {
  double f = 0, sx = 0, sy = 0;
  double ox_px = 0, oy_px = 0;
  double k1 = 0, k2 = 0, k3 = 0, p1 = 0, p2 = 0;
};

// Eq. 2.10 and its inverse.
Eigen::Vector2d sensorFromPixel(const InteriorOrientation& io, const Eigen::Vector2d& col_row);
Eigen::Vector2d pixelFromSensor(const InteriorOrientation& io, const Eigen::Vector2d& xy_sensor);

// The equivalent computer-vision intrinsics: fx = f/sx, fy = f/sy, (cx, cy) = (ox, oy) and the
// distortion in normalized units. Eq. 2.19 names the tangential terms the other way round from
// OpenCV and measures y upward, so p1_cv = -p2 f and p2_cv = p1 f; k_i scale by f^(2i).
Intrinsics intrinsicsFromInterior(const InteriorOrientation& io, int width, int height);

// Collinearity equations (eq. 2.15, with eq. 2.18's distortion): sensor coordinates of a model
// point; false when the point is behind the camera.
bool collinearityProject(const ExteriorOrientation& eo, const InteriorOrientation& io,
                         const Eigen::Vector3d& p_model, Eigen::Vector2d* xy_sensor);

// Eq. 2.19: distortion (dx, dy) at ideal sensor coordinates (x, y) relative to the principal point.
Eigen::Vector2d seedDistortion(const InteriorOrientation& io, const Eigen::Vector2d& xy);

// Eq. 6.2 read correctly (ENGINEERING.md section 6: x' multiplies the WHOLE bracket), with the
// zero-distortion radius r0: d = xy * (k1 (r^2 - r0^2) + k2 (r^4 - r0^4) + k3 (r^6 - r0^6)).
Eigen::Vector2d radialDistortionZeroRadius(const Eigen::Vector2d& xy, double k1, double k2, double k3,
                                           double r0);

}  // namespace mapfix
