#include "reconstruction/axis_fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include <ceres/ceres.h>
#include <ceres/sphere_manifold.h>

#include "io/error.h"
#include "io/stopwatch.h"

namespace flue::recon {

std::string AxisFitOptions::Check() const {
  if (!(axis_guess.norm() > 0)) return "axis guess must not be zero";
  if (ransac_iterations < 1 || !(inlier_threshold_m > 0) || max_points < 20) {
    return "RANSAC needs iterations, a positive threshold and at least 20 points";
  }
  return {};
}

namespace {

// Distance of a point from the axis minus the wall radius at its height.
struct RadialResidual {
  explicit RadialResidual(const Eigen::Vector3d& p) : p_(p) {}
  template <typename T>
  bool operator()(const T* base, const T* axis, const T* radius, const T* taper,
                  T* residual) const {
    const T d[3] = {T(p_.x()) - base[0], T(p_.y()) - base[1], T(p_.z()) - base[2]};
    const T h = d[0] * axis[0] + d[1] * axis[1] + d[2] * axis[2];
    const T r[3] = {d[0] - h * axis[0], d[1] - h * axis[1], d[2] - h * axis[2]};
    residual[0] = ceres::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + T(1e-18)) -
                  (radius[0] + taper[0] * h);
    return true;
  }
  Eigen::Vector3d p_;
};

// The base may slide along the axis without changing anything: pin that gauge.
struct SlideGauge {
  SlideGauge(const Eigen::Vector3d& base0, const Eigen::Vector3d& axis0)
      : base0_(base0), axis0_(axis0) {}
  template <typename T>
  bool operator()(const T* base, T* residual) const {
    residual[0] = (base[0] - T(base0_.x())) * T(axis0_.x()) +
                  (base[1] - T(base0_.y())) * T(axis0_.y()) +
                  (base[2] - T(base0_.z())) * T(axis0_.z());
    return true;
  }
  Eigen::Vector3d base0_, axis0_;
};

bool Circle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
            Eigen::Vector2d* centre, double* radius) {
  const double d =
      2 * (a.x() * (b.y() - c.y()) + b.x() * (c.y() - a.y()) + c.x() * (a.y() - b.y()));
  if (std::abs(d) < 1e-9) return false;
  const double a2 = a.squaredNorm(), b2 = b.squaredNorm(), c2 = c.squaredNorm();
  *centre =
      Eigen::Vector2d((a2 * (b.y() - c.y()) + b2 * (c.y() - a.y()) + c2 * (a.y() - b.y())) / d,
                      (a2 * (c.x() - b.x()) + b2 * (a.x() - c.x()) + c2 * (b.x() - a.x())) / d);
  *radius = (a - *centre).norm();
  return true;
}

}  // namespace

