// The relief and albedo of the chimney's wall at (theta, z): masonry, soot, the ladder and the
// defects (with the index that finds the defects near a point).

#include <algorithm>
#include <cmath>

#include "simulation/chimney.h"
#include "simulation/chimney_angles.h"
#include "simulation/noise.h"

namespace flue::sim {

namespace {

// The ladder's rails: their distance from its axis along the wall and their half width, m.
constexpr double kRailM = 0.2, kRailHalfWidthM = 0.02;
// Cells of the coarse noise fields, m.
constexpr double kSootCellM = 0.8, kRustCellM = 0.08, kBlotchCellM = 0.15;
// Salts keep the noise fields of different purposes independent.
constexpr std::uint64_t kGrainSalt = 11, kTintSalt = 12, kBlotchSalt = 13, kSootSalt = 14,
                        kRustSalt = 15;

Eigen::Vector3f Scaled(const Eigen::Vector3f& c, double s) { return c * static_cast<float>(s); }

// Fine texture (2 mm cells) that feature detectors can hold on to; mean 1.
double Grain(double amplitude, double arc, double z) {
  const double u = UniformAt(FloorToInt(arc * 500), FloorToInt(z * 500), kGrainSalt);
  return 1 + amplitude * (u - 0.5);
}

double DistanceToPolyline(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& line) {
  double best = 1e9;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const Eigen::Vector2d ab = line[i] - line[i - 1];
    const double t = std::clamp((p - line[i - 1]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (line[i - 1] + t * ab - p).norm());
  }
  return best;
}

}  // namespace

void Chimney::IndexDefects() {
  defect_cells_.clear();
  if (defects_.size() > 64) return;  // Surface tests each defect
  const auto& p = params_;
  cell_rows_ = std::max(1, static_cast<int>(std::ceil((p.z_max_m - p.z_min_m) / kCellM)));
  defect_cells_.assign(static_cast<std::size_t>(cell_rows_) * kCellColumns, 0);
  for (std::size_t i = 0; i < defects_.size(); ++i) {
    const Defect& d = defects_[i];
    // A cell more on every side: a point on the box's edge may round into the next cell.
    const int r0 = std::max(0, CellRow(d.z_min) - 1);
    const int r1 = std::min(cell_rows_ - 1, CellRow(d.z_max) + 1);
    // Columns of the bounding box, which may reach across theta = 0.
    const auto c0 = FloorToInt(d.theta_min * (kCellColumns / kTwoPi)) - 1;
    const auto c1 = FloorToInt(d.theta_max * (kCellColumns / kTwoPi)) + 1;
    for (int r = r0; r <= r1; ++r) {
      for (auto c = c0; c <= std::min(c1, c0 + kCellColumns - 1); ++c) {
        const auto wrapped = ((c % kCellColumns) + kCellColumns) % kCellColumns;
        defect_cells_[static_cast<std::size_t>(r) * kCellColumns + wrapped] |= std::uint64_t{1}
                                                                               << i;
      }
    }
  }
}

int Chimney::CellRow(double z) const {
  return static_cast<int>(
      std::clamp<std::int64_t>(FloorToInt((z - params_.z_min_m) * (1 / kCellM)), -1, cell_rows_));
}

void Chimney::TabulateNoise() {
  const auto& p = params_;
  // The coarse noise fields' lattices over the section (one cell more on every side): x in
  // metres along the arc (soot) or across a panel (stonework), z the height.
  const double r_max = std::max(InRadius(p.z_min_m), InRadius(p.z_max_m));
  auto table = [&](double x_lo, double x_hi, double cell_m, std::uint64_t salt) {
    const auto i0 = FloorToInt(x_lo / cell_m) - 1, i1 = FloorToInt(x_hi / cell_m) + 2;
    const auto j0 = FloorToInt(p.z_min_m / cell_m) - 1, j1 = FloorToInt(p.z_max_m / cell_m) + 2;
    return LatticeTable(i0, j0, i1 - i0 + 1, j1 - j0 + 1, salt);
  };
  soot_noise_ = table(0, kTwoPi * r_max * mean_factor_, kSootCellM, kSootSalt);
  const double half_panel = r_max * std::tan(kPanelAngle / 2);
  rust_noise_ = table(-half_panel, half_panel, kRustCellM, kRustSalt);
  for (int panel = 0; panel < 8; ++panel) {
    blotch_noise_[panel] = table(-half_panel, half_panel, kBlotchCellM, kBlotchSalt + panel);
  }
}

template <bool kAlbedo>
WallSample Chimney::Masonry(double theta, double z) const {
  const auto& p = params_;
  const double zl = z - p.z_min_m;
  const double arc = theta * MeanRadius(z);
  WallSample s;
  const Eigen::Vector3f mortar(0.72f, 0.70f, 0.64f);
  const double row_h = p.element_h_m + p.joint_m;
  const auto row = FloorToInt(zl * rows_per_m_);
  const double local_z = zl - row * row_h;
  if (p.masonry == Masonry::kStonework) {
    const double nearest = FastRound(theta * kPanelsPerRadian);
    const auto panel = static_cast<int>(nearest) % 8;
    const double t = InRadius(z) * TanNearZero(theta - nearest * kPanelAngle);
    if (panel == p.rusty_panel) {
      if constexpr (kAlbedo) {
        s.albedo = Scaled({0.48f, 0.26f, 0.13f},
                          (0.6 + 0.5 * ValueNoiseOf(t / kRustCellM, z / kRustCellM, rust_noise_)) *
                              Grain(p.grain, arc, z));
      }
      return s;
    }
    if (panel == p.door_panel && std::abs(t) < 0.46 && zl < 2.01) {
      const bool gap = std::abs(t) > 0.45 || zl > 2.0;
      s.depth_m = gap ? 0.05 : 0.03;
      if constexpr (kAlbedo) {
        s.albedo = gap ? Eigen::Vector3f(0.1f, 0.1f, 0.1f)
                       : Scaled({0.30f, 0.31f, 0.33f}, Grain(p.grain, arc, z));
      }
      return s;
    }
    const double pitch = p.element_w_m + p.joint_m;
    const double shifted = t + 10 * pitch + (row % 2 ? pitch / 2 : 0);
    const auto col = FloorToInt(shifted / pitch);
    if (shifted - col * pitch < p.joint_m || local_z < p.joint_m) {
      s.depth_m = p.joint_depth_m;
      if constexpr (kAlbedo) s.albedo = Scaled(mortar, Grain(p.grain, arc, z));
      return s;
    }
    if constexpr (!kAlbedo) return s;
    const double tint = 0.8 + 0.3 * UniformAt(panel * std::int64_t{1000} + row, col, kTintSalt);
    const double blotch =
        0.85 + 0.3 * ValueNoiseOf(t / kBlotchCellM, z / kBlotchCellM, blotch_noise_[panel]);
    s.albedo = Scaled({0.60f, 0.57f, 0.50f}, tint * blotch * Grain(p.grain, arc, z));
    return s;
  }
  // Bricks in running bond; a whole number of bricks per course, so no seam.
  const Course course = CourseAt(row);
  const double r_course = course.radius;
  const std::int64_t n = course.bricks;
  const double angular = course.angular;
  const double shifted = theta + (row % 2 ? angular / 2 : 0);
  const auto brick = FloorToInt(shifted * course.per_radian);
  if ((shifted - brick * angular) * r_course < p.joint_m || local_z < p.joint_m) {
    s.depth_m = p.joint_depth_m;
    if constexpr (kAlbedo) s.albedo = Scaled(mortar, Grain(p.grain, arc, z));
    return s;
  }
  if constexpr (!kAlbedo) return s;
  // theta is wrapped, so 0 <= brick <= n (n: the half brick past the seam is brick 0).
  const double tint = 0.75 + 0.35 * UniformAt(row, brick >= n ? brick - n : brick, kTintSalt);
  s.albedo = Scaled({0.55f, 0.25f, 0.17f}, tint * Grain(p.grain, arc, z));
  return s;
}

template <bool kAlbedo>
WallSample Chimney::Sample(double theta, double z) const {
  theta = WrapAngle(theta);
  const auto& p = params_;
  if (p.plain_white) return {0.0, Eigen::Vector3f(0.8f, 0.8f, 0.8f)};
  WallSample s = Masonry<kAlbedo>(theta, z);
  const double radius = MeanRadius(z);
  if (kAlbedo && p.soot) {
    const double amount = std::min(1.0, 0.3 + (z - p.z_min_m) * 0.125);
    s.albedo *= static_cast<float>(
        1 - 0.55 * amount *
                ValueNoiseOf(theta * radius * (1 / kSootCellM), z * (1 / kSootCellM), soot_noise_));
  }
  if (p.ladder_theta_rad) {
    const double ds = AngleDiff(theta, *p.ladder_theta_rad) * radius;
    const bool rail = std::abs(std::abs(ds) - kRailM) < kRailHalfWidthM;
    const double zl = z - p.z_min_m;
    const bool rung = std::abs(ds) < kRailM && zl - 0.3 * FastFloor(zl * (1 / 0.3)) < 0.025;
    if (rail || rung) {
      s.depth_m = rail ? -0.10 : -0.08;
      if constexpr (kAlbedo)
        s.albedo = Scaled({0.33f, 0.34f, 0.36f}, Grain(p.grain, theta * radius, z));
      return s;
    }
  }
  // The defects whose bounding boxes touch this cell of the wall (all without the index).
  std::uint64_t near = ~std::uint64_t{0};
  if (!defect_cells_.empty()) {
    const int row = std::clamp(CellRow(z), 0, cell_rows_ - 1);
    const auto column =
        std::min<std::int64_t>(FloorToInt(theta * (kCellColumns / kTwoPi)), kCellColumns - 1);
    near = defect_cells_[static_cast<std::size_t>(row) * kCellColumns + column];
  }
  for (std::size_t i = 0; i < defects_.size(); ++i) {
    if (i < 64) {
      if ((near >> i) == 0) break;
      if (((near >> i) & 1) == 0) continue;
    }
    const Defect& d = defects_[i];
    // A defect may reach across theta = 0 (theta_min < 0 or theta_max > 2 pi).
    double t = theta;
    if (t > d.theta_max) t -= kTwoPi;
    if (t < d.theta_min) t += kTwoPi;
    if (t < d.theta_min || t > d.theta_max || z < d.z_min || z > d.z_max) continue;
    const Eigen::Vector2d at(t * radius, z);
    switch (d.type) {
      case DefectType::kCrack:
        if (DistanceToPolyline(at, d.polyline) < d.width_m / 2) {
          s.depth_m += d.depth_m;
          if constexpr (kAlbedo) s.albedo *= 0.25f;
        }
        break;
      case DefectType::kMissingBrick:
        s.depth_m = d.depth_m;
        if constexpr (kAlbedo) s.albedo = Scaled({0.35f, 0.30f, 0.27f}, Grain(p.grain, at.x(), z));
        break;
      case DefectType::kSpalling: {
        const double ea = (d.theta_max - d.theta_min) / 2, ez = (d.z_max - d.z_min) / 2;
        const double q =
            std::pow((t - d.centre.x()) / ea, 2) + std::pow((z - d.centre.y()) / ez, 2);
        if (q < 1) {
          s.depth_m = d.depth_m * (0.6 + 0.4 * ValueNoise(at.x() / 0.02, z / 0.02, d.id));
          if constexpr (kAlbedo)
            s.albedo = Scaled({0.78f, 0.72f, 0.64f}, Grain(p.grain, at.x(), z));
        }
        break;
      }
    }
  }
  return s;
}

bool Chimney::MasonryOnlyNear(double theta, double z) const {
  const auto& p = params_;
  if (p.plain_white || defect_cells_.empty()) return false;
  // Cells hold the defects whose boxes come within a cell (0.25 m) of them.
  const int row = std::clamp(CellRow(z), 0, cell_rows_ - 1);
  const auto column = std::min<std::int64_t>(FloorToInt(WrapAngle(theta) * (kCellColumns / kTwoPi)),
                                             kCellColumns - 1);
  if (defect_cells_[static_cast<std::size_t>(row) * kCellColumns + column] != 0) return false;
  // A local step of the relief is 2 cm long at most: 5 cm clear of the ladder's rails.
  return !p.ladder_theta_rad || std::abs(AngleDiff(theta, *p.ladder_theta_rad)) * MeanRadius(z) >
                                    kRailM + kRailHalfWidthM + 0.05;
}

WallSample Chimney::Surface(double theta, double z) const { return Sample<true>(theta, z); }

double Chimney::Depth(double theta, double z) const { return Sample<false>(theta, z).depth_m; }

// FromBaseExit's search reads the masonry alone where MasonryOnlyNear.
template WallSample Chimney::Masonry<false>(double theta, double z) const;

}  // namespace flue::sim
