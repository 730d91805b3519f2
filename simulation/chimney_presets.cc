#include "simulation/chimney_presets.h"

#include <cmath>

#include "io/error.h"

namespace flue::sim {

std::vector<std::string> PresetNames() { return {"mockup", "industrial", "white"}; }

ChimneyParams PresetParams(const std::string& name) {
  ChimneyParams p;
  p.preset = name;
  if (name == "mockup") {
    // Octagonal mock-up: inradius 1.8 m, 4.4 m high, stonework of 1.0 x 0.5 m.
    p.shape = ChimneyShape::kOctagon;
    p.inradius_bottom_m = p.inradius_top_m = 1.8;
    p.full_height_m = p.z_max_m = 4.4;
    p.masonry = Masonry::kStonework;
    p.element_w_m = 0.99;
    p.element_h_m = 0.49;
    p.joint_depth_m = 0.006;
    p.rusty_panel = 5;
    p.door_panel = 2;
  } else if (name == "industrial") {
    // Conic brick chimney, 2.75 m inradius at the floor to 2.2 m at 98 m; a
    // 15 m section with soot, a ladder and 1.5 % ovality.
    p.shape = ChimneyShape::kCone;
    p.ovality = 0.015;
    p.ovality_angle_rad = 0.6;
    p.soot = true;
    p.ladder_theta_rad = 200.0 * M_PI / 180.0;
  } else if (name == "white") {
    p.shape = ChimneyShape::kCone;
    p.inradius_bottom_m = p.inradius_top_m = 1.8;
    p.full_height_m = p.z_max_m = 6.0;
    p.plain_white = true;
  } else {
    std::string names;
    for (const std::string& n : PresetNames()) names += (names.empty() ? "" : ", ") + n;
    throw InputError("unknown chimney preset '" + name + "' (presets: " + names + ")");
  }
  return p;
}

}  // namespace flue::sim
