// The grid vehicles' global frame and the Earth: a local tangent plane (east, north, up) at a
// datum on the WGS-84 ellipsoid, the frame a NavSatFix is turned into for the GPS EKF (§II-B)
// and back. REP-103/105: the `map` frame's x is east and y is north. The geodesy is
// GeographicLib's (LocalCartesian), exact to the ellipsoid, not a flat-Earth approximation.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>

namespace vergence::grid {

struct GeoPoint {
  double latitude_deg = 0.0;   // north positive, [-90, 90]
  double longitude_deg = 0.0;  // east positive, [-180, 180]
  double altitude_m = 0.0;     // above the WGS-84 ellipsoid
};

// Why a datum or a fix cannot be used: the value and the bound it breaks.
std::string check_geo_point(const GeoPoint& p);

class LocalTangentPlane {
 public:
  // Throws std::invalid_argument (check_geo_point's text) for a datum off the globe.
  explicit LocalTangentPlane(const GeoPoint& datum);
  ~LocalTangentPlane();
  LocalTangentPlane(const LocalTangentPlane& other);
  LocalTangentPlane& operator=(const LocalTangentPlane& other);

  const GeoPoint& datum() const { return datum_; }
  // East, north, up of `p` from the datum, in metres.
  Eigen::Vector3d to_enu(const GeoPoint& p) const;
  GeoPoint to_geodetic(const Eigen::Vector3d& enu) const;

 private:
  struct Impl;
  GeoPoint datum_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vergence::grid
