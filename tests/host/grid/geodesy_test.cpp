// The local tangent plane of the grid vehicles against the ellipsoid's radii of curvature
// (independent of GeographicLib: small offsets from the datum, where the first-order formulas
// hold to well under a millimetre) and against exact round trips.
#include "vergence/grid/geodesy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace vergence::grid {
namespace {

// WGS-84.
constexpr double kA = 6378137.0;
constexpr double kF = 1.0 / 298.257223563;
constexpr double kE2 = kF * (2.0 - kF);

double meridian_radius(double lat_rad) {
  const double s = std::sin(lat_rad);
  return kA * (1.0 - kE2) / std::pow(1.0 - kE2 * s * s, 1.5);
}
double normal_radius(double lat_rad) {
  const double s = std::sin(lat_rad);
  return kA / std::sqrt(1.0 - kE2 * s * s);
}

TEST(Geodesy, SmallOffsetsFollowTheEllipsoidsRadiiOfCurvature) {
  for (const double lat : {0.0, 48.8, -33.9, 70.0}) {
    const GeoPoint datum{lat, 2.1, 120.0};
    const LocalTangentPlane plane{datum};
    const double phi = lat * std::numbers::pi / 180.0;
    const double deg = 180.0 / std::numbers::pi;
    // 20 m north, then 10 m east, of the datum on its tangent plane (one at a time: north moves
    // the latitude, and so the east metre's longitude). The datum is 120 m above the ellipsoid,
    // where the radii are 120 m longer.
    const GeoPoint north = plane.to_geodetic({0.0, 20.0, 0.0});
    EXPECT_NEAR(north.latitude_deg - lat, 20.0 / (meridian_radius(phi) + 120.0) * deg, 1e-10)
        << lat;
    EXPECT_NEAR(north.longitude_deg, 2.1, 1e-12) << lat;
    const GeoPoint p = plane.to_geodetic({10.0, 0.0, 0.0});
    EXPECT_NEAR(p.longitude_deg - 2.1, 10.0 / ((normal_radius(phi) + 120.0) * std::cos(phi)) * deg,
                1e-10)
        << lat;
    // The plane leaves the curved surface by d²/2R: 100 m² / 2R ≈ 8 µm.
    EXPECT_NEAR(p.altitude_m - 120.0, 0.0, 2e-5) << lat;
    EXPECT_GT(p.altitude_m, 120.0) << lat;
  }
}

TEST(Geodesy, RoundTripsAreExact) {
  const LocalTangentPlane plane{{48.8, 2.1, 120.0}};
  for (const Eigen::Vector3d& enu : {Eigen::Vector3d{0, 0, 0}, Eigen::Vector3d{-350.5, 212.25, 0},
                                     Eigen::Vector3d{1200.0, -3000.0, 4.5}}) {
    const Eigen::Vector3d back = plane.to_enu(plane.to_geodetic(enu));
    EXPECT_NEAR((back - enu).norm(), 0.0, 1e-8) << enu.transpose();
  }
  const GeoPoint datum = plane.to_geodetic(Eigen::Vector3d::Zero());
  EXPECT_NEAR(datum.latitude_deg, 48.8, 1e-12);
  EXPECT_NEAR(datum.longitude_deg, 2.1, 1e-12);
  EXPECT_NEAR(datum.altitude_m, 120.0, 1e-9);
  // A copy is the same plane.
  const LocalTangentPlane copy = plane;
  EXPECT_EQ(copy.to_enu({48.801, 2.1005, 119.0}), plane.to_enu({48.801, 2.1005, 119.0}));
}

TEST(Geodesy, AnImpossibleDatumIsRefusedByName) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto refused = [](const GeoPoint& p, const std::string& word) {
    try {
      LocalTangentPlane plane{p};
      ADD_FAILURE() << "accepted " << word;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string{e.what()}.find(word), std::string::npos) << e.what();
    }
  };
  refused({91.0, 0.0, 0.0}, "latitude 91");
  refused({nan, 0.0, 0.0}, "latitude");
  refused({0.0, 180.5, 0.0}, "longitude 180.5");
  refused({0.0, 0.0, 120000.0}, "altitude 120000");  // millimetres for metres
  EXPECT_EQ(check_geo_point({-90.0, 180.0, -10.0}), "");
}

}  // namespace
}  // namespace vergence::grid
