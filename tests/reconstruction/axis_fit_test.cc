#include "reconstruction/axis_fit.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "io/error.h"
#include "simulation/chimney.h"
#include "simulation/ground_truth.h"

namespace flue::recon {
namespace {

// Wall points of a simulated chimney (relief, ladder, defects included), moved
// by a known tilt and offset: the fit must find the axis again.
std::vector<Eigen::Vector3d> WallPoints(const std::string& preset,
                                        const Eigen::Isometry3d& world_from_chimney) {
  const sim::ChimneyParams params = sim::PresetParams(preset);
  const sim::Chimney chimney(params, sim::GenerateDefects(params, 9, 1));
  const io::Mesh mesh = sim::WallMesh(chimney, 0.05, {});
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3f& v : mesh.vertices)
    points.push_back(world_from_chimney * v.cast<double>());
  return points;
}

Eigen::Isometry3d Tilted() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(0.04, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(-0.03, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.3, -0.2, 0.1);
  return t;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 / M_PI;
}

TEST(AxisFit, ConicBrickChimneyWithLadderAndOvality) {
  const Eigen::Isometry3d truth = Tilted();
  AxisFitOptions o;
  o.cone = true;
  AxisFitSummary s;
  const io::ChimneyAxis fit = FitChimneyAxis(WallPoints("industrial", truth), o, &s);
  const Eigen::Vector3d true_axis = truth.linear() * Eigen::Vector3d::UnitZ();
  const double angle = AngleDeg(fit.axis, true_axis);
  // The fitted base lies on the true axis.
  const Eigen::Vector3d off = fit.base - truth.translation();
  const double off_axis = (off - off.dot(true_axis) * true_axis).norm();
  std::printf(
      "axis fit: %.3f deg, %.1f mm off the axis, radius %.4f m, taper %.5f (truth %.5f), rms %.1f "
      "mm, "
      "%.0f %% inliers, %.2f s\n",
      angle, off_axis * 1000, fit.radius_m, fit.taper, -0.55 / 98, s.rms_m * 1000,
      100 * s.inlier_fraction, s.seconds);
  EXPECT_LT(angle, 0.05);
  EXPECT_LT(off_axis, 0.01);
  EXPECT_NEAR(fit.radius_m, 2.75, 0.02);  // mean of the 1.5 % oval section, plus mortar relief
  EXPECT_NEAR(fit.taper, -0.55 / 98, 0.002);
  EXPECT_GT(s.inlier_fraction, 0.9);
}

TEST(AxisFit, OctagonalMockupGivesItsMeanRadius) {
  const Eigen::Isometry3d truth = Tilted();
  AxisFitSummary s;
  const io::ChimneyAxis fit = FitChimneyAxis(WallPoints("mockup", truth), {}, &s);
  // 4.4 m tall with a recessed door on one panel near the floor: the door pulls
  // the lower sections' centre by millimetres, a tilt of about 0.15 deg.
  EXPECT_LT(AngleDeg(fit.axis, truth.linear() * Eigen::Vector3d::UnitZ()), 0.3);
  const sim::Chimney chimney(sim::PresetParams("mockup"), {});
  EXPECT_NEAR(fit.radius_m, chimney.MeanRadius(2.0), 0.03);
  // The chimney frame puts the axis on +z and the base at the origin.
  const Eigen::Isometry3d chimney_from_world = fit.ChimneyFromWorld();
  EXPECT_LT(AngleDeg(chimney_from_world.linear() * fit.axis, Eigen::Vector3d::UnitZ()), 1e-9);
  EXPECT_LT((chimney_from_world * fit.base).norm(), 1e-9);
}

// The measure: 10 % clutter (points anywhere inside the tube and a
// little outside: a drone's legs, dust, stereo outliers) on top of the wall.
TEST(AxisFit, TenPercentClutter) {
  const Eigen::Isometry3d truth = Tilted();
  std::vector<Eigen::Vector3d> points = WallPoints("industrial", truth);
  std::mt19937 random(3);
  std::uniform_real_distribution<double> unit(0, 1);
  const std::size_t wall = points.size();
  for (std::size_t i = 0; i < wall / 9; ++i) {  // 10 % of all points
    const double r = 3.2 * std::sqrt(unit(random)), t = 2 * M_PI * unit(random);
    points.push_back(truth * Eigen::Vector3d(r * std::cos(t), r * std::sin(t), 15 * unit(random)));
  }
  AxisFitOptions o;
  o.cone = true;
  AxisFitSummary s;
  const io::ChimneyAxis fit = FitChimneyAxis(points, o, &s);
  const sim::Chimney chimney(sim::PresetParams("industrial"), {});
  const Eigen::Vector3d true_axis = truth.linear() * Eigen::Vector3d::UnitZ();
  // The fit's base is the lowest wall point's height; compare radii there.
  const double h = (fit.base - truth.translation()).dot(true_axis);
  const double true_radius = chimney.MeanRadius(h);
  std::printf("10 %% clutter: axis %.3f deg, radius %.4f m (truth %.4f, error %.1f mm)\n",
              AngleDeg(fit.axis, true_axis), fit.radius_m, true_radius,
              1000 * (fit.radius_m - true_radius));
  EXPECT_LE(AngleDeg(fit.axis, true_axis), 0.2);
  EXPECT_LE(std::abs(fit.radius_m - true_radius), 0.005);
}

TEST(AxisFit, TooFewPointsIsAClearError) {
  EXPECT_THROW(FitChimneyAxis(std::vector<Eigen::Vector3d>(5, Eigen::Vector3d::Zero()), {}),
               InputError);
}

}  // namespace
}  // namespace flue::recon
