#pragma once
// Synthetic scenes for the resection tests: a building block (the seed's outdoor case, scaled),
// cameras looking at it from random directions, exact and noisy observations.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/line3.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix/resection/l2l.hpp"
#include "mapfix/resection/p2l.hpp"
#include "mapfix/resection/p2p.hpp"

namespace rtest {

constexpr double kPi = 3.14159265358979323846;

// Castle-simu's camera (px = py = 700, 640 x 480), optionally with a barrel distortion.
inline mapfix::Intrinsics intrinsics(bool distorted = false) {
  mapfix::Intrinsics k;
  k.fx = k.fy = 700.0;
  k.cx = 320.0;
  k.cy = 240.0;
  k.width = 640;
  k.height = 480;
  if (distorted) {
    k.distortion.k1 = -0.12;
    k.distortion.k2 = 0.03;
    k.distortion.k3 = -0.004;
    k.distortion.p1 = 1e-4;
    k.distortion.p2 = -2e-4;
  }
  return k;
}

// A camera at distance_m from the target, looking at it, from a random direction above the horizon.
inline mapfix::Pose lookAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& target, double roll) {
  const Eigen::Vector3d z = (target - centre).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d model_R_camera;
  model_R_camera << x, y, z;
  const Eigen::Matrix3d r = mapfix::expSO3(Eigen::Vector3d(0, 0, roll)) * model_R_camera.transpose();
  return mapfix::Pose(r, -r * centre);
}

inline mapfix::Pose randomPose(std::mt19937& rng, const Eigen::Vector3d& target, double distance_m) {
  std::uniform_real_distribution<double> az(0.0, 2.0 * kPi), el(0.1, 0.9), roll(-0.3, 0.3), d(0.8, 1.2);
  const double a = az(rng), e = el(rng);
  const Eigen::Vector3d dir(std::cos(a) * std::cos(e), std::sin(a) * std::cos(e), std::sin(e));
  return lookAt(target + distance_m * d(rng) * dir, target, roll(rng));
}

// For line scenes: a camera in the plane of two model lines sees both on one image line, which
// leaves the pose (nearly) undetermined from those lines; keep the camera 2 m off the block's
// roof and ground planes so every random scene is well posed.
inline mapfix::Pose randomLinePose(std::mt19937& rng, const Eigen::Vector3d& target, double distance_m,
                                   double roof_z, double margin_m = 2.0) {
  for (;;) {
    const mapfix::Pose p = randomPose(rng, target, distance_m);
    const double z = p.originOfInverse().z();
    if (std::abs(z - roof_z) > margin_m && z > margin_m) return p;
  }
}

inline mapfix::Pose perturb(const mapfix::Pose& p, std::mt19937& rng, double sigma_t, double sigma_r) {
  std::normal_distribution<double> n(0.0, 1.0);
  mapfix::Vector6d delta;
  for (int i = 0; i < 6; ++i) delta[i] = n(rng) * (i < 3 ? sigma_t : sigma_r);
  return mapfix::retract(p, delta);
}

inline Eigen::Vector2d noise2(std::mt19937& rng, double sigma) {
  std::normal_distribution<double> n(0.0, sigma);
  return {n(rng), n(rng)};
}

// A 10 x 6 x 8 m block with its corner at the origin, z up.
struct Block {
  static constexpr double kX = 10.0, kY = 6.0, kZ = 8.0;
  static Eigen::Vector3d centre() { return {kX / 2, kY / 2, kZ / 2}; }
  static std::vector<Eigen::Vector3d> corners() {
    std::vector<Eigen::Vector3d> c;
    for (int i = 0; i < 8; ++i) c.emplace_back((i & 1) * kX, ((i >> 1) & 1) * kY, ((i >> 2) & 1) * kZ);
    return c;
  }
  // The seed's tracker matches two horizontal and two vertical lines; more edges for P2L tests.
  static std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> edges(int count) {
    const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> all = {
        {{0, 0, kZ}, {kX, 0, kZ}},     {{kX, 0, kZ}, {kX, kY, kZ}}, {{0, 0, 0}, {0, 0, kZ}},
        {{kX, 0, 0}, {kX, 0, kZ}},     {{kX, kY, 0}, {kX, kY, kZ}}, {{0, kY, kZ}, {kX, kY, kZ}},
        {{0, 0, kZ}, {0, kY, kZ}},     {{0, kY, 0}, {0, kY, kZ}},   {{0, 0, 0}, {kX, 0, 0}},
        {{kX, 0, 0}, {kX, kY, 0}},     {{0, 0, 0}, {0, kY, 0}},     {{0, kY, 0}, {kX, kY, 0}}};
    return std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>(all.begin(), all.begin() + count);
  }
};

