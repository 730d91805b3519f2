#include "io/chimney_geometry.h"

namespace flue::io {

std::string ChimneyGeometry::Check() const {
  if (!(inradius_bottom_m > 0 && inradius_top_m > 0)) return "chimney inradii must be positive";
  if (!(height_m > 0)) return "chimney height must be positive";
  return {};
}

}  // namespace flue::io
