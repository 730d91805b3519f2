#include "simulation/chimney.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Geometry>

#include "io/error.h"
#include "simulation/noise.h"

namespace flue::sim {

namespace {

constexpr double kTwoPi = 2 * M_PI;
constexpr double kPanelAngle = M_PI / 4;  // octagon
constexpr double kPanelsPerRadian = 4 / M_PI;
// Outward normals of the octagon's panels, panel i at theta = i pi/4.
const std::array<Eigen::Vector2d, 8> kPanelNormals = [] {
  std::array<Eigen::Vector2d, 8> n;
  for (int i = 0; i < 8; ++i) n[i] = {std::cos(i * kPanelAngle), std::sin(i * kPanelAngle)};
  return n;
}();
// The ladder's rails: their distance from its axis along the wall and their half width, m.
constexpr double kRailM = 0.2, kRailHalfWidthM = 0.02;
// Cells of the coarse noise fields, m.
constexpr double kSootCellM = 0.8, kRustCellM = 0.08, kBlotchCellM = 0.15;
// Salts keep the noise fields of different purposes independent.
constexpr std::uint64_t kGrainSalt = 11, kTintSalt = 12, kBlotchSalt = 13, kSootSalt = 14,
                        kRustSalt = 15;

constexpr double kInvTwoPi = 1 / kTwoPi;
// The relief's steps up to this long along a ray are bisected on local quadratics, down to
// this length.
constexpr double kLocalStepM = 0.02, kBisectedM = 10e-6;
// Angles here come from atan2 or small offsets of it: a floor is enough (fmod is slow).
double WrapAngle(double theta) { return theta - kTwoPi * FastFloor(theta * kInvTwoPi); }

// Signed difference a - b wrapped to [-pi, pi).
double AngleDiff(double a, double b) { return WrapAngle(a - b + M_PI) - M_PI; }

// One panel's plane against the nearest so far, for every ray of a batch (OctagonExit's
// comparison of fractions num / den). Selects, not branches, so that it vectorises.
FLUE_VECTOR_CLONES void NearerPanel(std::size_t n, const double* __restrict dx,
                                    const double* __restrict dy, const double* __restrict dz,
                                    double nx, double ny, double k, double num, double panel,
                                    double* __restrict best_num, double* __restrict best_den,
                                    double* __restrict best_panel) {
  for (std::size_t i = 0; i < n; ++i) {
    const double den = nx * dx[i] + ny * dy[i] - k * dz[i];
    const double r = best_num[i], q = best_den[i], b = best_panel[i];
    const bool take = (den > 0) & ((b < 0) | (num * q < r * den));  // bitwise: no branch
    best_num[i] = take ? num : r;
    best_den[i] = take ? den : q;
    best_panel[i] = take ? panel : b;
  }
}

// The ranges from the nearest panels' fractions; 0 where a ray leaves through no panel.
FLUE_VECTOR_CLONES void PanelRanges(std::size_t n, const double* __restrict dx,
                                    const double* __restrict dy,
                                    const double* __restrict best_panel,
                                    const double* __restrict best_den, double* __restrict range) {
  for (std::size_t i = 0; i < n; ++i) {
    const double a = dx[i] * dx[i] + dy[i] * dy[i];
    const bool ok = (best_panel[i] >= 0) & (range[i] > 0) & (a >= 1e-12);
    const double exit = range[i] / best_den[i];  // unused where not ok (0 / 0 there)
    range[i] = ok ? exit : 0;
  }
}

// The exits' angles around the axis, wrapped.
FLUE_VECTOR_CLONES void ExitAngles(std::size_t n, double ox, double oy, const double* __restrict dx,
                                   const double* __restrict dy, const double* __restrict range,
                                   double* __restrict theta) {
  for (std::size_t i = 0; i < n; ++i) {
    theta[i] = WrapAngle(FastAtan2(oy + range[i] * dy[i], ox + range[i] * dx[i]));
  }
}

// A round shape's normals at the exits (to the axis), and the residual's derivative there
// times `scale` / rho^5 (the cone's polynomial residual to the slope of rho - base).
FLUE_VECTOR_CLONES void RoundNormals(std::size_t n, double ox, double oy,
                                     const double* __restrict dx, const double* __restrict dy,
                                     const double* __restrict range, double scale, bool per_rho5,
                                     double* __restrict nx, double* __restrict ny,
                                     double* __restrict slope) {
  for (std::size_t i = 0; i < n; ++i) {
    const double x = ox + range[i] * dx[i], y = oy + range[i] * dy[i];
    const double w = x * x + y * y, inv_rho = 1 / std::sqrt(w);
    nx[i] = -x * inv_rho;
    ny[i] = -y * inv_rho;
    slope[i] *= per_rho5 ? scale * inv_rho / (w * w) : scale;
  }
}

// An octagon panel's slope at the exits: d/ds (rho - InRadius / cos phi) with
// cos phi = InRadius / rho, from the panel plane's approach rate.
FLUE_VECTOR_CLONES void PanelSlopes(std::size_t n, double ox, double oy, double oz,
                                    const double* __restrict dx, const double* __restrict dy,
                                    const double* __restrict dz, const double* __restrict range,
                                    const double* __restrict approach, double inradius_0,
                                    double inradius_per_m, double* __restrict slope) {
  for (std::size_t i = 0; i < n; ++i) {
    const double x = ox + range[i] * dx[i], y = oy + range[i] * dy[i];
    const double z = oz + range[i] * dz[i];
    slope[i] = approach[i] * std::sqrt(x * x + y * y) / (inradius_0 + inradius_per_m * z);
  }
}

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

double Chimney::BaseRadiusXY(double x, double y, double z) const {
  const double rho2 = x * x + y * y;
  double r = InRadius(z);
  if (params_.shape == ChimneyShape::kOctagon) {
    // r = inradius / cos(phi), cos(phi) = the largest projection on a panel normal / rho.
    constexpr double kC = 0.70710678118654752;
    const double best =
        std::max({std::abs(x), std::abs(y), std::abs(x + y) * kC, std::abs(x - y) * kC});
    r *= std::sqrt(rho2) / best;
  }
  if (params_.ovality != 0 && rho2 > 0) {
    // cos(2 (theta - a)) from cos 2 theta = (x^2 - y^2) / rho^2, sin 2 theta = 2 x y / rho^2.
    r *= 1 + params_.ovality * ((x * x - y * y) * cos_ovality_ + 2 * x * y * sin_ovality_) / rho2;
  }
  return r;
}

double Chimney::InRadius(double z) const { return params_.inradius_bottom_m + radius_per_m_ * z; }

double Chimney::MeanRadius(double z) const { return InRadius(z) * mean_factor_; }

double Chimney::BaseRadius(double theta, double z) const {
  double r = InRadius(z);
  if (params_.shape == ChimneyShape::kOctagon) {
    const double phi = theta - FastRound(theta * kPanelsPerRadian) * kPanelAngle;
    r /= std::cos(phi);
  }
  if (params_.ovality != 0)
    r *= 1 + params_.ovality * std::cos(2 * (theta - params_.ovality_angle_rad));
  return r;
}

Chimney::Course Chimney::CourseAt(std::int64_t row) const {
  if (row >= 0 && row < static_cast<std::int64_t>(courses_.size())) return courses_[row];
  return ComputeCourse(row);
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

bool Chimney::ShapeExit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHint* hint,
                        double* range, double* dresidual) const {
  const double a = d.x() * d.x() + d.y() * d.y();
  const double b = 2 * (o.x() * d.x() + o.y() * d.y());
  const double c0 = o.x() * o.x() + o.y() * o.y();
  // Where the ray leaves a cylinder of radius r (from inside: the larger root).
  auto cylinder_exit = [&](double r) {
    const double disc = b * b - 4 * a * (c0 - r * r);
    return disc < 0 ? -1.0 : (-b + std::sqrt(disc)) / (2 * a);
  };
  // The residual of the base shape along the ray and its derivative, for Newton's method.
  // A cone's, with its ovality, has a polynomial form: with w = rho^2, q = rho^2 cos 2(theta - a)
  // and base = R (1 + e q / w), rho = base is w^3 = R^2 t^2 with t = w + e q, and
  // w^3 - R^2 t^2 = rho^4 (rho - base) (rho + base). Scaled by the section's 2 R^5 it reads in
  // metres near the wall (to the fifth power of the radii's ratio: the tolerance only).
  // Other shapes: rho - base radius, its derivative by a central difference.
  const bool polynomial = params_.shape == ChimneyShape::kCone;
  const double e = params_.ovality, k = radius_per_m_;
  auto residual = [&](double s, double* derivative) {
    if (!polynomial) {
      *derivative = BaseSlope(o, d, s);
      return BaseResidual(o, d, s);
    }
    const double x = o.x() + s * d.x(), y = o.y() + s * d.y();
    const double w = x * x + y * y, dw = 2 * (x * d.x() + y * d.y());
    const double r = InRadius(o.z() + s * d.z()), dr = k * d.z();
    const double q = (x * x - y * y) * cos_ovality_ + 2 * x * y * sin_ovality_;
    const double dq =
        2 * ((x * d.x() - y * d.y()) * cos_ovality_ + (x * d.y() + y * d.x()) * sin_ovality_);
    const double t = w + e * q, dt = dw + e * dq;
    *derivative = (3 * w * w * dw - 2 * r * t * (dr * t + r * dt)) * residual_scale_;
    return (w * w * w - r * r * t * t) * residual_scale_;
  };
  const bool from_hint = hint != nullptr && hint->range_m > 0;
  double s = 0;
  if (from_hint) {
    // The neighbouring rays' exits extrapolated.
    s = hint->previous_range_m > 0 ? 2 * hint->range_m - hint->previous_range_m : hint->range_m;
  } else {
    // Two cylinder exits: the mean radius, then the radius found there (already second-order
    // close for a smooth wall).
    const double s0 =
        cylinder_exit(MeanRadius(std::clamp(o.z(), params_.z_min_m, params_.z_max_m)));
    if (s0 < 0) {
      if (hint != nullptr) *hint = {};
      return false;
    }
    const Eigen::Vector3d p0 = o + s0 * d;
    s = cylinder_exit(BaseRadiusXY(p0.x(), p0.y(), p0.z()));
    if (s < 0) s = s0;
  }
  // Converged when a step is below 0.1 mm: Newton's error after it is at most ~3.5 / m (the
  // residual's second derivative over twice its first, for rays not grazing the wall) times
  // the step squared, < 0.04 um. The derivative, from before the last step, is the relief's
  // slope; a search from the neighbours' exits ends with steps of ~10 um, a fresh one goes on
  // to 0.1 um so that its slope is as close. From inside, the residual grows along the ray at
  // the exit.
  const double converged_step_m = from_hint ? 1e-4 : 1e-7;
  bool converged = false;
  double derivative = 0;
  for (int i = 0; i < 12 && !converged; ++i) {
    const double g = residual(s, &derivative);
    if (!(derivative > 0)) break;
    const double step = g / derivative;
    s -= step;
    converged = std::abs(step) < converged_step_m;
  }
  if (!(converged && s > 0)) {
    if (hint == nullptr) return false;
    *hint = {};
    // Across a kink of the shape the neighbours mislead: start afresh.
    return from_hint && ShapeExit(o, d, hint, range, dresidual);
  }
  *range = s;
  *dresidual = derivative;
  if (hint != nullptr) {
    hint->previous_range_m = hint->range_m;
    hint->range_m = s;
  }
  return true;
}

double Chimney::BaseResidual(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double s) const {
  const Eigen::Vector3d p = o + s * d;
  return std::sqrt(p.x() * p.x() + p.y() * p.y()) - BaseRadiusXY(p.x(), p.y(), p.z());
}

double Chimney::BaseSlope(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double s) const {
  // A central difference: smooth along a ray within a panel, so 10 um steps give it to ~1e-10.
  constexpr double kStep = 1e-5;
  return (BaseResidual(o, d, s + kStep) - BaseResidual(o, d, s - kStep)) / (2 * kStep);
}

void RayBatch::Resize(std::size_t n) {
  for (auto* v : {&dx, &dy, &dz, &range, &theta, &slope, &nx, &ny, &approach}) v->resize(n);
  panel.resize(n);
}

std::optional<WallHit> Chimney::Intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                          RayHint* hint) const {
  // A batch of one ray.
  thread_local RayBatch one;
  one.Resize(1);
  one.dx[0] = d.x();
  one.dy[0] = d.y();
  one.dz[0] = d.z();
  RayHint fresh;
  Exits(o, &one, hint != nullptr ? hint : &fresh);
  return IntersectAt(o, d, one, 0);
}

std::optional<WallHit> Chimney::IntersectAt(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                            const RayBatch& batch, std::size_t i) const {
  if (!(batch.range[i] > 0)) return std::nullopt;
  return FromBaseExit(o, d, batch.range[i], batch.theta[i], batch.slope[i],
                      {batch.nx[i], batch.ny[i], 0});
}

void Chimney::BaseExits(const Eigen::Vector3d& o, RayBatch* batch) const {
  RayHint hint;
  Exits(o, batch, &hint);
}

void Chimney::Exits(const Eigen::Vector3d& o, RayBatch* batch, RayHint* hint) const {
  // The loops below run over the rays with selects instead of branches, so that a compiler
  // can vectorise them.
  const std::size_t n = batch->dx.size();
  const double* __restrict dx = batch->dx.data();
  const double* __restrict dy = batch->dy.data();
  const double* __restrict dz = batch->dz.data();
  double* __restrict range = batch->range.data();
  double* __restrict approach = batch->approach.data();
  double* __restrict slope = batch->slope.data();
  double* __restrict nx = batch->nx.data();
  double* __restrict ny = batch->ny.data();
  double* __restrict theta = batch->theta.data();
  int* __restrict panel = batch->panel.data();
  const double ox = o.x(), oy = o.y(), oz = o.z();
  if (octagon_exact_) {
    // The nearest panel plane that the ray leaves through, panel by panel over all rays (the
    // comparison of fractions num / den); the panel is kept as a double in `theta` until the
    // end, so that every array in the loop has one width.
    const double k = radius_per_m_, r_origin = InRadius(oz);
    double* best_panel = theta;
    for (std::size_t i = 0; i < n; ++i) {
      range[i] = 0;  // the best numerator until the division below
      approach[i] = 0;
      best_panel[i] = -1;
    }
    for (int j = 0; j < 8; ++j) {
      const double px = kPanelNormals[j].x(), py = kPanelNormals[j].y();
      NearerPanel(n, dx, dy, dz, px, py, k, r_origin - (px * ox + py * oy), j, range, approach,
                  best_panel);
    }
    PanelRanges(n, dx, dy, best_panel, approach, range);
    for (std::size_t i = 0; i < n; ++i) {
      panel[i] = static_cast<int>(best_panel[i]);
      const int j = panel[i] < 0 ? 0 : panel[i];
      nx[i] = -kPanelNormals[j].x();
      ny[i] = -kPanelNormals[j].y();
    }
    PanelSlopes(n, ox, oy, oz, dx, dy, dz, range, approach, params_.inradius_bottom_m,
                radius_per_m_, slope);
    ExitAngles(n, ox, oy, dx, dy, range, theta);
    return;
  }
  // Other shapes: the hinted search. Each ray starts from the exits of the rays kLanes and
  // 2 kLanes before it, so that kLanes searches are independent and overlap in the CPU (one
  // chain of hints along the row waited on every search).
  constexpr std::size_t kLanes = 4;
  std::array<RayHint, kLanes> lanes;
  RayHint* hints = n == 1 ? hint : lanes.data();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d(dx[i], dy[i], dz[i]);
    double s = 0, dresidual = 0;
    const bool ok = dx[i] * dx[i] + dy[i] * dy[i] >= 1e-12 &&
                    ShapeExit(o, d, &hints[i % kLanes], &s, &dresidual);
    range[i] = ok ? s : 0;
    slope[i] = dresidual;
  }
  // The cone's residual has the derivative 2 rho^5 (rho - base)' * scale at the exit.
  const bool polynomial = params_.shape == ChimneyShape::kCone;
  RoundNormals(n, ox, oy, dx, dy, range, polynomial ? 1 / (2 * residual_scale_) : 1, polynomial, nx,
               ny, slope);
  ExitAngles(n, ox, oy, dx, dy, range, theta);
  if (params_.shape == ChimneyShape::kOctagon) {
    for (std::size_t i = 0; i < n; ++i) {  // the panel's normal
      const int j = static_cast<int>(FastRound(theta[i] * kPanelsPerRadian)) % 8;
      nx[i] = -kPanelNormals[j].x();
      ny[i] = -kPanelNormals[j].y();
    }
  }
}