io::ChimneyAxis FitChimneyAxis(const std::vector<Eigen::Vector3d>& all, const AxisFitOptions& o,
                               AxisFitSummary* summary) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (all.size() < 20)
    throw InputError("the axis fit needs at least 20 wall points, got " +
                     std::to_string(all.size()));
  const auto start = std::chrono::steady_clock::now();
  std::vector<Eigen::Vector3d> points;
  const std::size_t stride = (all.size() + o.max_points - 1) / o.max_points;
  for (std::size_t i = 0; i < all.size(); i += stride) points.push_back(all[i]);
  // A frame across the guessed axis.
  const Eigen::Vector3d a0 = o.axis_guess.normalized();
  const Eigen::Vector3d e1 = a0.unitOrthogonal(), e2 = a0.cross(e1);
  std::vector<Eigen::Vector2d> flat;
  flat.reserve(points.size());
  for (const Eigen::Vector3d& p : points) flat.emplace_back(p.dot(e1), p.dot(e2));
  // RANSAC circle.
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<std::size_t> pick(0, flat.size() - 1);
  Eigen::Vector2d best_centre(0, 0);
  double best_radius = 0;
  std::size_t best_count = 0;
  for (int it = 0; it < o.ransac_iterations; ++it) {
    Eigen::Vector2d centre;
    double radius = 0;
    if (!Circle(flat[pick(rng)], flat[pick(rng)], flat[pick(rng)], &centre, &radius)) continue;
    std::size_t count = 0;
    for (const Eigen::Vector2d& q : flat)
      count += std::abs((q - centre).norm() - radius) < o.inlier_threshold_m;
    if (count > best_count) {
      best_count = count;
      best_centre = centre;
      best_radius = radius;
    }
  }
  if (best_count < points.size() / 5) {
    double sum2 = 0;
    for (const Eigen::Vector2d& q : flat)
      sum2 += std::pow((q - best_centre).norm() - best_radius, 2);
    char message[320];
    std::snprintf(message, sizeof message,
                  "the wall points fit no cylinder: the best circle holds %.1f %% of them within "
                  "%.3g m (20 %% needed), RMS radial residual %.3g m; check that they are the "
                  "chimney wall and that the axis guess points roughly along it",
                  100.0 * static_cast<double>(best_count) / static_cast<double>(points.size()),
                  o.inlier_threshold_m, std::sqrt(sum2 / static_cast<double>(flat.size())));
    throw InputError(message);
  }
  double h_min = 1e300;
  for (const Eigen::Vector3d& p : points) h_min = std::min(h_min, p.dot(a0));
  const Eigen::Vector3d base0 = best_centre.x() * e1 + best_centre.y() * e2 + h_min * a0;
  double base[3] = {base0.x(), base0.y(), base0.z()};
  double axis[3] = {a0.x(), a0.y(), a0.z()};
  double radius = best_radius, taper = 0;
  ceres::Problem problem;
  for (const Eigen::Vector3d& p : points) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<RadialResidual, 1, 3, 3, 1, 1>(new RadialResidual(p)),
        new ceres::CauchyLoss(o.inlier_threshold_m), base, axis, &radius, &taper);
  }
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<SlideGauge, 1, 3>(new SlideGauge(base0, a0)), nullptr, base);
  problem.SetManifold(axis, new ceres::SphereManifold<3>());
  if (!o.cone) problem.SetParameterBlockConstant(&taper);
  ceres::Solver::Options solver;
  solver.max_num_iterations = 50;
  solver.linear_solver_type = ceres::DENSE_QR;
  ceres::Solver::Summary report;
  ceres::Solve(solver, &problem, &report);
  io::ChimneyAxis fit;
  fit.axis = Eigen::Vector3d(axis[0], axis[1], axis[2]).normalized();
  if (fit.axis.dot(a0) < 0) {
    fit.axis = -fit.axis;
    taper = -taper;
  }
  const Eigen::Vector3d b(base[0], base[1], base[2]);
  double lo = 1e300, hi = -1e300;
  for (const Eigen::Vector3d& p : points) {
    lo = std::min(lo, (p - b).dot(fit.axis));
    hi = std::max(hi, (p - b).dot(fit.axis));
  }
  fit.base = b + lo * fit.axis;
  fit.radius_m = radius + taper * lo;
  fit.taper = taper;
  fit.height_m = hi - lo;
  AxisFitSummary s;
  s.points_used = points.size();
  double sum2 = 0;
  std::size_t inliers = 0;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d d = p - fit.base;
    const double h = d.dot(fit.axis);
    const double r = (d - h * fit.axis).norm() - fit.RadiusAt(h);
    if (std::abs(r) < o.inlier_threshold_m) {
      ++inliers;
      sum2 += r * r;
    }
  }
  s.inlier_fraction = static_cast<double>(inliers) / static_cast<double>(points.size());
  s.rms_m = inliers ? std::sqrt(sum2 / static_cast<double>(inliers)) : 0;
  s.seconds = SecondsSince(start);
  if (summary) *summary = s;
  return fit;
}

}  // namespace flue::recon
