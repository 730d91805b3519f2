#include "reconstruction/occupancy_octree.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "io/error.h"

namespace flue::recon {

std::string OccupancyOctreeOptions::Check() const {
  if (depth < 1 || depth > 20) return "octree depth must be 1 to 20";
  if (!(leaf_m > 0)) return "octree leaf must be positive";
  if (!(hit_log_odds > 0 && miss_log_odds < 0)) return "hit log-odds > 0, miss log-odds < 0";
  if (!(min_log_odds < occupied_log_odds && occupied_log_odds < max_log_odds))
    return "log-odds bounds must satisfy min < occupied < max";
  return {};
}

OccupancyOctree::OccupancyOctree(const OccupancyOctreeOptions& options,
                                 const Eigen::Vector3d& centre_m)
    : options_(options), side_(1 << options.depth) {
  if (const std::string error = options.Check(); !error.empty()) throw InputError(error);
  min_corner_ = centre_m - Eigen::Vector3d::Constant(0.5 * side_ * options.leaf_m);
  nodes_.emplace_back();
}

bool OccupancyOctree::Key(const Eigen::Vector3d& p, Eigen::Vector3i& key) const {
  for (int a = 0; a < 3; ++a) {
    const double k = std::floor((p[a] - min_corner_[a]) / options_.leaf_m);
    if (!(k >= 0 && k < side_)) return false;
    key[a] = static_cast<int>(k);
  }
  return true;
}

std::int32_t OccupancyOctree::Find(const Eigen::Vector3i& key) const {
  std::int32_t node = 0;
  for (int level = options_.depth - 1; level >= 0 && node >= 0; --level) {
    const int octant = ((key.x() >> level) & 1) | (((key.y() >> level) & 1) << 1) |
                       (((key.z() >> level) & 1) << 2);
    node = nodes_[static_cast<std::size_t>(node)].child[static_cast<std::size_t>(octant)];
  }
  return node;
}

void OccupancyOctree::Update(const Eigen::Vector3i& key, float log_odds) {
  std::int32_t node = 0;
  for (int level = options_.depth - 1; level >= 0; --level) {
    const auto octant =
        static_cast<std::size_t>(((key.x() >> level) & 1) | (((key.y() >> level) & 1) << 1) |
                                 (((key.z() >> level) & 1) << 2));
    std::int32_t next = nodes_[static_cast<std::size_t>(node)].child[octant];
    if (next < 0) {
      next = static_cast<std::int32_t>(nodes_.size());
      nodes_.emplace_back();  // may reallocate: index, never hold a reference across it
      nodes_[static_cast<std::size_t>(node)].child[octant] = next;
      if (level == 0) ++leaves_;
    }
    node = next;
  }
  // L(n | z_1:t) = L(n | z_1:t-1) + L(n | z_t), clamped.
  float& l = nodes_[static_cast<std::size_t>(node)].log_odds;
  l = std::clamp(l + log_odds, static_cast<float>(options_.min_log_odds),
                 static_cast<float>(options_.max_log_odds));
}

bool OccupancyOctree::InsertPoint(const Eigen::Vector3d& p) {
  Eigen::Vector3i key;
  if (!Key(p, key)) return false;
  Update(key, static_cast<float>(options_.hit_log_odds));
  return true;
}

bool OccupancyOctree::InsertRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& p,
                                bool carve) {
  Eigen::Vector3i end;
  if (!Key(p, end)) return false;
  Eigen::Vector3i key;
  if (carve && Key(origin, key)) {
    // Amanatides & Woo's voxel traversal from the origin's leaf to the hit's.
    const Eigen::Vector3d d = p - origin;
    Eigen::Vector3i step;
    Eigen::Vector3d t_max, t_delta;
    for (int a = 0; a < 3; ++a) {
      step[a] = d[a] > 0 ? 1 : (d[a] < 0 ? -1 : 0);
      const double boundary = min_corner_[a] + (key[a] + (step[a] > 0 ? 1 : 0)) * options_.leaf_m;
      t_max[a] = step[a] != 0 ? (boundary - origin[a]) / d[a] : INFINITY;
      t_delta[a] = step[a] != 0 ? options_.leaf_m / std::abs(d[a]) : INFINITY;
    }
    for (int guard = 0; key != end && guard < 3 * side_; ++guard) {
      Update(key, static_cast<float>(options_.miss_log_odds));
      int a = 0;
      if (t_max[1] < t_max[a]) a = 1;
      if (t_max[2] < t_max[a]) a = 2;
      if (t_max[a] > 1.0) break;  // reached the hit's leaf along the segment
      key[a] += step[a];
      t_max[a] += t_delta[a];
    }
  }
  Update(end, static_cast<float>(options_.hit_log_odds));
  return true;
}

float OccupancyOctree::LogOddsAt(const Eigen::Vector3d& p) const {
  Eigen::Vector3i key;
  if (!Key(p, key)) return 0;
  const std::int32_t node = Find(key);
  return node < 0 ? 0.0f : nodes_[static_cast<std::size_t>(node)].log_odds;
}

io::ElevationGrid OccupancyOctree::ToElevationGrid(int width, int height, double cell_m,
                                                   const Eigen::Vector2d& origin_m) const {
  io::ElevationGrid grid = io::ElevationGrid::Unmeasured(width, height, cell_m, origin_m);
  const auto leaf = static_cast<float>(options_.leaf_m);
  // Depth-first over the nodes with their integer corner; occupied leaves into their column.
  const std::function<void(std::int32_t, int, const Eigen::Vector3i&)> visit =
      [&](std::int32_t node, int level, const Eigen::Vector3i& corner) {
        const Node& n = nodes_[static_cast<std::size_t>(node)];
        if (level == 0) {
          if (n.log_odds <= options_.occupied_log_odds) return;
          const Eigen::Vector3d centre =
              min_corner_ +
              options_.leaf_m * (corner.cast<double>() + Eigen::Vector3d::Constant(0.5));
          const Eigen::Vector2i c = grid.CellOf(centre.head<2>());
          if (!grid.Contains(c.x(), c.y())) return;
          const std::size_t k = grid.Index(c.x(), c.y());
          const auto top = static_cast<float>(centre.z()) + 0.5f * leaf;
          if (std::isnan(grid.height_m[k]) || top > grid.height_m[k]) grid.height_m[k] = top;
          grid.variance_m2[k] = leaf * leaf / 12;
          grid.observations[k] += 1;
          return;
        }
        const int half = 1 << (level - 1);
        for (int o = 0; o < 8; ++o) {
          const std::int32_t child = n.child[static_cast<std::size_t>(o)];
          if (child < 0) continue;
          visit(child, level - 1,
                corner + half * Eigen::Vector3i(o & 1, (o >> 1) & 1, (o >> 2) & 1));
        }
      };
  visit(0, options_.depth, Eigen::Vector3i::Zero());
  return grid;
}

}  // namespace flue::recon
