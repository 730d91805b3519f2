// The log-odds octree of the 2024 method: its update rule and clamping, ray carving, and the
// elevation map resampled from it on a synthetic step (a floor and a 0.2 m box top).

#include "reconstruction/occupancy_octree.h"

#include <cmath>

#include <gtest/gtest.h>

#include "io/error.h"

namespace flue::recon {
namespace {

TEST(OccupancyOctree, LogOddsAddAndClamp) {
  OccupancyOctree tree(OccupancyOctreeOptions{}, Eigen::Vector3d::Zero());
  const Eigen::Vector3d p(0.31, -0.27, 0.05);
  EXPECT_EQ(tree.LogOddsAt(p), 0.0f);
  tree.InsertPoint(p);
  tree.InsertPoint(p);
  EXPECT_NEAR(tree.LogOddsAt(p), 1.7, 1e-6);
  for (int i = 0; i < 10; ++i) tree.InsertPoint(p);
  EXPECT_NEAR(tree.LogOddsAt(p), 3.5, 1e-6);
  EXPECT_EQ(tree.LeafCount(), 1u);
  EXPECT_EQ(tree.NodeCount(), 17u);                            // the root and one node per level
  EXPECT_FALSE(tree.InsertPoint(Eigen::Vector3d(1e4, 0, 0)));  // outside the 1.3 km cube
}

TEST(OccupancyOctree, ElevationFromAStepWithCarvedOutlier) {
  OccupancyOctree tree(OccupancyOctreeOptions{}, Eigen::Vector3d::Zero());
  // A spurious point 1 m up, seen once; then rays from 2 m down through it to the floor.
  const Eigen::Vector3d outlier(-0.395, 0.105, 1.0);
  tree.InsertPoint(outlier);
  const Eigen::Vector3d camera(-0.4, 0.1, 2.0);
  for (int k = 0; k < 3; ++k) {
    for (double y = -0.5; y < 0.5; y += 0.01) {
      for (double x = -0.5; x < 0.5; x += 0.01) {
        const double z = x > 0 ? 0.2 : 0.0;
        tree.InsertRay(camera, Eigen::Vector3d(x + 0.003, y + 0.003, z - 0.001), true);
      }
    }
  }
  EXPECT_LT(tree.LogOddsAt(outlier), 0.0f);
  const io::ElevationGrid g = tree.ToElevationGrid(25, 25, 0.04, Eigen::Vector2d(-0.5, -0.5));
  int measured = 0;
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      ASSERT_TRUE(g.Measured(i, j)) << i << " " << j;
      ++measured;
      const Eigen::Vector2d c = g.CentreOf(i, j);
      if (std::abs(c.x()) < 0.03) continue;  // the step's own cells
      const double truth = c.x() > 0 ? 0.2 : 0.0;
      EXPECT_NEAR(g.height_m[g.Index(i, j)], truth, 0.02 + 1e-6) << i << " " << j;
    }
  }
  EXPECT_EQ(measured, 625);
}

TEST(OccupancyOctree, BadOptionsAreRefused) {
  OccupancyOctreeOptions o;
  o.miss_log_odds = 0.1;
  EXPECT_FALSE(o.Check().empty());
  EXPECT_THROW(OccupancyOctree(o, Eigen::Vector3d::Zero()), flue::InputError);
}

}  // namespace
}  // namespace flue::recon
