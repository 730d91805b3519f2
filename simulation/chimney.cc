#include "simulation/chimney.h"

#include <algorithm>
#include <cmath>

#include "simulation/chimney_angles.h"

namespace flue::sim {

Chimney::Chimney(ChimneyParams params, std::vector<Defect> defects)
    : params_(std::move(params)), defects_(std::move(defects)) {
  const auto& p = params_;
  if (p.shape == ChimneyShape::kOctagon) {
    // Mean of sec(phi) over one panel, |phi| <= pi/8.
    const double h = M_PI / 8;
    mean_factor_ = std::log(1 / std::cos(h) + std::tan(h)) / h;
  }
  octagon_exact_ = p.shape == ChimneyShape::kOctagon && p.ovality == 0;
  cos_ovality_ = std::cos(2 * p.ovality_angle_rad);
  sin_ovality_ = std::sin(2 * p.ovality_angle_rad);
  radius_per_m_ = (p.inradius_top_m - p.inradius_bottom_m) / p.full_height_m;
  rows_per_m_ = 1 / (p.element_h_m + p.joint_m);
  const double r_mid = InRadius((p.z_min_m + p.z_max_m) / 2);
  residual_scale_ = 0.5 / (r_mid * r_mid * r_mid * r_mid * r_mid);
  const auto rows = static_cast<std::int64_t>((p.z_max_m - p.z_min_m) * rows_per_m_) + 2;
  for (std::int64_t row = 0; row < rows; ++row) courses_.push_back(ComputeCourse(row));
  IndexDefects();
  TabulateNoise();
}

Chimney::Course Chimney::ComputeCourse(std::int64_t row) const {
  Course c;
  const auto& p = params_;
  c.radius = InRadius(p.z_min_m + (static_cast<double>(row) + 0.5) * (p.element_h_m + p.joint_m));
  c.bricks =
      std::max<std::int64_t>(8, std::llround(kTwoPi * c.radius / (p.element_w_m + p.joint_m)));
  c.angular = kTwoPi / static_cast<double>(c.bricks);
  c.per_radian = static_cast<double>(c.bricks) / kTwoPi;
  return c;
}

Eigen::Vector3d Chimney::PointAt(double theta, double z) const {
  const double r = Radius(theta, z);
  return {r * std::cos(theta), r * std::sin(theta), z};
}

}  // namespace flue::sim
