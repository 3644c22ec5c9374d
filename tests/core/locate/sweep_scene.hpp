#pragma once
// A yaw sweep for the localizer's tests: a room's vertical edges (z up) seen from one spot in 8
// frames 45 deg apart, each frame's AHRS roll/pitch off by ~1 deg per axis and its yaw difference by
// yaw_noise_deg (the sweep's yaw offset unknown), corners observed with 0.5 px noise. f = 400 px,
// 640 x 480. ahrs_noise_deg and corner_noise_px scale the roll/pitch and corner noise (the defaults:
// the draws above, bit for bit) for sweeps that fit far better than the localizer's 1 px sigma.
#include <cmath>
#include <random>
#include <vector>

#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/locate/locate_types.hpp"

namespace mapfix::test {

constexpr double kSweepDeg = 3.14159265358979323846 / 180.0;

struct SweepEdge {
  Eigen::Vector3d top, bottom;  // model points
  VlfSide side = VlfSide::kLeft;
};

struct SweepCorner {
  std::uint32_t frame = 0, edge = 0;
  bool top = true;
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
};

struct SweepScene {
  Camera camera;
  Eigen::Vector3d centre = Eigen::Vector3d(0.4, -0.3, 1.5);
  std::vector<SweepEdge> edges;
  std::vector<Pose> truth;
  std::vector<QueryFrame> frames;    // camera_R_level from each frame's AHRS
  std::vector<SweepCorner> corners;  // every edge end inside a frame
};

inline Intrinsics sweepIntrinsics() {
  Intrinsics k;
  k.fx = k.fy = 400.0;
  k.cx = 319.5;
  k.cy = 239.5;
  k.width = 640;
  k.height = 480;
  return k;
}

// 16 edges, floor to 2.8 m, 3-5 m around the centre.
inline SweepScene makeSweepScene(unsigned seed, double yaw_noise_deg = 1.0, double ahrs_noise_deg = 1.0,
                                 double corner_noise_px = 0.5) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  SweepScene s;
  s.camera = Camera(sweepIntrinsics());
  for (int i = 0; i < 16; ++i) {
    const double a = 2.0 * 3.14159265358979323846 * (i + 0.3 * u(rng)) / 16.0, r = 3.0 + 2.0 * u(rng);
    const Eigen::Vector3d foot(s.centre.x() + r * std::cos(a), s.centre.y() + r * std::sin(a), 0.0);
    s.edges.push_back(SweepEdge{foot + Eigen::Vector3d(0, 0, 2.8), foot, VlfSide(i % 2)});
  }
  const double yaw0 = 2.0 * 3.14159265358979323846 * u(rng), offset = 1.1;
  for (std::uint32_t f = 0; f < 8; ++f) {
    const RollPitchYaw truth{2.0 * kSweepDeg * n(rng), 4.0 * kSweepDeg * n(rng), yaw0 + f * 45.0 * kSweepDeg};
    const Eigen::Matrix3d r = cameraRModel(truth, UpAxis::kPosZ);
    s.truth.push_back(Pose(r, -(r * s.centre)));
    const double ahrs_rad = ahrs_noise_deg * kSweepDeg;
    const RollPitchYaw ahrs{truth.roll_rad + ahrs_rad * n(rng), truth.pitch_rad + ahrs_rad * n(rng),
                            truth.yaw_rad + offset + yaw_noise_deg * kSweepDeg * n(rng)};
    QueryFrame frame;
    frame.camera_R_level = cameraRLevel(ahrs);
    s.frames.push_back(frame);
    for (std::uint32_t e = 0; e < s.edges.size(); ++e) {
      for (const bool top : {true, false}) {
        Eigen::Vector2d uv;
        if (!s.camera.project(s.truth.back().apply(top ? s.edges[e].top : s.edges[e].bottom), &uv, 0.1)) continue;
        if (uv.x() < 0 || uv.y() < 0 || uv.x() > 639 || uv.y() > 479) continue;
        // Two statements: the order in which a constructor's arguments are evaluated is unspecified
        // (GCC draws these two in opposite orders on x86 and aarch64).
        const double noise_x = n(rng);
        const double noise_y = n(rng);
        s.corners.push_back(SweepCorner{f, e, top, uv + corner_noise_px * Eigen::Vector2d(noise_x, noise_y)});
      }
    }
  }
  return s;
}

// The part of the model edge a to b inside frame f's image (distorted pixels): the first and last of
// 41 points along it; false when fewer than 10 are inside (a quarter of the edge).
inline bool sweepImageSegment(const SweepScene& s, std::uint32_t f, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                              Eigen::Vector2d uv[2]) {
  int inside = 0;
  for (int k = 0; k <= 40; ++k) {
    Eigen::Vector2d p;
    if (!s.camera.project(s.truth[f].apply(a + k / 40.0 * (b - a)), &p, 0.1) || p.x() < 0 || p.x() > 639 ||
        p.y() < 0 || p.y() > 479)
      continue;
    uv[inside == 0 ? 0 : 1] = p;
    ++inside;
  }
  return inside >= 10;
}

// Horizontal structure along the model's x and y axes: the floor and ceiling edges (z 0 and 2.8 m)
// of four walls at x, y = centre +- 4 m, 8 m long, and furniture tops at 0.9 m, 1.5 m to either side
// of the centre, 1-3.9 m ahead and behind (a frame that faces a wall sees the wall's own edges at a
// vanishing point at infinity, which does not move with the pitch; edges running away from it do).
struct SweepWallEdge {
  Eigen::Vector3d a, b, direction;
};

inline std::vector<SweepWallEdge> sweepWallEdges(const SweepScene& s) {
  std::vector<SweepWallEdge> edges;
  for (const double z : {0.0, 2.8}) {
    for (int wall = 0; wall < 4; ++wall) {
      const double offset = wall < 2 ? 4.0 : -4.0;
      const bool along_x = wall % 2 == 0;  // the walls y = +-4 run along x, x = +-4 along y
      const Eigen::Vector3d dir = along_x ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
      const Eigen::Vector3d mid =
          Eigen::Vector3d(s.centre.x(), s.centre.y(), z) + offset * (along_x ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX());
      edges.push_back(SweepWallEdge{mid - 4.0 * dir, mid + 4.0 * dir, dir});
      if (z > 0.0) continue;
      // furniture tops (z 0.9 m), 1.5 m to the side, from 1 to 3.9 m ahead and behind
      const Eigen::Vector3d side = Eigen::Vector3d(s.centre.x(), s.centre.y(), 0.9) +
                                   (offset * 0.375) * (along_x ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX());
      edges.push_back(SweepWallEdge{side + 1.0 * dir, side + 3.9 * dir, dir});
      edges.push_back(SweepWallEdge{side - 3.9 * dir, side - 1.0 * dir, dir});
    }
  }
  return edges;
}

// Rotation (deg) and camera-centre (m) errors of the worst frame.
struct FrameErrors {
  double position_m = 0.0, rotation_deg = 0.0;
  void add(const Pose& estimate, const Pose& truth) {
    const Eigen::Vector3d c_estimate = -(estimate.rotation.transpose() * estimate.translation);
    const Eigen::Vector3d c_truth = -(truth.rotation.transpose() * truth.translation);
    position_m = std::max(position_m, (c_estimate - c_truth).norm());
    const Eigen::Matrix3d d = estimate.rotation * truth.rotation.transpose();
    const double c = std::min(1.0, std::max(-1.0, 0.5 * (d.trace() - 1.0)));
    rotation_deg = std::max(rotation_deg, std::acos(c) / kSweepDeg);
  }
};

}  // namespace mapfix::test
