// The wall grid's fit (WallSurfaceFit): the coarse-to-fine solve that large
// grids take (a dense wall at 5 mm) must give the assembled solve's surface.

#include "reconstruction/wall_surface_fit.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace flue::recon {
namespace {

// Relief of a few mm over half the wall (theta 0..pi, 1 m of height), a
// 5 mm deep pocket 4 cm square at theta 1, v 0.5; 1 mm noise.
double Relief(double theta, double v) {
  const double pocket = std::abs(theta - 1.0) < 0.02 && std::abs(v - 0.5) < 0.02 ? -0.005 : 0.0;
  return 0.003 * std::sin(8 * theta) * std::cos(10 * v) + pocket;
}

std::vector<WallSample> HalfWall(double radius_m, double spacing_m) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.5, 0.5);
  std::normal_distribution<double> noise(0, 0.001);
  std::vector<WallSample> samples;
  for (double v = 0; v <= 1; v += spacing_m)
    for (double s = 0; s <= M_PI * radius_m; s += spacing_m) {
      const double theta = (s + jitter(rng) * spacing_m) / radius_m;
      const double height = v + jitter(rng) * spacing_m;
      samples.push_back({theta, height, Relief(theta, height) + noise(rng)});
    }
  return samples;
}

TEST(WallSurfaceFit, CoarseToFineGivesTheAssembledSurface) {
  const double radius = 1.0;
  const std::vector<WallSample> samples = HalfWall(radius, 0.005);
  WallSurfaceFitOptions o;
  o.cell_m = 0.01;
  o.smoothing_m = 0.01;
  o.robust_threshold = 0.01;
  o.assembled_node_limit = 1e9;
  const WallSurfaceFit assembled(samples, radius, o);
  o.assembled_node_limit = 20'000;  // 628 x 101 nodes: solved coarse to fine
  const WallSurfaceFit fine(samples, radius, o);
  ASSERT_EQ(fine.columns(), assembled.columns());
  ASSERT_EQ(fine.rows(), assembled.rows());
  double max_difference = 0, max_error = 0;
  std::size_t compared = 0;
  for (int j = 0; j < fine.rows(); ++j)
    for (int i = 0; i < fine.columns(); ++i) {
      if (fine.Support(i, j) < 0.5) continue;
      ++compared;
      max_difference =
          std::max(max_difference, std::abs(fine.NodeValue(i, j) - assembled.NodeValue(i, j)));
      const double theta = fine.NodeTheta(i), v = fine.NodeV(j);
      if (std::abs(std::abs(theta - 1.0) - 0.02) > 0.02 &&
          std::abs(std::abs(v - 0.5) - 0.02) > 0.02)
        max_error = std::max(max_error, std::abs(fine.NodeValue(i, j) - Relief(theta, v)));
    }
  std::printf(
      "%zu nodes compared: max difference %.4f mm, max error off the pocket's edge %.2f mm\n",
      compared, 1000 * max_difference, 1000 * max_error);
  EXPECT_GT(compared, 25'000u);
  EXPECT_LT(max_difference, 1e-4);  // 0.1 mm
  EXPECT_LT(max_error, 0.0015);
  // The pocket is there (4 cm wide under 1 cm of smoothing: ~3.7 of its 5 mm).
  EXPECT_LT(fine.At(1.0, 0.5), -0.003);
  // Nodes far from any sample keep the coarse fit's value: finite.
  EXPECT_TRUE(std::isfinite(fine.At(4.5, 0.5)));
  EXPECT_EQ(fine.Support(static_cast<int>(0.75 * fine.columns()), fine.rows() / 2), 0.0);
}

TEST(WallSurfaceFit, OptionsAreChecked) {
  WallSurfaceFitOptions o;
  EXPECT_TRUE(o.Check().empty());
  o.fine_cg_iterations = -1;
  EXPECT_FALSE(o.Check().empty());
  o = {};
  o.assembled_node_limit = 10;
  EXPECT_FALSE(o.Check().empty());
}

}  // namespace
}  // namespace flue::recon
