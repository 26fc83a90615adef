#include "vergence/grid/geodesy.hpp"

#include <GeographicLib/LocalCartesian.hpp>

#include <cmath>
#include <stdexcept>

namespace vergence::grid {

std::string check_geo_point(const GeoPoint& p) {
  const auto text = [](double v) { return std::to_string(v); };
  if (!std::isfinite(p.latitude_deg) || std::abs(p.latitude_deg) > 90.0)
    return "latitude " + text(p.latitude_deg) + "° is not in [-90, 90]";
  if (!std::isfinite(p.longitude_deg) || std::abs(p.longitude_deg) > 180.0)
    return "longitude " + text(p.longitude_deg) + "° is not in [-180, 180]";
  // The deepest trench and the highest summit, with room for an aircraft: a value beyond is a
  // unit mistake (feet, millimetres) or garbage.
  if (!std::isfinite(p.altitude_m) || p.altitude_m < -11000.0 || p.altitude_m > 20000.0)
    return "altitude " + text(p.altitude_m) + " m is not in [-11000, 20000]";
  return {};
}

struct LocalTangentPlane::Impl {
  GeographicLib::LocalCartesian lc;
};

LocalTangentPlane::LocalTangentPlane(const GeoPoint& datum) : datum_{datum} {
  if (const auto why = check_geo_point(datum); !why.empty())
    throw std::invalid_argument{"datum: " + why};
  impl_ = std::make_unique<Impl>(Impl{
      GeographicLib::LocalCartesian{datum.latitude_deg, datum.longitude_deg, datum.altitude_m}});
}

LocalTangentPlane::~LocalTangentPlane() = default;
LocalTangentPlane::LocalTangentPlane(const LocalTangentPlane& other)
    : datum_{other.datum_}, impl_{std::make_unique<Impl>(*other.impl_)} {}
LocalTangentPlane& LocalTangentPlane::operator=(const LocalTangentPlane& other) {
  if (this != &other) {
    datum_ = other.datum_;
    impl_ = std::make_unique<Impl>(*other.impl_);
  }
  return *this;
}

Eigen::Vector3d LocalTangentPlane::to_enu(const GeoPoint& p) const {
  double x = 0.0, y = 0.0, z = 0.0;
  impl_->lc.Forward(p.latitude_deg, p.longitude_deg, p.altitude_m, x, y, z);
  return {x, y, z};
}

GeoPoint LocalTangentPlane::to_geodetic(const Eigen::Vector3d& enu) const {
  GeoPoint p;
  impl_->lc.Reverse(enu.x(), enu.y(), enu.z(), p.latitude_deg, p.longitude_deg, p.altitude_m);
  return p;
}

}  // namespace vergence::grid
