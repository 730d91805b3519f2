#pragma once

// The few numbers that describe a chimney's inside for planning: shared by
// planning (coverage, reinspection) and reconstruction (the fitted shape).
// Chimney frame (ARCHITECTURE.md): origin on the axis at the floor, z up.

#include <string>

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

}  // namespace flue::io
