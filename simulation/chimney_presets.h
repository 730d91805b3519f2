#pragma once

// The chimney model's parameters (Chimney, chimney.h) and the named presets that fill them:
// resources/presets/chimney_<name>.yaml, embedded into flue at build time.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace flue::sim {

enum class ChimneyShape { kOctagon, kCone };
enum class Masonry { kStonework, kBrick };

// The presets' files describe each field with its unit; the defaults here are the industrial
// chimney's.
struct ChimneyParams {
  std::string preset;
  ChimneyShape shape = ChimneyShape::kCone;
  double inradius_bottom_m = 2.75;  // at z = 0
  double inradius_top_m = 2.2;      // at z = full_height_m
  double full_height_m = 98.0;
  double z_min_m = 0.0;  // the simulated section
  double z_max_m = 15.0;
  double ovality = 0.0;  // relative amplitude of cos(2 (theta - ovality_angle))
  double ovality_angle_rad = 0.0;
  Masonry masonry = Masonry::kBrick;
  double element_w_m = 0.25;  // brick or stone element, without joint
  double element_h_m = 0.065;
  double joint_m = 0.01;
  double joint_depth_m = 0.008;
  bool soot = false;
  std::optional<double> ladder_theta_rad;  // a steel ladder on the wall
  int rusty_panel = -1;                    // octagon panel of rusty sheet metal
  int door_panel = -1;                     // octagon panel with the entry door
  bool plain_white = false;                // flat white wall, no relief (calibration target)
  double grain = 0.36;                     // fine albedo texture (2 mm cells), relative amplitude
};

// The preset `name` from its embedded YAML file. Throws flue::InputError naming the presets for
// an unknown name.
ChimneyParams PresetParams(const std::string& name);
// "mockup" (the octagonal stonework mock-up), "industrial" (a conic brick chimney's lowest 15 m),
// "white" (a smooth white cylinder for vignetting tests).
std::vector<std::string> PresetNames();
// A chimney preset in the YAML of resources/presets/chimney_*.yaml: every field of ChimneyParams
// but `preset` (which is `name`), the ladder's angle in degrees (ladder_theta_deg), null for no
// ladder or panel. Throws flue::InputError naming the preset and the field (with its line) for a
// field that is missing, unknown, of the wrong type or out of range.
ChimneyParams ParseChimneyPreset(const std::string& name, std::string_view yaml_text);

}  // namespace flue::sim
