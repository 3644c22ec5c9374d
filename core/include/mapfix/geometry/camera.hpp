#pragma once
// Pinhole camera with Brown distortion (radial k1..k3, tangential p1, p2; seed eq. 2.16-2.19
// written in normalized coordinates as OpenCV and ViSP's "distortion from undistorted" do).
// Computer-vision convention: camera x right, y down, z forward; pixel (u, v) with u along x.
#include <Eigen/Core>

namespace mapfix {

struct Distortion {
  double k1 = 0, k2 = 0, k3 = 0;  // radial
  double p1 = 0, p2 = 0;          // tangential
  bool isZero() const { return k1 == 0 && k2 == 0 && k3 == 0 && p1 == 0 && p2 == 0; }
};

// The Brown model on normalized coordinates and its Jacobian d distorted / d undistorted; the
// one implementation Camera and the resections' projection share.
Eigen::Vector2d distortNormalized(const Distortion& d, const Eigen::Vector2d& undistorted);
Eigen::Matrix2d distortionJacobian(const Distortion& d, const Eigen::Vector2d& undistorted);

struct Intrinsics {
  double fx = 0, fy = 0;  // focal lengths in pixels
  double cx = 0, cy = 0;  // principal point in pixels
  Distortion distortion;
  int width = 0, height = 0;  // image size in pixels

  bool isValid() const;  // positive focals, finite values, a non-empty image
};

class Camera {
 public:
  Camera() = default;
  explicit Camera(const Intrinsics& k);
  const Intrinsics& intrinsics() const { return k_; }
  // Radial distortion r (1 + k1 r^2 + k2 r^4 + k3 r^6) stops increasing at some undistorted
  // radius for strong barrel lenses; beyond it the model folds points back into the image. This is
  // the square of that radius (normalized units, +inf when it keeps increasing to r = 10).
  double maxRadiusSquared() const { return max_r2_; }

  // Normalized (x/z, y/z) <-> distorted normalized coordinates.
  Eigen::Vector2d distort(const Eigen::Vector2d& undistorted) const;
  // Iterative inverse (fixed point then Newton polish); converges to < 1e-3 px over the image
  // for the distortions real lenses have. Returns false if it did not converge.
  bool undistort(const Eigen::Vector2d& distorted, Eigen::Vector2d* undistorted) const;

  Eigen::Vector2d normalizedToPixel(const Eigen::Vector2d& n) const;   // distorts
  Eigen::Vector2d pixelToNormalized(const Eigen::Vector2d& uv) const;  // undistorts (best effort)
  // The same camera without its distortion: what residuals in undistorted pixels project with.
  Intrinsics pinhole() const;
  // Where pinhole() sees what this camera images at uv (undistorted pixels, best effort).
  Eigen::Vector2d undistortedPixel(const Eigen::Vector2d& uv) const;

  // Project a point in the camera frame; false when it is not in front of the camera (z <= min_z)
  // or lies beyond maxRadiusSquared(), where the distortion model is not one-to-one.
  bool project(const Eigen::Vector3d& p_camera, Eigen::Vector2d* uv, double min_z = 1e-9) const;
  // The ray (z = 1) through a pixel.
  Eigen::Vector3d unproject(const Eigen::Vector2d& uv) const;

 private:
  Intrinsics k_;
  double max_r2_ = 1e300;
};

}  // namespace mapfix
