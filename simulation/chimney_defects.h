#pragma once

// Defects in the simulated wall (cracks, missing bricks, spalling): what the
// ground truth lists and the chimney's surface carves into the relief.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "simulation/chimney_presets.h"

namespace flue::sim {

enum class DefectType { kCrack, kMissingBrick, kSpalling };
const char* ToString(DefectType type);

struct Defect {
  int id = 0;
  DefectType type = DefectType::kCrack;
  // Bounding box in wall coordinates: theta in radians, z in metres.
  double theta_min = 0, theta_max = 0, z_min = 0, z_max = 0;
  double depth_m = 0.003;
  double width_m = 0.004;                 // cracks: opening
  std::vector<Eigen::Vector2d> polyline;  // cracks: (arc m, z m) at the mean radius
  Eigen::Vector2d centre{0, 0};           // (theta, z)
};

// Random defects of every type, placed on the wall with `seed`.
std::vector<Defect> GenerateDefects(const ChimneyParams& params, int count, std::uint64_t seed);

}  // namespace flue::sim
