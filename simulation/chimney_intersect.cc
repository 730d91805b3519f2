// A ray's first hit on the chimney's wall: from the base shape's exit, over the relief's steps.

#include <algorithm>
#include <array>
#include <cmath>

#include "simulation/chimney.h"
#include "simulation/chimney_angles.h"
#include "simulation/noise.h"

namespace flue::sim {

namespace {

// The relief's steps up to this long along a ray are bisected on local quadratics, down to
// this length.
constexpr double kLocalStepM = 0.02, kBisectedM = 10e-6;

}  // namespace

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

}  // namespace flue::sim
