#pragma once
// WGS84 geodetic coordinates, ECEF, and a local-level North-East-Down frame at an origin (seed
// eq. 2.1-2.4). Table 2.1 of the seed labels 1/298.257223563 the eccentricity; it is the
// FLATTENING f, and e^2 = f (2 - f) (ENGINEERING.md section 6; tests/core/geometry/test_geodetic.cpp).
#include <Eigen/Core>

namespace mapfix {

constexpr double kWgs84A_m = 6378137.0;
constexpr double kWgs84F = 1.0 / 298.257223563;
constexpr double kWgs84B_m = kWgs84A_m * (1.0 - kWgs84F);
constexpr double kWgs84E2 = kWgs84F * (2.0 - kWgs84F);

struct Geodetic {
  double lat_rad = 0, lon_rad = 0;  // geodetic latitude [-pi/2, pi/2], longitude (-pi, pi]
  double height_m = 0;              // above the ellipsoid
};

// Eq. 2.1-2.2 (N b^2 / a^2 = N (1 - e^2)).
Eigen::Vector3d ecefFromGeodetic(const Geodetic& g);
// Bowring's start, then the fixed point lat = atan2(z + e^2 N sin(lat), p) to 1e-15 rad; the
// height formula h = p cos(lat) + z sin(lat) - a^2 / N holds at the poles too. Better than 1 mm
// from 10 km below the ellipsoid to beyond geostationary height (tested).
Geodetic geodeticFromEcef(const Eigen::Vector3d& p_ecef);

// Eq. 2.4: rows are north, east, down at (lat, lon) in ECEF coordinates. (The factorisation the
// seed prints beside it, Rx(lat - pi/2) Rz(lon), is not this matrix; Ry(-lat - pi/2) Rz(lon) is.)
Eigen::Matrix3d nedREcef(double lat_rad, double lon_rad);

// A local-level NED frame at a fixed origin (eq. 2.3): p_ned = ned_R_ecef (p_ecef - origin_ecef).
class LocalNed {
 public:
  explicit LocalNed(const Geodetic& origin);
  const Geodetic& origin() const { return origin_; }
  const Eigen::Vector3d& originEcef() const { return origin_ecef_; }
  const Eigen::Matrix3d& nedREcef() const { return ned_R_ecef_; }

  Eigen::Vector3d nedFromEcef(const Eigen::Vector3d& p_ecef) const;
  Eigen::Vector3d ecefFromNed(const Eigen::Vector3d& p_ned) const;
  Eigen::Vector3d nedFromGeodetic(const Geodetic& g) const { return nedFromEcef(ecefFromGeodetic(g)); }
  Geodetic geodeticFromNed(const Eigen::Vector3d& p_ned) const {
    return geodeticFromEcef(ecefFromNed(p_ned));
  }

 private:
  Geodetic origin_;
  Eigen::Vector3d origin_ecef_;
  Eigen::Matrix3d ned_R_ecef_;
};

}  // namespace mapfix
