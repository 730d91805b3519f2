#pragma once

// The 2024 landing-spot method's map: points into an octree of `depth` levels whose leaves
// hold the log-odds of occupancy, L(n | z_1:t) = L(n | z_1:t-1) + L(n | z_t) (clamped, as
// OctoMap does), then resampled to an elevation map: each cell's height is the top of the
// highest occupied leaf above it. The cube the octree covers is centred on `centre_m` with a
// side of leaf_m * 2^depth (depth 16, 2 cm leaves: 1.3 km). A ray's free leaves (from the
// camera to just before the hit) get the miss log-odds when `carve` is set, so a spurious
// point seen through later is cleared.
// Nodes live in one vector (children by index); memory grows with the leaves touched.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/elevation_grid.h"

namespace flue::recon {

struct OccupancyOctreeOptions {
  int depth = 16;                                  // levels below the root, [1, 20]
  double leaf_m = 0.02;                            // leaf edge, > 0
  double hit_log_odds = 0.85;                      // L(n | z) of a point in the leaf (p = 0.7), > 0
  double miss_log_odds = -0.4;                     // of a ray through the leaf (p = 0.4), < 0
  double min_log_odds = -2.0, max_log_odds = 3.5;  // clamping (OctoMap's defaults)
  double occupied_log_odds = 0.0;                  // occupied above this (p > 0.5)

  std::string Check() const;  // empty when usable
};

class OccupancyOctree {
 public:
  // Throws flue::InputError when options.Check() fails.
  OccupancyOctree(const OccupancyOctreeOptions& options, const Eigen::Vector3d& centre_m);

  // A hit at p (false when outside the cube).
  bool InsertPoint(const Eigen::Vector3d& p);
  // Misses along origin -> p (leaf by leaf, 3D DDA), then the hit at p.
  bool InsertRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& p, bool carve);

  // The leaf's log-odds at p; 0 (unknown) where never touched or outside.
  float LogOddsAt(const Eigen::Vector3d& p) const;
  std::size_t LeafCount() const { return leaves_; }
  std::size_t NodeCount() const { return nodes_.size(); }

  // Resampled to a grid of the given geometry (io/elevation_grid.h): height = top of the
  // highest occupied leaf whose centre falls in the cell, variance leaf^2 / 12, observations
  // the number of occupied leaves in the column; unmeasured where none.
  io::ElevationGrid ToElevationGrid(int width, int height, double cell_m,
                                    const Eigen::Vector2d& origin_m) const;

 private:
  struct Node {
    std::array<std::int32_t, 8> child{-1, -1, -1, -1, -1, -1, -1, -1};
    float log_odds = 0;
  };
  // Integer leaf key of p; false outside the cube.
  bool Key(const Eigen::Vector3d& p, Eigen::Vector3i& key) const;
  void Update(const Eigen::Vector3i& key, float log_odds);
  std::int32_t Find(const Eigen::Vector3i& key) const;

  OccupancyOctreeOptions options_;
  Eigen::Vector3d min_corner_;
  int side_;  // leaves along an edge: 2^depth
  std::vector<Node> nodes_;
  std::size_t leaves_ = 0;
};

}  // namespace flue::recon
