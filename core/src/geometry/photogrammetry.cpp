#include "mapfix/geometry/photogrammetry.hpp"

namespace mapfix {

Eigen::Matrix3d photoRCamera() { return Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal(); }

Pose cameraTModelFromExterior(const ExteriorOrientation& eo) {
  const Eigen::Matrix3d camera_R_model = photoRCamera() * rotationFromOmegaPhiKappa(eo.angles);
  return Pose(camera_R_model, -camera_R_model * eo.centre_model);
}

ExteriorOrientation exteriorFromCameraTModel(const Pose& camera_T_model) {
  ExteriorOrientation eo;
  eo.centre_model = camera_T_model.originOfInverse();
  eo.angles = omegaPhiKappaFromRotation(photoRCamera() * camera_T_model.rotation);
  return eo;
}

Eigen::Vector2d sensorFromPixel(const InteriorOrientation& io, const Eigen::Vector2d& cr) {
  return {(cr.x() - io.ox_px) * io.sx, -(cr.y() - io.oy_px) * io.sy};
}

Eigen::Vector2d pixelFromSensor(const InteriorOrientation& io, const Eigen::Vector2d& xy) {
  return {xy.x() / io.sx + io.ox_px, -xy.y() / io.sy + io.oy_px};
}

Intrinsics intrinsicsFromInterior(const InteriorOrientation& io, int width, int height) {
  Intrinsics k;
  k.fx = io.f / io.sx;
  k.fy = io.f / io.sy;
  k.cx = io.ox_px;
  k.cy = io.oy_px;
  const double f2 = io.f * io.f;
  k.distortion.k1 = io.k1 * f2;
  k.distortion.k2 = io.k2 * f2 * f2;
  k.distortion.k3 = io.k3 * f2 * f2 * f2;
  k.distortion.p1 = -io.p2 * io.f;
  k.distortion.p2 = io.p1 * io.f;
  k.width = width;
  k.height = height;
  return k;
}

bool collinearityProject(const ExteriorOrientation& eo, const InteriorOrientation& io,
                         const Eigen::Vector3d& p_model, Eigen::Vector2d* xy_sensor) {
  const Eigen::Vector3d q = rotationFromOmegaPhiKappa(eo.angles) * (p_model - eo.centre_model);
  if (!(q.z() < 0.0)) return false;  // in front of the camera is -z in this convention
  const Eigen::Vector2d ideal(-io.f * q.x() / q.z(), -io.f * q.y() / q.z());
  *xy_sensor = ideal + seedDistortion(io, ideal);
  return true;
}

Eigen::Vector2d seedDistortion(const InteriorOrientation& io, const Eigen::Vector2d& xy) {
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = r2 * (io.k1 + r2 * (io.k2 + r2 * io.k3));
  return {x * radial + io.p1 * (r2 + 2.0 * x * x) + 2.0 * io.p2 * x * y,
          y * radial + io.p2 * (r2 + 2.0 * y * y) + 2.0 * io.p1 * x * y};
}

Eigen::Vector2d radialDistortionZeroRadius(const Eigen::Vector2d& xy, double k1, double k2, double k3,
                                           double r0) {
  const double r2 = xy.squaredNorm(), r02 = r0 * r0;
  const double bracket = k1 * (r2 - r02) + k2 * (r2 * r2 - r02 * r02) + k3 * (r2 * r2 * r2 - r02 * r02 * r02);
  return bracket * xy;
}

}  // namespace mapfix
