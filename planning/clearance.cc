#include "planning/clearance.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/error.h"

namespace flue::plan {

ClearanceReport WallClearance(const io::ChimneyGeometry& chimney,
                              const std::vector<Eigen::Vector3d>& path_m, double vehicle_radius_m,
                              double required_m) {
  if (const std::string error = chimney.Check(); !error.empty()) throw InputError(error);
  if (!(vehicle_radius_m >= 0)) throw InputError("vehicle radius must not be negative");
  ClearanceReport report;
  report.required_m = required_m;
  report.min_clearance_m = std::numeric_limits<double>::infinity();
  const auto clearance_at = [&](const Eigen::Vector3d& p) {
    return chimney.InRadius(std::clamp(p.z(), 0.0, chimney.height_m)) - p.head<2>().norm() -
           vehicle_radius_m;
  };
  for (std::size_t k = 0; k + 1 < path_m.size(); ++k) {
    const Eigen::Vector3d& a = path_m[k];
    const Eigen::Vector3d& b = path_m[k + 1];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.02)));
    double least = std::numeric_limits<double>::infinity();
    for (int s = 0; s <= steps; ++s) least = std::min(least, clearance_at(a + (b - a) * s / steps));
    report.segments_m.push_back(least);
    if (least < report.min_clearance_m) {
      report.min_clearance_m = least;
      report.worst_segment = static_cast<int>(k);
    }
  }
  if (path_m.size() == 1) report.min_clearance_m = clearance_at(path_m.front());
  report.kept = report.min_clearance_m >= required_m - 1e-9;
  return report;
}

}  // namespace flue::plan