template <typename Residual>
bool Chimney::BrickEdgeCrossing(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double s_base,
                                double theta, double dtheta, double c_theta, const Residual& f,
                                double* lo, double* hi) const {
  const auto& p = params_;
  const double t_lo = *lo - s_base, t_hi = *hi - s_base;
  // The angle along the step, theta + dtheta t + c t^2: monotone, and clear of the seam.
  const double rate_lo = dtheta + 2 * c_theta * t_lo, rate_hi = dtheta + 2 * c_theta * t_hi;
  const double theta_lo = theta + t_lo * (dtheta + c_theta * t_lo);
  const double theta_hi = theta + t_hi * (dtheta + c_theta * t_hi);
  if (!(rate_lo * rate_hi > 0) || std::min(theta_lo, theta_hi) < 0 ||
      std::max(theta_lo, theta_hi) >= kTwoPi) {
    return false;
  }
  std::array<double, 16> edges;
  std::size_t count = 0;
  auto add = [&](double s) {
    if (s > *lo && s < *hi && count < edges.size()) edges[count++] = s;
  };
  const double row_h = p.element_h_m + p.joint_m;
  const double zl_lo = o.z() + *lo * d.z() - p.z_min_m, zl_hi = o.z() + *hi * d.z() - p.z_min_m;
  const auto row_first = FloorToInt(std::min(zl_lo, zl_hi) * rows_per_m_);
  const auto row_last = FloorToInt(std::max(zl_lo, zl_hi) * rows_per_m_);
  if (row_last - row_first > 2) return false;
  for (auto row = row_first; row <= row_last + 1; ++row) {
    // A course's joint: z_min + row row_h up to a joint higher.
    if (d.z() != 0) {
      for (const double edge : {row * row_h, row * row_h + p.joint_m})
        add((edge - (o.z() - p.z_min_m)) / d.z());
    }
  }
  for (auto row = row_first; row <= row_last; ++row) {
    // A brick's joint: shifted from b angular to a joint further, shifted = theta + the course's
    // offset; where the angle meets an edge, by one Newton step on the quadratic.
    const Course course = CourseAt(row);
    const double shift = row % 2 ? course.angular / 2 : 0;
    const double joint = p.joint_m / course.radius;
    const auto b_first =
        FloorToInt((std::min(theta_lo, theta_hi) + shift - joint) * course.per_radian);
    const auto b_last = FloorToInt((std::max(theta_lo, theta_hi) + shift) * course.per_radian);
    if (b_last - b_first > 2) return false;
    for (auto b = b_first; b <= b_last; ++b) {
      for (const double edge : {b * course.angular, b * course.angular + joint}) {
        const double q = edge - shift - theta;
        const double t0 = q / dtheta;
        add(s_base + t0 - (t0 * (dtheta + c_theta * t0) - q) / (dtheta + 2 * c_theta * t0));
      }
    }
  }
  std::sort(edges.begin(), edges.begin() + count);
  constexpr double kPastM = 2e-6;  // along the ray: past the edge, not on it
  for (std::size_t i = 0; i < count; ++i) {
    const double past = edges[i] + kPastM;
    if (past < *hi && f(past) >= 0) {
      *lo = edges[i] - kPastM;
      *hi = past;
      return true;
    }
  }
  return false;
}

