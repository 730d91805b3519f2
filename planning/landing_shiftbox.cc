// The 2024 landing-spot detection's map stage: RANSAC ground plane, shift-box flatness.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "planning/landing_spot_internal.h"

namespace flue::plan::internal {

namespace {

struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, normal.z() >= 0
  double offset = 0;                                  // normal . p = offset
  std::vector<int> inliers;                           // into the points
  double TiltDeg() const { return std::acos(std::clamp(normal.z(), -1.0, 1.0)) * 180 / M_PI; }
  double Distance(const Eigen::Vector3d& p) const { return std::abs(normal.dot(p) - offset); }
};

// The best of `iterations` three-point hypotheses over `remaining`, scored on at most
// `sample` of them, then refitted by least squares to all its inliers (when not steep).
Plane RansacPlane(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& remaining,
                  const LandingOptions& o, std::mt19937_64& rng) {
  std::uniform_int_distribution<std::size_t> pick(0, remaining.size() - 1);
  std::vector<int> scoring = remaining;
  if (static_cast<int>(scoring.size()) > o.ransac_sample) {
    // A partial Fisher-Yates shuffle: the first ransac_sample are a uniform sample.
    for (int k = 0; k < o.ransac_sample; ++k) {
      std::uniform_int_distribution<std::size_t> rest(static_cast<std::size_t>(k),
                                                      scoring.size() - 1);
      std::swap(scoring[static_cast<std::size_t>(k)], scoring[rest(rng)]);
    }
    scoring.resize(static_cast<std::size_t>(o.ransac_sample));
  }
  Plane best;
  int best_score = -1;
  // Adaptive stop (Fischler & Bolles; Hartley & Zisserman alg. 4.5): enough hypotheses for
  // an all-inlier sample with 99.9 % probability at the best inlier share so far.
  int needed = o.ransac_iterations;
  for (int it = 0; it < std::min(needed, o.ransac_iterations); ++it) {
    const Eigen::Vector3d& a = points[remaining[pick(rng)]];
    const Eigen::Vector3d& b = points[remaining[pick(rng)]];
    const Eigen::Vector3d& c = points[remaining[pick(rng)]];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-12) continue;
    n.normalize();
    if (n.z() < 0) n = -n;
    const double d = n.dot(a);
    int score = 0;
    for (const int k : scoring) score += std::abs(n.dot(points[k]) - d) <= o.ransac_band_m ? 1 : 0;
    if (score > best_score) {
      best_score = score;
      best.normal = n;
      best.offset = d;
      const double w = static_cast<double>(score) / static_cast<double>(scoring.size());
      const double miss = 1 - w * w * w;
      if (miss <= 0) {
        needed = 0;
      } else if (miss < 1) {
        needed = static_cast<int>(std::ceil(std::log(1e-3) / std::log(miss)));
      }
    }
  }
  for (const int k : remaining) {
    if (best.Distance(points[k]) <= o.ransac_band_m) best.inliers.push_back(k);
  }
  if (best.TiltDeg() < 45 && best.inliers.size() >= 3) {
    // z = a x + b y + d by least squares over the inliers, then the inliers again.
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atz = Eigen::Vector3d::Zero();
    for (const int k : best.inliers) {
      const Eigen::Vector3d row(points[k].x(), points[k].y(), 1);
      ata += row * row.transpose();
      atz += row * points[k].z();
    }
    const Eigen::Vector3d abd = ata.ldlt().solve(atz);
    if (abd.allFinite()) {
      const Eigen::Vector3d n(-abd.x(), -abd.y(), 1);
      best.normal = n.normalized();
      best.offset = abd.z() / n.norm();
      best.inliers.clear();
      for (const int k : remaining) {
        if (best.Distance(points[k]) <= o.ransac_band_m) best.inliers.push_back(k);
      }
    }
  }
  return best;
}

// The ground: planes taken out one after another; the best-supported near-level one.
bool GroundPlane(const std::vector<Eigen::Vector3d>& points, const LandingOptions& o,
                 Plane* ground) {
  std::mt19937_64 rng(o.seed);
  std::vector<int> remaining(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) remaining[k] = static_cast<int>(k);
  bool found = false;
  for (int p = 0; p < o.max_planes && remaining.size() >= 3; ++p) {
    // No plane among fewer points than the ground has can take its place.
    if (found && remaining.size() <= ground->inliers.size()) break;
    Plane plane = RansacPlane(points, remaining, o, rng);
    if (plane.inliers.size() < 3) break;
    if (plane.TiltDeg() <= o.max_slope_deg &&
        (!found || plane.inliers.size() > ground->inliers.size())) {
      *ground = plane;
      found = true;
    }
    std::vector<char> taken(points.size(), 0);
    for (const int k : plane.inliers) taken[k] = 1;
    remaining.erase(
        std::remove_if(remaining.begin(), remaining.end(), [&](int k) { return taken[k] != 0; }),
        remaining.end());
  }
  return found;
}

}  // namespace

