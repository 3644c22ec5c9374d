#include "checks.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "mapfix/geometry/geodetic.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/photogrammetry.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/geometry/rotation.hpp"
#include "mapfix/geometry/so3.hpp"

namespace mapfix::selfcheck {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr int kRotationSamples = 20000;

class Sampler {
 public:
  explicit Sampler(unsigned seed) : gen_(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen_); }
  Eigen::Vector3d axis() {
    std::normal_distribution<double> n(0.0, 1.0);
    return Eigen::Vector3d(n(gen_), n(gen_), n(gen_)).normalized();
  }
  // Angles in [0, pi], every fourth within 1e-9 of pi where log needs its special case.
  Eigen::Matrix3d rotation(int i) {
    return expSO3((i % 4 == 0 ? kPi - uniform(0, 1e-9) : uniform(0, kPi)) * axis());
  }
  // Euler triple with the middle angle near +-90 deg (gimbal lock) every other sample.
  Eigen::Vector3d euler(int i) {
    const double middle =
        i % 2 == 0 ? uniform(-kPi / 2, kPi / 2) : (i % 4 == 1 ? 1 : -1) * (kPi / 2 - uniform(0, 1e-7));
    return {uniform(-kPi, kPi), middle, uniform(-kPi, kPi)};
  }

 private:
  std::mt19937 gen_;
};

double matrixDiff(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

double rotationVectorRoundTrip(Sampler& s) {
  double worst = 0;
  for (int i = 0; i < kRotationSamples; ++i) {
    const Eigen::Matrix3d r = s.rotation(i);
    worst = std::max(worst, matrixDiff(expSO3(logSO3(r)), r));
  }
  return worst;
}

double quaternionRoundTrip(Sampler& s) {
  double worst = 0;
  for (int i = 0; i < kRotationSamples; ++i) {
    const Eigen::Matrix3d r = s.rotation(i);
    worst = std::max(worst, matrixDiff(rotationFromQuaternion(quaternionFromRotation(r)), r));
    worst = std::max(worst, matrixDiff(expSO3(rotationVectorFromQuaternion(quaternionFromRotation(r))), r));
  }
  return worst;
}

double rollPitchYawRoundTrip(Sampler& s) {
  double worst = 0;
  for (int i = 0; i < kRotationSamples; ++i) {
    const Eigen::Vector3d e = s.euler(i);
    const Eigen::Matrix3d r = rotationFromRollPitchYaw({e(0), e(1), e(2)});
    worst = std::max(worst, matrixDiff(rotationFromRollPitchYaw(rollPitchYawFromRotation(r)), r));
    const Eigen::Matrix3d q = attitudeQuaternion({e(0), e(1), e(2)}).toRotationMatrix().transpose();
    worst = std::max(worst, matrixDiff(q, r));
  }
  return worst;
}

double omegaPhiKappaRoundTrip(Sampler& s) {
  double worst = 0;
  for (int i = 0; i < kRotationSamples; ++i) {
    const Eigen::Vector3d e = s.euler(i);
    const Eigen::Matrix3d r = rotationFromOmegaPhiKappa({e(0), e(1), e(2)});
    worst = std::max(worst, matrixDiff(rotationFromOmegaPhiKappa(omegaPhiKappaFromRotation(r)), r));
  }
  return worst;
}

double ahrsRoundTrip(Sampler& s) {
  constexpr UpAxis kAxes[] = {UpAxis::kPosX, UpAxis::kNegX, UpAxis::kPosY,
                              UpAxis::kNegY, UpAxis::kPosZ, UpAxis::kNegZ};
  double worst = 0;
  for (int i = 0; i < kRotationSamples; ++i) {
    const Eigen::Vector3d e = s.euler(i);
    const UpAxis up = kAxes[i % 6];
    const Eigen::Matrix3d c_R_m = cameraRModel({e(0), e(1), e(2)}, up);
    worst = std::max(worst, matrixDiff(cameraRModel(ahrsFromCameraRModel(c_R_m, up), up), c_R_m));
  }
  return worst;
}

// Distorted pixel -> undistorted ray -> pixel again, at every pixel of the image.
double distortionInverse() {
  const Camera camera(strongDistortionIntrinsics());
  const Intrinsics& k = camera.intrinsics();
  double worst = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      Eigen::Vector2d n;
      if (!camera.undistort({(u - k.cx) / k.fx, (v - k.cy) / k.fy}, &n)) return HUGE_VAL;
      worst = std::max(worst, (camera.normalizedToPixel(n) - Eigen::Vector2d(u, v)).norm());
    }
  }
  return worst;
}

// Published WGS84 pairs (sources in tests/core/geometry/test_geodetic.cpp).
double geodeticReference() {
  struct Ref {
    double lat_deg, lon_deg, h_m, x, y, z;
  };
  const Ref refs[] = {{42.0, -82.0, 200.0, 660675.2518247, -4700948.68316, 4245737.66222},
                      {1.0, 2.0, 3.0, 6373290.27721828, 222560.20067474, 110568.82718179},
                      {0.0, 45.0, 999.9564, 4510731.0, 4510731.0, 0.0}};
  double worst = 0;
  for (const Ref& r : refs) {
    const Geodetic g{r.lat_deg * kDeg, r.lon_deg * kDeg, r.h_m};
    const Eigen::Vector3d ecef(r.x, r.y, r.z);
    worst = std::max(worst, (ecefFromGeodetic(g) - ecef).norm());
    worst = std::max(worst, (ecefFromGeodetic(geodeticFromEcef(ecef)) - ecef).norm());
  }
  return worst;
}

