#pragma once
// An inverse-depth (1/z) buffer with the id of the nearest face per pixel, over memory the caller
// sizes at init. 1/z rather than z because it is affine in screen coordinates, so a triangle's
// value at a pixel is a plane evaluation, and 0 stands for "nothing here" (infinitely far).
// Triangles are clipped against the near plane in 3D before they are projected: nothing behind
// the camera is ever projected (seed 5.6.2).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"

namespace mapfix {

// Undistorted pinhole projection from the camera frame to buffer pixels (centres at integers).
struct BufferProjection {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Eigen::Vector2d project(const Eigen::Vector3d& p_camera) const {
    return {fx * p_camera.x() / p_camera.z() + cx, fy * p_camera.y() / p_camera.z() + cy};
  }
};

class DepthBuffer {
 public:
  struct ScreenVertex {
    double x, y, w;  // buffer pixel coordinates and 1/z
  };

  // Binds the buffer to width x height pixels of storage (each span at least that long).
  [[nodiscard]] Status bind(int width, int height, Span<float> inverse_depth, Span<std::uint32_t> face_ids);
  void clear();

  // Draws one triangle given in the camera frame; the part with z < near_m is cut off first.
  void drawTriangle(const Eigen::Vector3d p_camera[3], std::uint32_t face, const BufferProjection& projection,
                    double near_m);

  // Screen position and 1/z of a camera-frame point in front of the camera (z > 0).
  static ScreenVertex screenVertex(const Eigen::Vector3d& p_camera, const BufferProjection& projection);
  // A triangle already projected (all three vertices in front of the near plane).
  void fillTriangle(const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c, std::uint32_t face);

  int width() const { return width_; }
  int height() const { return height_; }
  float inverseDepth(int x, int y) const { return inverse_depth_[index(x, y)]; }
  std::uint32_t face(int x, int y) const { return face_ids_[index(x, y)]; }

 private:
  // Triangles whose bounding box holds at most this many pixel centres are filled pixel by pixel.
  static constexpr int kSmallBoxPixels = 24;
  std::size_t index(int x, int y) const { return std::size_t(y) * std::size_t(width_) + std::size_t(x); }
  void fillSmall(const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c, double area, int x_begin,
                 int x_end, int y_begin, int y_end, std::uint32_t face);
  void fillRow(int y, int x_begin, int x_end, const double plane[3], std::uint32_t face);

  int width_ = 0;
  int height_ = 0;
  float* inverse_depth_ = nullptr;
  std::uint32_t* face_ids_ = nullptr;
};

}  // namespace mapfix