inline Eigen::Vector2d project(const mapfix::Camera& cam, const mapfix::Pose& pose, const Eigen::Vector3d& p) {
  Eigen::Vector2d uv(0, 0);
  (void)cam.project(pose.apply(p), &uv);
  return uv;
}

// Points on the block: corners plus random points on its faces.
inline std::vector<mapfix::PointObservation> points(const mapfix::Camera& cam, const mapfix::Pose& truth, int n,
                                                    std::mt19937& rng, double sigma_px) {
  std::vector<mapfix::PointObservation> obs;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d p = i < 8 ? Block::corners()[i]
                              : Eigen::Vector3d(u(rng) * Block::kX, u(rng) * Block::kY, u(rng) * Block::kZ);
    mapfix::PointObservation ob;
    ob.p_model = p;
    ob.uv_px = project(cam, truth, p) + (sigma_px > 0 ? noise2(rng, sigma_px) : Eigen::Vector2d::Zero());
    ob.sigma_px = sigma_px > 0 ? sigma_px : 1.0;
    obs.push_back(ob);
  }
  return obs;
}

// k points per edge, evenly spread over the part [from, to] of each edge.
struct LineScene {
  std::vector<mapfix::Line3> lines;
  std::vector<mapfix::LinePointObservation> points;
  std::vector<Eigen::Vector3d> truth;  // the model point behind each image point
  std::vector<mapfix::LineObservation> image_lines;
};

inline LineScene lineScene(const mapfix::Camera& cam, const mapfix::Pose& truth, int edges, int per_edge,
                           std::mt19937& rng, double sigma_px, double from = 0.0, double to = 1.0) {
  LineScene s;
  for (const auto& e : Block::edges(edges)) {
    double t0 = 0, t1 = 0;
    const mapfix::Line3 line = *mapfix::Line3::fromTwoPoints(e.first, e.second, &t0, &t1);
    const auto line_index = static_cast<std::uint32_t>(s.lines.size());
    s.lines.push_back(line);
    std::vector<Eigen::Vector2d> uvs;
    for (int k = 0; k < per_edge; ++k) {
      const double f = from + (to - from) * (per_edge == 1 ? 0.5 : double(k) / (per_edge - 1));
      const Eigen::Vector3d p = e.first + f * (e.second - e.first);
      mapfix::LinePointObservation ob;
      ob.uv_px = project(cam, truth, p) + (sigma_px > 0 ? noise2(rng, sigma_px) : Eigen::Vector2d::Zero());
      ob.line = line_index;
      ob.sigma_px = sigma_px > 0 ? sigma_px : 1.0;
      s.points.push_back(ob);
      s.truth.push_back(p);
      uvs.push_back(ob.uv_px);
    }
    mapfix::LineObservation lo;
    lo.line_model = line;
    lo.t0 = t0;
    lo.t1 = t1;
    lo.image_line = mapfix::imageLineThrough(uvs.front(), uvs.back());
    lo.sigma_px = sigma_px > 0 ? sigma_px : 1.0;
    s.image_lines.push_back(lo);
  }
  return s;
}

// Normalized estimation error squared of a pose against the truth, with the solver's covariance.
inline double nees(const mapfix::ResectionResult& r, const mapfix::Pose& truth) {
  const mapfix::Vector6d e = mapfix::poseDifference(truth, r.camera_T_model);
  return e.dot(r.covariance.ldlt().solve(e));
}

// Wilson-Hilferty quantile of chi-square with k degrees of freedom at standard normal z.
inline double chiSquareQuantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

}  // namespace rtest