void ShiftBoxSpot(const io::ElevationGrid& g, const std::vector<std::uint8_t>& usable,
                  const LandingOptions& o, LandingResult* r) {
  const std::size_t n_cells = usable.size();
  r->safe_mask.assign(n_cells, 0);
  r->cost_map.assign(n_cells, std::numeric_limits<float>::quiet_NaN());
  std::vector<Eigen::Vector3d> points;
  std::vector<std::size_t> cell_of;
  points.reserve(n_cells);
  cell_of.reserve(n_cells);
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const std::size_t k = g.Index(i, j);
      if (!usable[k]) continue;
      const Eigen::Vector2d c = g.CentreOf(i, j);
      points.emplace_back(c.x(), c.y(), g.height_m[k]);
      cell_of.push_back(k);
    }
  }
  if (points.size() < 3) {
    r->reason = "fewer than 3 measured cells: no plane to fit";
    return;
  }
  Plane ground;
  if (!GroundPlane(points, o, &ground)) {
    r->reason = "no RANSAC plane within " + std::to_string(static_cast<int>(o.max_slope_deg)) +
                " deg of level (no ground)";
    return;
  }
  const Eigen::Vector3d n = ground.normal;
  r->ground_plane = Eigen::Vector3d(-n.x() / n.z(), -n.y() / n.z(), ground.offset / n.z());
  std::vector<std::uint8_t> is_ground(n_cells, 0);
  for (std::size_t p = 0; p < points.size(); ++p) {
    if (ground.Distance(points[p]) <= o.height_tol_m) {
      is_ground[cell_of[p]] = 1;
      ++r->ground_inliers;
    }
  }

  // The box: an odd number of cells on a side, area >= factor x pi r^2.
  const double side_m = std::sqrt(o.box_area_factor * M_PI) * o.radius_m;
  int side = static_cast<int>(std::ceil(side_m / g.cell_m - 1e-9));
  if (side % 2 == 0) ++side;
  const int half = side / 2;
  if (side > g.width || side > g.height) {
    r->reason = "the map (" + std::to_string(g.width) + "x" + std::to_string(g.height) +
                " cells) is smaller than the shift-box (" + std::to_string(side) + " cells)";
    return;
  }
  const int w = g.width, h = g.height;
  // Box sums by a sliding window: column sums over the box's rows, moved down a row at a
  // time, then summed across (a few rows of memory: this runs every map update).
  struct Sums {
    int ground = 0, usable = 0, unseen = 0;
    double z = 0, z2 = 0;
    void Add(const Sums& o, int sign) {
      ground += sign * o.ground;
      usable += sign * o.usable;
      unseen += sign * o.unseen;
      z += sign * o.z;
      z2 += sign * o.z2;
    }
  };
  const std::vector<std::uint8_t> kind = ClassifyUnusable(g, usable);
  const double datum = r->ground_plane.z();
  const auto cell = [&](int i, int j) {
    const std::size_t k = g.Index(i, j);
    Sums c;
    c.ground = is_ground[k];
    c.usable = usable[k];
    c.unseen = kind[k] == 2 ? 1 : 0;
    const double z = is_ground[k] ? g.height_m[k] - datum : 0.0;
    c.z = z;
    c.z2 = z * z;
    return c;
  };
  std::vector<Sums> column(static_cast<std::size_t>(w));
  for (int j = 0; j < side; ++j) {
    for (int i = 0; i < w; ++i) column[i].Add(cell(i, j), 1);
  }
  const int n_box = side * side;
  const int min_cells = static_cast<int>(std::ceil(o.box_coverage * n_box - 1e-9));
  double best = std::numeric_limits<double>::infinity();
  for (int j = half; j < h - half; ++j) {
    if (j > half) {
      for (int i = 0; i < w; ++i) {
        column[i].Add(cell(i, j + half), 1);
        column[i].Add(cell(i, j - half - 1), -1);
      }
    }
    Sums box;
    for (int i = 0; i < side; ++i) box.Add(column[i], 1);
    for (int i = half; i < w - half; ++i) {
      if (i > half) {
        box.Add(column[i + half], 1);
        box.Add(column[i - half - 1], -1);
      }
      const std::size_t k = g.Index(i, j);
      if (!is_ground[k]) continue;
      const int m = box.ground;
      if (m < min_cells || m != box.usable || box.unseen > 0)
        continue;  // too little measured, something measured not ground, or the unseen
      // P_k = sum_i sum_j (Z_j - Z_i)^2 = 2 m sum Z^2 - 2 (sum Z)^2 over the m usable cells,
      // scaled to the whole box.
      const double scale = static_cast<double>(n_box) * n_box / (static_cast<double>(m) * m);
      const double pk = std::max(0.0, 2.0 * m * box.z2 - 2.0 * box.z * box.z) * scale;
      r->cost_map[k] = static_cast<float>(pk);
      r->safe_mask[k] = 1;
      ++r->safe_cells;
      best = std::min(best, pk);
    }
  }
  if (r->safe_cells == 0) {
    char factor[16];
    std::snprintf(factor, sizeof factor, "%.3g", o.box_area_factor);
    r->reason = "no " + Metres(side * g.cell_m) + " shift-box (" + factor +
                "x the footprint) lies on measured ground within " + Metres(o.height_tol_m) +
                " of the ground plane (" + std::to_string(r->ground_inliers) + " ground cells)";
    return;
  }
  const Eigen::Vector2d near = NearPoint(g, o);
  // (The costs are kept as floats: a relative 1e-6 more keeps the flattest itself in.)
  const double limit = best * (1 + o.tie_fraction + 1e-6) + 1e-15;
  double nearest = std::numeric_limits<double>::infinity();
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const std::size_t k = g.Index(i, j);
      if (!r->safe_mask[k] || r->cost_map[k] > limit) continue;
      const double dist = (g.CentreOf(i, j) - near).squaredNorm();
      if (dist < nearest) {
        nearest = dist;
        r->cell = {i, j};
        r->cost = r->cost_map[k];
      }
    }
  }
  r->found = true;
  r->clearance_m = 0.5 * side * g.cell_m;
}

}  // namespace flue::plan::internal
