#include "planning/clearance.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

#include "io/error.h"

namespace flue::plan {

namespace {

// Obstacle points in cubes of kCellM, for the nearest point within a search radius.
class PointGrid {
 public:
  static constexpr double kCellM = 0.25;
  explicit PointGrid(const std::vector<Eigen::Vector3f>& points) : points_(points) {
    for (std::size_t k = 0; k < points.size(); ++k)
      cells_[Key(Cell(points[k].cast<double>()))].push_back(k);
  }
  // Distance to the nearest point, or `limit` when none is nearer.
  double Nearest(const Eigen::Vector3d& p, double limit) const {
    if (points_.empty()) return limit;
    const Eigen::Vector3i c = Cell(p);
    const int reach = static_cast<int>(std::ceil(limit / kCellM));
    double best2 = limit * limit;
    for (int dz = -reach; dz <= reach; ++dz) {
      for (int dy = -reach; dy <= reach; ++dy) {
        for (int dx = -reach; dx <= reach; ++dx) {
          const auto it = cells_.find(Key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (const std::size_t k : it->second) {
            best2 = std::min(best2, (points_[k].cast<double>() - p).squaredNorm());
          }
        }
      }
    }
    return std::sqrt(best2);
  }

 private:
  static Eigen::Vector3i Cell(const Eigen::Vector3d& p) {
    return (p / kCellM).array().floor().cast<int>();
  }
  static std::int64_t Key(const Eigen::Vector3i& c) {
    return (static_cast<std::int64_t>(c.x() & 0x1fffff) << 42) |
           (static_cast<std::int64_t>(c.y() & 0x1fffff) << 21) | (c.z() & 0x1fffff);
  }
  const std::vector<Eigen::Vector3f>& points_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
};

}  // namespace

ClearanceReport WallClearance(const io::ChimneyGeometry& chimney,
                              const std::vector<Eigen::Vector3d>& path_m, double vehicle_radius_m,
                              double required_m, const std::vector<Eigen::Vector3f>& obstacles_m) {
  if (const std::string error = chimney.Check(); !error.empty()) throw InputError(error);
  if (!(vehicle_radius_m >= 0)) throw InputError("vehicle radius must not be negative");
  ClearanceReport report;
  report.required_m = required_m;
  report.min_clearance_m = std::numeric_limits<double>::infinity();
  const PointGrid grid(obstacles_m);
  // Obstacles are looked for up to a metre beyond the clearance asked for: farther ones
  // cannot decide whether it is kept.
  const double search = std::max(0.0, required_m) + vehicle_radius_m + 1.0;
  bool obstacle = false;
  const auto clearance_at = [&](const Eigen::Vector3d& p) {
    const double wall =
        chimney.InRadius(std::clamp(p.z(), 0.0, chimney.height_m)) - p.head<2>().norm();
    const double limit = std::min(search, std::max(wall, 0.0));
    const double point = grid.Nearest(p, limit);
    obstacle = point < limit;
    return (obstacle ? point : wall) - vehicle_radius_m;
  };
  for (std::size_t k = 0; k + 1 < path_m.size(); ++k) {
    const Eigen::Vector3d& a = path_m[k];
    const Eigen::Vector3d& b = path_m[k + 1];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.02)));
    double least = std::numeric_limits<double>::infinity();
    bool by_obstacle = false;
    for (int s = 0; s <= steps; ++s) {
      const double c = clearance_at(a + (b - a) * s / steps);
      if (c < least) {
        least = c;
        by_obstacle = obstacle;
      }
    }
    report.segments_m.push_back(least);
    if (least < report.min_clearance_m) {
      report.min_clearance_m = least;
      report.worst_segment = static_cast<int>(k);
      report.obstacle_nearest = by_obstacle;
    }
  }
  if (path_m.size() == 1) report.min_clearance_m = clearance_at(path_m.front());
  report.kept = report.min_clearance_m >= required_m - 1e-9;
  return report;
}

}  // namespace flue::plan
