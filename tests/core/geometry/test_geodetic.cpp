#include "geometry_test_util.hpp"
#include "mapfix/geometry/geodetic.hpp"
#include "mapfix/geometry/rotation.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;
using mapfix::test::kDeg;
using mapfix::test::kPi;
using mapfix::test::maxAbsDiff;

namespace {
struct ReferencePoint {
  const char* source;
  double lat_deg, lon_deg, h_m;
  double x, y, z;
};

// Published geodetic <-> ECEF pairs on WGS84, quoted to (at least) 0.1 mm.
constexpr ReferencePoint kReference[] = {
    // pymap3d (github.com/geospace-code/pymap3d) tests/test_geodetic.py: lla0, xyz0.
    {"pymap3d lla0/xyz0", 42.0, -82.0, 200.0, 660675.2518247, -4700948.68316, 4245737.66222},
    // FFI n-vector examples (ffi.no/en/research/n-vector), Example 4: lat 1, lon 2, height 3 m.
    {"n-vector example 4", 1.0, 2.0, 3.0, 6373290.27721828, 222560.20067474, 110568.82718179},
    // MathWorks Aerospace Toolbox ecef2lla documentation: [4510731 4510731 0] -> [0 45 999.9564].
    {"MathWorks ecef2lla", 0.0, 45.0, 999.9564, 4510731.0, 4510731.0, 0.0},
};

// Distance in metres between two geodetic points, measured in ECEF.
double geodeticDistance(const Geodetic& a, const Geodetic& b) {
  return (ecefFromGeodetic(a) - ecefFromGeodetic(b)).norm();
}
}  // namespace

TEST_CASE("WGS84 constants: 1/298.257223563 is the flattening (seed table 2.1 typo)") {
  // Table 2.1's own semi-minor axis agrees only when the number is the flattening f ...
  CHECK(std::abs(kWgs84B_m - 6356752.314245) < 1e-6);
  CHECK(kWgs84E2 == doctest::Approx(6.69437999014e-3).epsilon(1e-11));  // NIMA TR8350.2 e^2
  // ... read as the eccentricity e, b = a sqrt(1 - e^2) would be 21.3 km longer.
  const double e = 1.0 / 298.257223563;
  CHECK(kWgs84A_m * std::sqrt(1.0 - e * e) - kWgs84B_m > 21000.0);
}

TEST_CASE("geodetic <-> ECEF at published reference points to 1 mm") {
  for (const ReferencePoint& r : kReference) {
    INFO(r.source);
    const Geodetic g{r.lat_deg * kDeg, r.lon_deg * kDeg, r.h_m};
    const Eigen::Vector3d ecef = ecefFromGeodetic(g);
    CHECK((ecef - Eigen::Vector3d(r.x, r.y, r.z)).norm() < 1e-3);
    const Geodetic back = geodeticFromEcef({r.x, r.y, r.z});
    CHECK(geodeticDistance(back, g) < 1e-3);
    CHECK(std::abs(back.height_m - r.h_m) < 1e-3);
  }
}

TEST_CASE("geodetic <-> ECEF at exact points: equator, poles, antimeridian") {
  CHECK((ecefFromGeodetic({0, 0, 0}) - Eigen::Vector3d(kWgs84A_m, 0, 0)).norm() < 1e-9);
  CHECK((ecefFromGeodetic({0, kPi / 2, 10}) - Eigen::Vector3d(0, kWgs84A_m + 10, 0)).norm() < 1e-9);
  CHECK((ecefFromGeodetic({kPi / 2, 0.3, 0}) - Eigen::Vector3d(0, 0, kWgs84B_m)).norm() < 1e-9);
  CHECK((ecefFromGeodetic({-kPi / 2, 0, 100}) - Eigen::Vector3d(0, 0, -kWgs84B_m - 100)).norm() < 1e-9);
  const Geodetic north = geodeticFromEcef({0, 0, kWgs84B_m + 5});
  CHECK(north.lat_rad == kPi / 2);
  CHECK(std::abs(north.height_m - 5.0) < 1e-6);  // ECEF z ~ 6.4e6 m has a 1e-9 m ulp
  const Geodetic south = geodeticFromEcef({0, 0, -kWgs84B_m + 1});
  CHECK(south.lat_rad == -kPi / 2);
  CHECK(std::abs(south.height_m + 1.0) < 1e-6);
  const Geodetic anti = geodeticFromEcef({-kWgs84A_m - 1, 0, 0});
  CHECK(anti.lon_rad == doctest::Approx(kPi));
  CHECK(std::abs(anti.height_m - 1.0) < 1e-6);
}