double geodeticInverse(Sampler& s) {
  const double heights[] = {-10e3, 0.0, 500.0, 400e3, 35786e3};
  double worst = 0;
  for (int i = 0; i < 20000; ++i) {
    const double lat =
        i % 5 == 0 ? (i % 10 == 0 ? 1 : -1) * (kPi / 2 - s.uniform(0, 1e-6)) : s.uniform(-kPi / 2, kPi / 2);
    const Geodetic g{lat, s.uniform(-kPi, kPi), heights[i % 5]};
    const Eigen::Vector3d ecef = ecefFromGeodetic(g);
    worst = std::max(worst, (ecefFromGeodetic(geodeticFromEcef(ecef)) - ecef).norm());
  }
  return worst;
}

// A point 2 m ahead, 0.1 m right, 0.05 m up of the default camera: (320 + 700 * 0.05,
// 240 - 700 * 0.025) = (355, 222.5) by hand; then the same point through a model frame.
double knownProjection() {
  const Camera camera(defaultIntrinsics());
  Eigen::Vector2d uv;
  if (!camera.project({0.1, -0.05, 2.0}, &uv)) return HUGE_VAL;
  double worst = (uv - Eigen::Vector2d(355.0, 222.5)).norm();
  // Castle-simu is y-up: a level camera looking north (model +x) sees model (2, 0.05, 0.1)
  // at the same place, since camera right = model +z and camera down = model -y.
  const Pose camera_T_model(cameraRModel({0, 0, 0}, UpAxis::kPosY), Eigen::Vector3d::Zero());
  if (!camera.project(camera_T_model.apply({2.0, 0.05, 0.1}), &uv)) return HUGE_VAL;
  return std::max(worst, (uv - Eigen::Vector2d(355.0, 222.5)).norm());
}

// The seed's collinearity equations (photogrammetric frame) against the computer-vision camera.
double collinearityAgreement(Sampler& s) {
  InteriorOrientation io;
  io.f = 4.2;
  io.sx = io.sy = 0.006;  // 700 px focal length
  io.ox_px = 320;
  io.oy_px = 240;
  const Camera camera(intrinsicsFromInterior(io, 640, 480));
  double worst = 0;
  for (int i = 0; i < 5000; ++i) {
    ExteriorOrientation eo;
    eo.centre_model = {s.uniform(-20, 20), s.uniform(-20, 20), s.uniform(-20, 20)};
    eo.angles = {s.uniform(-3, 3), s.uniform(-1.5, 1.5), s.uniform(-3, 3)};
    const Pose c_T_m = cameraTModelFromExterior(eo);
    const Eigen::Vector3d p_model = c_T_m.inverse().apply(
        s.uniform(1, 50) * Eigen::Vector3d(s.uniform(-0.4, 0.4), s.uniform(-0.3, 0.3), 1));
    Eigen::Vector2d xy, uv;
    if (!collinearityProject(eo, io, p_model, &xy) || !camera.project(c_T_m.apply(p_model), &uv))
      return HUGE_VAL;
    worst = std::max(worst, (pixelFromSensor(io, xy) - uv).norm());
  }
  return worst;
}

}  // namespace

Intrinsics defaultIntrinsics() {
  Intrinsics k;
  k.fx = k.fy = 700.0;
  k.cx = 320.0;
  k.cy = 240.0;
  k.width = 640;
  k.height = 480;
  return k;
}

Intrinsics strongDistortionIntrinsics() {
  Intrinsics k = defaultIntrinsics();
  k.distortion = {-0.45, 0.25, -0.05, 1.5e-3, -1e-3};  // ~50 px at the image corners
  return k;
}

std::vector<Check> allChecks(unsigned seed) {
  auto s = std::make_shared<Sampler>(seed);
  return {
      {"rotation vector: exp(log R) = R", "", 1e-12, [s] { return rotationVectorRoundTrip(*s); }},
      {"quaternion <-> R <-> rotation vector", "", 1e-12, [s] { return quaternionRoundTrip(*s); }},
      {"roll-pitch-yaw <-> R, attitude quaternion", "", 1e-12, [s] { return rollPitchYawRoundTrip(*s); }},
      {"omega-phi-kappa <-> R", "", 1e-12, [s] { return omegaPhiKappaRoundTrip(*s); }},
      {"AHRS <-> camera_R_model, 6 up axes", "", 1e-12, [s] { return ahrsRoundTrip(*s); }},
      {"distortion inverse, every pixel", "px", 1e-3, [] { return distortionInverse(); }},
      {"projection of a known point", "px", 1e-9, [] { return knownProjection(); }},
      {"collinearity (eq. 2.15) = CV camera", "px", 1e-6, [s] { return collinearityAgreement(*s); }},
      {"WGS84 published reference points", "m", 1e-3, [] { return geodeticReference(); }},
      {"ECEF -> geodetic -> ECEF, poles..GEO", "m", 1e-3, [s] { return geodeticInverse(*s); }},
  };
}

}  // namespace mapfix::selfcheck
