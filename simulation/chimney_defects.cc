#include "simulation/chimney_defects.h"

#include <cmath>

#include "simulation/chimney.h"
#include "simulation/chimney_angles.h"
#include "simulation/noise.h"

namespace flue::sim {

const char* ToString(DefectType type) {
  switch (type) {
    case DefectType::kCrack:
      return "crack";
    case DefectType::kMissingBrick:
      return "missing_brick";
    case DefectType::kSpalling:
      return "spalling";
  }
  return "?";
}

std::vector<Defect> GenerateDefects(const ChimneyParams& params, int count, std::uint64_t seed) {
  std::vector<Defect> defects;
  const Chimney plain(params, {});
  for (int i = 0; i < count; ++i) {
    auto u = [&](int k) { return Uniform(Hash(seed, static_cast<std::uint64_t>(i), k)); };
    Defect d;
    d.id = i + 1;
    d.type = static_cast<DefectType>(i % 3);
    const double theta = 0.3 + u(1) * (kTwoPi - 0.6);
    const double z = params.z_min_m + 0.6 + u(2) * (params.z_max_m - params.z_min_m - 1.2);
    const double radius = plain.MeanRadius(z);
    d.centre = {theta, z};
    if (d.type == DefectType::kCrack) {
      d.width_m = 0.002 + 0.008 * u(3);
      d.depth_m = 0.003 + 0.003 * u(4);
      Eigen::Vector2d q(theta * radius, z);
      d.polyline.push_back(q);
      const int segments = 6 + static_cast<int>(u(5) * 5);
      for (int k = 0; k < segments; ++k) {
        const double heading = M_PI / 2 + (u(10 + k) - 0.5) * 1.2;
        q += (0.03 + 0.05 * u(30 + k)) * Eigen::Vector2d(std::cos(heading), std::sin(heading));
        d.polyline.push_back(q);
      }
      Eigen::Vector2d lo = d.polyline[0], hi = d.polyline[0];
      for (const auto& v : d.polyline) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      d.theta_min = (lo.x() - d.width_m) / radius;
      d.theta_max = (hi.x() + d.width_m) / radius;
      d.z_min = lo.y() - d.width_m;
      d.z_max = hi.y() + d.width_m;
    } else {
      const bool missing = d.type == DefectType::kMissingBrick;
      const double half_w = missing ? 0.10 + 0.04 * u(3) : 0.05 + 0.07 * u(3);
      const double half_h = missing ? 0.03 + 0.01 * u(4) : 0.05 + 0.07 * u(4);
      d.depth_m = missing ? 0.02 + 0.03 * u(5) : 0.008 + 0.007 * u(5);
      d.theta_min = theta - half_w / radius;
      d.theta_max = theta + half_w / radius;
      d.z_min = z - half_h;
      d.z_max = z + half_h;
    }
    defects.push_back(d);
  }
  return defects;
}

}  // namespace flue::sim