std::optional<WallHit> Chimney::FromBaseExit(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                             double s_base, double theta, double base_slope,
                                             const Eigen::Vector3d& normal) const {
  Eigen::Vector3d p = o + s_base * d;
  // The relief (radial depth) moves the hit along the ray by depth / slope, with
  // the slope of the base residual, d/ds (rho - base). Where the moved point has
  // another depth the ray met the side of a step (a joint's edge, a ladder
  // rail): bisect f(s) = rho - base - depth between the two points for it.
  WallSample sample = Surface(theta, p.z());
  if (sample.depth_m != 0) {
    const double slope = std::max(0.2, base_slope != 0 ? base_slope : std::abs(d.dot(normal)));
    const double s_moved = s_base + sample.depth_m / slope;
    const Eigen::Vector3d moved = o + s_moved * d;
    const double theta_moved = WrapAngle(FastAtan2(moved.y(), moved.x()));
    const WallSample there = Surface(theta_moved, moved.z());
    if (there.depth_m == sample.depth_m) {
      p = moved;
      theta = theta_moved;
      sample = there;
    } else {
      // Free space before the wall (f < 0), material after it. Over a joint's step (~1 cm)
      // the angle and the base residual along the ray are smooth: quadratics through their
      // values at both ends and their derivatives at the base exit (to ~0.1 um), so that the
      // bisection reads only the depth. Longer steps (a ladder, a missing brick) are bisected
      // on the exact values.
      const double span = s_moved - s_base;
      const bool local = std::abs(span) < kLocalStepM;
      // Where neither a defect nor the ladder is near, the depth is the masonry's.
      const bool masonry_only = local && MasonryOnlyNear(theta, p.z());
      const double dtheta = (p.x() * d.y() - p.y() * d.x()) / (p.x() * p.x() + p.y() * p.y());
      const double c_theta = (AngleDiff(theta_moved, theta) - dtheta * span) / (span * span);
      const double c_residual = (BaseResidual(o, d, s_moved) - base_slope * span) / (span * span);
      auto f = [&](double s) {
        const double t = s - s_base;
        if (!local) {
          const Eigen::Vector3d q = o + s * d;
          return BaseResidual(o, d, s) - Depth(WrapAngle(FastAtan2(q.y(), q.x())), q.z());
        }
        const double at_theta = theta + t * (dtheta + c_theta * t), at_z = o.z() + s * d.z();
        return t * (base_slope + c_residual * t) -
               (masonry_only ? Masonry<false>(WrapAngle(at_theta), at_z).depth_m
                             : Depth(at_theta, at_z));
      };
      double lo = std::min(s_base, s_moved), hi = std::max(s_base, s_moved);
      // Brickwork alone changes its depth only at the joints' edges: planes of constant z and
      // of constant theta, crossed where the ray's z (linear) or its angle (the quadratic)
      // reaches them. The first edge with material past it is the hit; bisected otherwise.
      const bool crossed = masonry_only && params_.masonry == Masonry::kBrick &&
                           BrickEdgeCrossing(o, d, s_base, theta, dtheta, c_theta, f, &lo, &hi);
      // A long step is halved 10 times (to 1/1024 of it: ~50 um for a missing brick at a
      // slant, well under a pixel), a local one down to kBisectedM.
      const int halvings = local ? 40 : 10;
      const double bisected = local ? kBisectedM : 0;
      for (int i = 0; i < halvings && !crossed && hi - lo > bisected; ++i) {
        const double mid = 0.5 * (lo + hi);
        (f(mid) < 0 ? lo : hi) = mid;
      }
      p = o + hi * d;
      theta = WrapAngle(FastAtan2(p.y(), p.x()));
      sample = Surface(theta, p.z());
    }
  }
  const double s = (p - o).dot(d);
  if (p.z() < params_.z_min_m || p.z() > params_.z_max_m || s <= 0) return std::nullopt;
  return WallHit{p, normal, theta, p.z(), s, sample.albedo};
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
