#pragma once

// The chimney model's parameters (Chimney, chimney.h) and the named presets that fill them.

#include <optional>
#include <string>
#include <vector>

namespace flue::sim {

enum class ChimneyShape { kOctagon, kCone };
enum class Masonry { kStonework, kBrick };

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

// "mockup", "industrial", "white" (a smooth white cylinder for vignetting tests).
// Throws flue::InputError naming the presets for an unknown name.
ChimneyParams PresetParams(const std::string& name);
std::vector<std::string> PresetNames();

}  // namespace flue::sim
