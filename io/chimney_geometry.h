#pragma once

// The few numbers that describe a chimney's inside: its shape for planning
// (coverage, reinspection) and its fitted axis (reconstruction's axis fit, the
// unwrapped wall's frame in wall.json). Chimney frame (ARCHITECTURE.md): origin
// on the axis at the floor, z up.

#include <string>

#include <Eigen/Geometry>

namespace flue::io {

enum class ChimneySection { kRound, kOctagonal };

struct ChimneyGeometry {
  ChimneySection section = ChimneySection::kRound;
  double inradius_bottom_m = 2.75;  // at the floor
  double inradius_top_m = 2.2;      // at height_m (a cone when different)
  double height_m = 98.0;

  // Radius of the inscribed circle at height z (linear taper).
  double InRadius(double z_m) const {
    return inradius_bottom_m + (inradius_top_m - inradius_bottom_m) * z_m / height_m;
  }
  // Empty when usable, else what is wrong.
  std::string Check() const;
};

// A fitted chimney axis in the frame of the points it was fitted to (the
// mesh's, the poses' world): recon::FitChimneyAxis makes it, wall.json keeps it.
struct ChimneyAxis {
  Eigen::Vector3d base{0, 0, 0};  // on the axis, at the lowest wall point's height
  Eigen::Vector3d axis{0, 0, 1};  // unit, pointing up
  double radius_m = 1;            // at `base`
  double taper = 0;               // radius change per metre along the axis (cone)
  double height_m = 0;            // extent of the points along the axis

  double RadiusAt(double h) const { return radius_m + taper * h; }
  // Chimney frame from the fit's input frame: `base` to the origin, the axis to
  // +z by the shortest rotation (Rodrigues).
  Eigen::Isometry3d ChimneyFromWorld() const;
};

}  // namespace flue::io
