#include "io/geodesy.h"

#include <cmath>

#include <Eigen/Dense>

namespace flue::io {

namespace {

constexpr double kA = 6378137.0;            // WGS84 semi-major axis
constexpr double kF = 1.0 / 298.257223563;  // flattening
constexpr double kE2 = kF * (2 - kF);       // first eccentricity squared
constexpr double kDeg = M_PI / 180.0;

Eigen::Vector3d Ecef(const GeodeticPoint& p) {
  const double lat = p.latitude_deg * kDeg, lon = p.longitude_deg * kDeg;
  const double n = kA / std::sqrt(1 - kE2 * std::sin(lat) * std::sin(lat));
  return {(n + p.altitude_m) * std::cos(lat) * std::cos(lon),
          (n + p.altitude_m) * std::cos(lat) * std::sin(lon),
          (n * (1 - kE2) + p.altitude_m) * std::sin(lat)};
}

// Bowring-style iteration; converges to < 1e-12 rad in a few steps near the surface.
GeodeticPoint Geodetic(const Eigen::Vector3d& x) {
  const double lon = std::atan2(x.y(), x.x());
  const double p = std::hypot(x.x(), x.y());
  double lat = std::atan2(x.z(), p * (1 - kE2));
  double h = 0;
  for (int i = 0; i < 8; ++i) {
    const double n = kA / std::sqrt(1 - kE2 * std::sin(lat) * std::sin(lat));
    h = p / std::cos(lat) - n;
    lat = std::atan2(x.z(), p * (1 - kE2 * n / (n + h)));
  }
  return {lat / kDeg, lon / kDeg, h};
}

}  // namespace

LocalFrame::LocalFrame(const GeodeticPoint& origin) : origin_(origin), origin_ecef_(Ecef(origin)) {
  const double lat = origin.latitude_deg * kDeg, lon = origin.longitude_deg * kDeg;
  enu_from_ecef_ << -std::sin(lon), std::cos(lon), 0,                                 //
      -std::sin(lat) * std::cos(lon), -std::sin(lat) * std::sin(lon), std::cos(lat),  //
      std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat);
}

GeodeticPoint LocalFrame::ToGeodetic(const Eigen::Vector3d& enu_m) const {
  return Geodetic(origin_ecef_ + enu_from_ecef_.transpose() * enu_m);
}

Eigen::Vector3d LocalFrame::ToEnu(const GeodeticPoint& point) const {
  return enu_from_ecef_ * (Ecef(point) - origin_ecef_);
}

}  // namespace flue::io
