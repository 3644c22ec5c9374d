#include "mapfix/geometry/geodetic.hpp"

#include <cmath>

namespace mapfix {

namespace {
double primeVerticalRadius(double sin_lat) {
  return kWgs84A_m / std::sqrt(1.0 - kWgs84E2 * sin_lat * sin_lat);
}

// Bowring (1976): one step from the parametric latitude, already ~1e-10 rad near the surface.
double bowringLatitude(double p, double z) {
  const double ep2 = kWgs84E2 / (1.0 - kWgs84E2);  // second eccentricity squared
  const double beta = std::atan2(z * kWgs84A_m, p * kWgs84B_m);
  const double sb = std::sin(beta), cb = std::cos(beta);
  return std::atan2(z + ep2 * kWgs84B_m * sb * sb * sb, p - kWgs84E2 * kWgs84A_m * cb * cb * cb);
}
}  // namespace

Eigen::Vector3d ecefFromGeodetic(const Geodetic& g) {
  const double sl = std::sin(g.lat_rad), cl = std::cos(g.lat_rad);
  const double n = primeVerticalRadius(sl);
  return {(n + g.height_m) * cl * std::cos(g.lon_rad), (n + g.height_m) * cl * std::sin(g.lon_rad),
          (n * (1.0 - kWgs84E2) + g.height_m) * sl};
}

Geodetic geodeticFromEcef(const Eigen::Vector3d& e) {
  Geodetic g;
  const double p = std::hypot(e.x(), e.y());
  g.lon_rad = std::atan2(e.y(), e.x());
  double lat = bowringLatitude(p, e.z());
  for (int i = 0; i < 8; ++i) {  // contracts by ~e^2 per step: 2-3 steps after Bowring
    const double next = std::atan2(e.z() + kWgs84E2 * primeVerticalRadius(std::sin(lat)) * std::sin(lat), p);
    const bool done = std::abs(next - lat) < 1e-15;
    lat = next;
    if (done) break;
  }
  const double sl = std::sin(lat);
  g.lat_rad = lat;
  g.height_m = p * std::cos(lat) + e.z() * sl - kWgs84A_m * std::sqrt(1.0 - kWgs84E2 * sl * sl);
  return g;
}

Eigen::Matrix3d nedREcef(double lat, double lon) {
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  Eigen::Matrix3d r;
  r << -sl * co, -sl * so, cl, -so, co, 0.0, -cl * co, -cl * so, -sl;
  return r;
}

LocalNed::LocalNed(const Geodetic& origin)
    : origin_(origin),
      origin_ecef_(ecefFromGeodetic(origin)),
      ned_R_ecef_(mapfix::nedREcef(origin.lat_rad, origin.lon_rad)) {}

Eigen::Vector3d LocalNed::nedFromEcef(const Eigen::Vector3d& p_ecef) const {
  return ned_R_ecef_ * (p_ecef - origin_ecef_);
}

Eigen::Vector3d LocalNed::ecefFromNed(const Eigen::Vector3d& p_ned) const {
  return origin_ecef_ + ned_R_ecef_.transpose() * p_ned;
}

}  // namespace mapfix
