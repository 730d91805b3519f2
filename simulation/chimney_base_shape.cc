// The chimney's base shape (octagon or cone, with ovality) and where rays leave it.

#include <algorithm>
#include <array>
#include <cmath>

#include "simulation/chimney.h"
#include "simulation/chimney_angles.h"
#include "simulation/noise.h"

namespace flue::sim {

namespace {

// Outward normals of the octagon's panels, panel i at theta = i pi/4.
const std::array<Eigen::Vector2d, 8> kPanelNormals = [] {
  std::array<Eigen::Vector2d, 8> n;
  for (int i = 0; i < 8; ++i) n[i] = {std::cos(i * kPanelAngle), std::sin(i * kPanelAngle)};
  return n;
}();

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

}  // namespace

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

}  // namespace flue::sim
