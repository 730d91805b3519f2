#pragma once

// Local east-north-up coordinates around a geodetic origin on the WGS84
// ellipsoid, exact (through ECEF), for mission items: PX4 and ArduPilot take
// only global frames in missions.

#include <Eigen/Core>

namespace flue::io {

struct GeodeticPoint {
  double latitude_deg = 0;
  double longitude_deg = 0;
  double altitude_m =
      0;  // above the ellipsoid (or AMSL when the origin's is AMSL: only differences matter here)
};

class LocalFrame {
 public:
  explicit LocalFrame(const GeodeticPoint& origin);
  GeodeticPoint ToGeodetic(const Eigen::Vector3d& enu_m) const;
  Eigen::Vector3d ToEnu(const GeodeticPoint& point) const;

 private:
  GeodeticPoint origin_;
  Eigen::Vector3d origin_ecef_;
  Eigen::Matrix3d enu_from_ecef_;
};

}  // namespace flue::io
