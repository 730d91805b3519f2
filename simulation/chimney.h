#pragma once

// Ground-truth chimney: geometry and albedo as one function of the wall
// coordinates (theta, z), so the rendered images, the ground-truth mesh and the
// defect list all come from the same model.
//
// Chimney frame (ARCHITECTURE.md): origin on the axis at the floor, z up along
// the axis, theta counter-clockwise from +x seen from above, seam at theta = 0.
// The wall is a radial height field r(theta, z) = base(theta, z) + depth(theta, z):
// the base shape (octagon or cone, with ovality) plus the relief, whose depth is
// positive into the wall (away from the axis) and negative for what stands out
// of it (a ladder). Unwrapped u = theta * MeanRadius(z), v = z.
//
// The model's files: chimney.cc (construction, courses), chimney_base_shape.cc (the base shape
// and where rays leave it), chimney_surface.cc (relief and albedo), chimney_intersect.cc (a
// ray's hit on the relief); its parameters and presets in chimney_presets.h, its defects in
// chimney_defects.h.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "simulation/chimney_defects.h"
#include "simulation/chimney_presets.h"
#include "simulation/noise.h"

namespace flue::sim {

struct WallSample {
  double depth_m = 0;      // relief, + into the wall
  Eigen::Vector3f albedo;  // linear RGB in [0, 1]
};

struct WallHit {
  Eigen::Vector3d point;   // chimney frame
  Eigen::Vector3d normal;  // of the base shape, pointing to the axis
  double theta = 0, z = 0, range_m = 0;
  Eigen::Vector3f albedo;
};

// What the ray caster knows from the rays before this one in an image row: where they left the
// base shape (a start for the next ray's search).
struct RayHint {
  double range_m = 0;  // 0: none
  double previous_range_m = 0;
};

// Rays from one origin whose base-shape exits are found together (Chimney::BaseExits): the
// renderer's image row, in loops a compiler vectorises.
struct RayBatch {
  std::vector<double> dx, dy, dz;  // unit directions, set by the caller
  std::vector<double> range;       // out: > 0 found, 0 where the ray meets no wall
  // out, where range > 0: the exit's theta (wrapped); d/ds of (rho - base radius) there; the
  // base shape's normal there (horizontal, to the axis).
  std::vector<double> theta, slope, nx, ny;
  std::vector<double> approach;  // BaseExits' own: an octagon panel plane's d/ds of distance
  std::vector<int> panel;        // BaseExits' own: the octagon's panel, -1 none
  void Resize(std::size_t n);
};

class Chimney {
 public:
  Chimney(ChimneyParams params, std::vector<Defect> defects);

  const ChimneyParams& params() const { return params_; }
  const std::vector<Defect>& defects() const { return defects_; }

  double BaseRadius(double theta, double z) const;
  // BaseRadius at the direction of (x, y), without trigonometry (the ray caster's hot path).
  double BaseRadiusXY(double x, double y, double z) const;
  // Radius of the base shape's inscribed circle at z (no ovality).
  double InRadius(double z) const { return params_.inradius_bottom_m + radius_per_m_ * z; }
  // Mean of BaseRadius over theta: the radius a cylinder fit finds.
  double MeanRadius(double z) const { return InRadius(z) * mean_factor_; }
  double Radius(double theta, double z) const {
    return BaseRadius(theta, z) + Surface(theta, z).depth_m;
  }
  WallSample Surface(double theta, double z) const;
  // Surface(theta, z).depth_m without the albedo (the ray caster's search for a relief step).
  double Depth(double theta, double z) const;
  Eigen::Vector3d PointAt(double theta, double z) const;

  // First wall point along a ray from inside (dir unit length); nullopt when the
  // ray leaves through the open top or bottom. `hint`, when given, is read as the
  // previous ray's in a row and updated (the same hit to ~0.1 um, found faster).
  std::optional<WallHit> Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                   RayHint* hint = nullptr) const;
  // The base-shape exits of a batch of rays from `origin` (the same as Intersect's searches find,
  // to ~0.1 um); then IntersectAt with each ray's.
  void BaseExits(const Eigen::Vector3d& origin, RayBatch* batch) const;
  // Intersect for batch entry i after BaseExits (the same hit; nullopt where its range is 0).
  std::optional<WallHit> IntersectAt(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                     const RayBatch& batch, std::size_t i) const;

 private:
  // One course of bricks: a whole number of bricks around the circumference.
  struct Course {
    double radius = 1;
    std::int64_t bricks = 8;
    double angular = 1;
    double per_radian = 1;  // 1 / angular
  };
  // The exits of a batch (BaseExits), the cone's searches started from `hint`.
  void Exits(const Eigen::Vector3d& o, RayBatch* batch, RayHint* hint) const;
  // Where the ray leaves the base shape (range along it), by Newton's method; `dresidual`: the
  // derivative there of the residual it solves (Exits turns it into the slope).
  bool ShapeExit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHint* hint, double* range,
                 double* dresidual) const;
  // Where a ray in a brick joint's step meets the side of a brick, between *lo and *hi along it
  // (the angle there theta + dtheta t + c_theta t^2, t = s - s_base): the first joint edge it
  // crosses with f >= 0 past it, *lo and *hi set 2 um either side. False where none is found.
  template <typename Residual>
  bool BrickEdgeCrossing(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double s_base,
                         double theta, double dtheta, double c_theta, const Residual& f, double* lo,
                         double* hi) const;
  // The relief, the albedo and the hit, from the base shape's exit at s_base.
  std::optional<WallHit> FromBaseExit(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                      double s_base, double theta, double base_slope,
                                      const Eigen::Vector3d& normal) const;
  // rho - base radius at range s along the ray, and its d/ds.
  double BaseResidual(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double s) const;
  double BaseSlope(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double s) const;
  // From courses_ inside the section (inline: the surface reads it for every sample).
  Course CourseAt(std::int64_t row) const {
    if (row >= 0 && row < static_cast<std::int64_t>(courses_.size())) return courses_[row];
    return ComputeCourse(row);
  }
  Course ComputeCourse(std::int64_t row) const;
  // Whether the depth within 5 cm of (theta, z) is the masonry's alone (no defect, no ladder).
  bool MasonryOnlyNear(double theta, double z) const;
  // kAlbedo false: the depth only (the albedo is left unset).
  template <bool kAlbedo>
  WallSample Sample(double theta, double z) const;
  template <bool kAlbedo>
  WallSample Masonry(double theta, double z) const;
  // A grid over (theta, z) with a bit per defect whose bounding box touches the cell.
  static constexpr int kCellColumns = 64;
  static constexpr double kCellM = 0.25;
  void IndexDefects();
  // The coarse noise fields' lattices over the section (soot, rust, the stones' blotches).
  void TabulateNoise();
  int CellRow(double z) const;  // -1 below the section, cell_rows_ above it

  ChimneyParams params_;
  std::vector<Defect> defects_;
  bool octagon_exact_ = false;
  double radius_per_m_ = 0;                   // of InRadius along z
  double rows_per_m_ = 1;                     // courses of masonry
  double residual_scale_ = 1;                 // of the cone's polynomial residual
  double mean_factor_ = 1.0;                  // MeanRadius / inradius for the shape
  double cos_ovality_ = 1, sin_ovality_ = 0;  // of 2 * ovality_angle
  std::vector<Course> courses_;
  std::vector<std::uint64_t> defect_cells_;  // empty: more than 64 defects
  LatticeTable soot_noise_, rust_noise_;
  std::array<LatticeTable, 8> blotch_noise_;  // per panel
  int cell_rows_ = 0;
};

}  // namespace flue::sim
