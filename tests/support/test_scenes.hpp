#pragma once
// Small scenes, cameras and poses that several io test areas build the same way (io tests only:
// it needs mapfix_io).
#include <cstdint>
#include <string>

#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/io/scene_data.hpp"
#include "mapfix/track/tracker.hpp"
#include "alloc_counter.hpp"
#include "mapfix_test.hpp"

namespace mapfix::test {

// A 640x480 pinhole camera with its principal point at the image centre (pixel centres at integers).
inline Intrinsics pinhole640(double focal_px) {
  Intrinsics k;
  k.fx = k.fy = focal_px;
  k.cx = 319.5;
  k.cy = 239.5;
  k.width = 640;
  k.height = 480;
  return k;
}

// An axis-aligned box between lo and hi, faces counter-clockwise seen from outside.
inline void addBox(io::SceneBuilder* b, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                   const std::string& name) {
  std::uint32_t v[8];
  for (int i = 0; i < 8; ++i) {
    v[i] = b->addVertex({(i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z()});
  }
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    io::LoadError e;
    REQUIRE(b->addPolygon({v[f[0]], v[f[1]], v[f[2]], v[f[3]]}, name, io::SourceRef{"test", 0}, &e));
  }
}

// The builder's scene with +z as the model's up axis.
inline io::SceneData finishZUp(io::SceneBuilder* b) {
  io::SceneOptions options;
  options.up = Eigen::Vector3d::UnitZ();
  return b->finish(options);
}

// camera_T_model of a camera at centre looking at target, image x level (z up), y down.
inline Pose lookAtZUp(const Eigen::Vector3d& centre, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - centre).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Matrix3d model_R_camera;
  model_R_camera << x, z.cross(x), z;
  return Pose(model_R_camera, centre).inverse();
}

// One tracker step on a rendered frame at 30 fps timing; returns the heap allocations track() made.
inline std::size_t trackCounted(Tracker* tracker, const std::uint8_t* image, int width, int height, int frame,
                                TrackOutput* out) {
  TrackInput in;
  in.image = ConstImageU8(image, width, height);
  in.t_us = std::int64_t(frame) * 33333;
  std::size_t allocations = 0;
  {
    AllocationScope scope;
    REQUIRE(ok(tracker->track(in, out)));
    allocations = scope.count();
  }
  return allocations;
}

}  // namespace mapfix::test