TEST_CASE("the ECEF inverse converges to < 1 mm everywhere: poles, antimeridian, -10 km to 40000 km") {
  mapfix::test::Rng rng(51);
  double worst_m = 0, worst_h = 0;
  const double heights[] = {-10e3, -100.0, 0.0, 500.0, 9e3, 400e3, 20200e3, 35786e3, 40000e3};
  for (int i = 0; i < 4000; ++i) {
    double lat = rng.uniform(-kPi / 2, kPi / 2);
    if (i % 5 == 0) lat = (i % 10 == 0 ? 1.0 : -1.0) * (kPi / 2 - rng.uniform(0, 1e-6));  // near the poles
    const Geodetic g{lat, rng.uniform(-kPi, kPi), heights[i % 9] + rng.uniform(-50, 50)};
    const Geodetic back = geodeticFromEcef(ecefFromGeodetic(g));
    worst_m = std::max(worst_m, geodeticDistance(back, g));
    worst_h = std::max(worst_h, std::abs(back.height_m - g.height_m));
  }
  CHECK(worst_m < 1e-4);
  CHECK(worst_h < 1e-4);
}

TEST_CASE("eq. 2.4: NED at (lat, lon) is the printed matrix, a rotation with the right axes") {
  const double lat = 0.7, lon = -1.2;
  const Eigen::Matrix3d r = nedREcef(lat, lon);
  CHECK(maxAbsDiff(r * r.transpose(), Eigen::Matrix3d::Identity()) < 1e-15);
  CHECK(r.determinant() == doctest::Approx(1.0));
  // Down is minus the ellipsoid normal; north is the lat derivative direction of the surface.
  const Eigen::Vector3d normal(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
  CHECK((r.row(2).transpose() + normal).norm() < 1e-15);
  const Eigen::Vector3d dlat =
      ecefFromGeodetic({lat + 1e-7, lon, 0}) - ecefFromGeodetic({lat - 1e-7, lon, 0});
  CHECK((r.row(0).transpose() - dlat.normalized()).norm() < 1e-8);
  // The seed's factorisation typo: Rx(lat - pi/2) Rz(lon) is some other frame; Ry(-lat - pi/2) Rz(lon) is
  // NED.
  CHECK(maxAbsDiff(frameRotX(lat - kPi / 2) * frameRotZ(lon), r) > 0.5);
  CHECK(maxAbsDiff(frameRotY(-lat - kPi / 2) * frameRotZ(lon), r) < 1e-15);
}

TEST_CASE("local NED: origin maps to zero, metres north/east/down move the right way, round trips") {
  const Geodetic origin{42.0 * kDeg, -82.0 * kDeg, 200.0};
  const LocalNed ned(origin);
  CHECK(ned.nedFromGeodetic(origin).norm() < 1e-9);
  // 100 m up: D = -100 exactly along the normal.
  const Eigen::Vector3d up = ned.nedFromGeodetic({origin.lat_rad, origin.lon_rad, 300.0});
  CHECK((up - Eigen::Vector3d(0, 0, -100)).norm() < 1e-9);
  // A small step in latitude is +N by the meridian radius M (and a little down: the ellipsoid
  // curves away); a step in longitude is +E by the parallel's radius (N + h) cos(lat).
  const double s2 = std::pow(std::sin(origin.lat_rad), 2);
  const double meridian = kWgs84A_m * (1 - kWgs84E2) / std::pow(1 - kWgs84E2 * s2, 1.5);
  const double prime = kWgs84A_m / std::sqrt(1 - kWgs84E2 * s2);
  const Eigen::Vector3d n = ned.nedFromGeodetic({origin.lat_rad + 1e-5, origin.lon_rad, 200.0});
  CHECK(std::abs(n.x() - (meridian + 200.0) * 1e-5) < 1e-3);
  CHECK(std::abs(n.y()) < 1e-6);
  CHECK(n.z() > 0.0);
  const Eigen::Vector3d e = ned.nedFromGeodetic({origin.lat_rad, origin.lon_rad + 1e-5, 200.0});
  CHECK(std::abs(e.y() - (prime + 200.0) * std::cos(origin.lat_rad) * 1e-5) < 1e-3);
  CHECK(std::abs(e.x()) < 1e-3);
  mapfix::test::Rng rng(52);
  double worst = 0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d p(rng.uniform(-5e3, 5e3), rng.uniform(-5e3, 5e3), rng.uniform(-2e3, 100));
    worst = std::max(worst, (ned.nedFromGeodetic(ned.geodeticFromNed(p)) - p).norm());
    worst = std::max(worst, (ned.nedFromEcef(ned.ecefFromNed(p)) - p).norm());
  }
  CHECK(worst < 1e-6);
}
