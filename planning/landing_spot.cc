#include "planning/landing_spot.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <Eigen/Cholesky>

#include "io/error.h"
#include "planning/landing_spot_internal.h"

namespace flue::plan {

namespace {

constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();
// Forster's C_max: a root-mean-square deviation from the centre of this share of height_tol_m.
constexpr double kRmsShare = 0.5;

// One row of the exact 1D squared distance transform (Felzenszwalb & Huttenlocher, alg. 1):
// d(q) = min_p (q - p)^2 + f(p), with f = 0 at seeds and +inf elsewhere (or a previous pass).
void Transform1D(const double* f, int n, std::ptrdiff_t stride, double* d, std::vector<int>& v,
                 std::vector<double>& z) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  v.assign(static_cast<std::size_t>(n), 0);
  z.assign(static_cast<std::size_t>(n) + 1, 0);
  int k = -1;
  for (int q = 0; q < n; ++q) {
    const double fq = f[q * stride];
    if (!std::isfinite(fq)) continue;
    while (k >= 0) {
      const int p = v[k];
      const double s = ((fq + q * q) - (f[p * stride] + p * p)) / (2.0 * (q - p));
      if (s > z[k]) {
        ++k;
        v[k] = q;
        z[k] = s;
        break;
      }
      --k;
    }
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -kInf;
    }
    z[k + 1] = kInf;
  }
  if (k < 0) {
    for (int q = 0; q < n; ++q) d[q * stride] = kInf;
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < q) ++j;
    const double dq = q - v[j];
    d[q * stride] = dq * dq + f[v[j] * stride];
  }
}

}  // namespace

LandingMethod ParseLandingMethod(const std::string& name) {
  if (name == "forster") return LandingMethod::kForster;
  if (name == "shiftbox") return LandingMethod::kShiftBox;
  if (name == "plane") return LandingMethod::kPlane;
  throw InputError("landing method '" + name + "': use forster, shiftbox or plane");
}

std::string LandingMethodName(LandingMethod method) {
  return method == LandingMethod::kForster    ? "forster"
         : method == LandingMethod::kShiftBox ? "shiftbox"
                                              : "plane";
}

std::string LandingOptions::Check() const {
  if (!(radius_m > 0 && radius_m < 10)) return "vehicle radius must be in (0, 10) m";
  if (!(height_tol_m > 0 && height_tol_m < 1)) return "height tolerance must be in (0, 1) m";
  if (!(max_sigma_m > 0)) return "maximum height sigma must be positive";
  if (!(landing_error_m >= 0)) return "landing error must not be negative";
  if (!(min_coverage > 0 && min_coverage <= 1)) return "minimum coverage must be in (0, 1]";
  if (!(max_slope_deg >= 0 && max_slope_deg < 60)) return "maximum slope must be in [0, 60) deg";
  if (!(ransac_band_m > 0)) return "RANSAC band must be positive";
  if (ransac_iterations < 1 || ransac_sample < 3 || max_planes < 1)
    return "RANSAC needs at least one iteration and plane and a sample of 3";
  if (!(box_coverage > 0 && box_coverage <= 1)) return "box coverage must be in (0, 1]";
  if (!(box_area_factor >= 1)) return "the shift-box's area factor must be at least 1";
  if (!(tie_fraction >= 0)) return "tie fraction must not be negative";
  return {};
}

std::vector<double> SquaredDistanceTransform(const std::vector<std::uint8_t>& seed, int width,
                                             int height, bool border_is_seed) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int pad = border_is_seed ? 1 : 0;
  const int w = width + 2 * pad, h = height + 2 * pad;
  std::vector<double> f(static_cast<std::size_t>(w) * h, pad ? 0.0 : kInf);
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      f[static_cast<std::size_t>(j + pad) * w + i + pad] =
          seed[static_cast<std::size_t>(j) * width + i] ? 0.0 : kInf;
    }
  }
  std::vector<double> d(f.size());
  std::vector<int> v;
  std::vector<double> z;
  for (int i = 0; i < w; ++i) Transform1D(f.data() + i, h, w, d.data() + i, v, z);  // columns
  for (int j = 0; j < h; ++j) {
    Transform1D(d.data() + static_cast<std::size_t>(j) * w, w, 1,
                f.data() + static_cast<std::size_t>(j) * w, v, z);  // rows
  }
  std::vector<double> out(static_cast<std::size_t>(width) * height);
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      out[static_cast<std::size_t>(j) * width + i] =
          f[static_cast<std::size_t>(j + pad) * w + i + pad];
    }
  }
  return out;
}

namespace internal {

std::vector<std::uint8_t> UsableCells(const io::ElevationGrid& g, double max_sigma_m) {
  std::vector<std::uint8_t> usable(g.height_m.size(), 0);
  const double max_var = max_sigma_m * max_sigma_m;
  for (std::size_t k = 0; k < usable.size(); ++k) {
    const float h = g.height_m[k], var = g.variance_m2[k];
    usable[k] = std::isfinite(h) && !(var > max_var) ? 1 : 0;
  }
  return usable;
}

std::string Metres(double m) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g m", m);
  return text;
}

std::vector<std::uint8_t> ClassifyUnusable(const io::ElevationGrid& g,
                                           const std::vector<std::uint8_t>& usable) {
  std::vector<std::uint8_t> kind(usable.size(), 0);
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const std::size_t k = g.Index(i, j);
      if (usable[k]) continue;
      int around = 0;
      for (int b = -1; b <= 1; ++b) {
        for (int a = -1; a <= 1; ++a) {
          if ((a || b) && g.Contains(i + a, j + b)) around += usable[g.Index(i + a, j + b)];
        }
      }
      kind[k] = around >= 6 ? 1 : 2;
    }
  }
  return kind;
}

Eigen::Vector2d NearPoint(const io::ElevationGrid& g, const LandingOptions& o) {
  if (o.near_m.allFinite()) return o.near_m;
  return g.origin_m + 0.5 * g.cell_m * Eigen::Vector2d(g.width, g.height);
}

}  // namespace internal

namespace {

// Forster 2015, sec. V-A: C(i, j) over the footprint from row prefix sums of the usable
// cells' count, h and h^2: C = S2 - 2 h S1 + n h^2 (the sum of (h(u, v) - h(i, j))^2).
// Returns how many footprints lie wholly on usable cells.
// `gaps`: unusable cells inside well-measured footprints.
std::size_t ForsterCosts(const io::ElevationGrid& g, const std::vector<std::uint8_t>& usable,
                         const LandingOptions& o, LandingResult* r,
                         std::vector<std::uint8_t>* gaps) {
  const int w = g.width, h = g.height;
  const double rc = o.radius_m / g.cell_m;
  const int reach = static_cast<int>(std::floor(rc + 1e-9));
  std::vector<int> half(static_cast<std::size_t>(2 * reach + 1));
  int n_disc = 0;
  for (int b = -reach; b <= reach; ++b) {
    half[b + reach] =
        static_cast<int>(std::floor(std::sqrt(std::max(0.0, rc * rc - b * b)) + 1e-9));
    n_disc += 2 * half[b + reach] + 1;
  }
  const std::size_t stride = static_cast<std::size_t>(w) + 1;
  std::vector<double> s1(stride * h, 0), s2(stride * h, 0);
  std::vector<int> cnt(stride * h, 0), region(stride * h, 0);
  // The plane variant's moments: column index i, i^2 and i z of the usable cells.
  const bool plane = o.method == LandingMethod::kPlane;
  std::vector<double> sx(plane ? stride * h : 0, 0), sxx(sx.size(), 0), sxz(sx.size(), 0);
  const std::vector<std::uint8_t> kind = internal::ClassifyUnusable(g, usable);
  const double datum = [&] {  // heights about one datum, so that S2 - 2 h S1 keeps its digits
    for (std::size_t k = 0; k < usable.size(); ++k) {
      if (usable[k]) return static_cast<double>(g.height_m[k]);
    }
    return 0.0;
  }();
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const std::size_t k = g.Index(i, j), p = j * stride + i;
      const double z = usable[k] ? g.height_m[k] - datum : 0.0;
      s1[p + 1] = s1[p] + z;
      s2[p + 1] = s2[p] + z * z;
      cnt[p + 1] = cnt[p] + usable[k];
      region[p + 1] = region[p] + (kind[k] == 2 ? 1 : 0);
      if (plane) {
        const double x = usable[k] ? i : 0;
        sx[p + 1] = sx[p] + x;
        sxx[p + 1] = sxx[p] + x * x;
        sxz[p + 1] = sxz[p] + x * z;
      }
    }
  }
  const double c_max = n_disc * kRmsShare * kRmsShare * o.height_tol_m * o.height_tol_m;
  const double max_gradient = std::tan(o.max_slope_deg * M_PI / 180);
  const int min_cells = static_cast<int>(std::ceil(o.min_coverage * n_disc - 1e-9));
  r->cost_map.assign(usable.size(), static_cast<float>(c_max));
  r->safe_mask.assign(usable.size(), 0);
  std::vector<std::uint8_t> gap(usable.size(), 0);
  std::size_t measured = 0;
  for (int j = reach; j < h - reach; ++j) {
    for (int i = 0; i < w; ++i) {
      const std::size_t k = g.Index(i, j);
      double a = 0, a2 = 0;
      // Plane moments about the centre cell: x = u - i, y = v - j (cells).
      double mx = 0, mxx = 0, mxz = 0, my = 0, myy = 0, mxy = 0, myz = 0;
      int n = 0, unseen = 0;
      bool inside = true;
      for (int b = -reach; b <= reach && inside; ++b) {
        const int hw = half[b + reach];
        if (i - hw < 0 || i + hw >= w) {
          inside = false;
          break;
        }
        const std::size_t row = (j + b) * stride;
        n += cnt[row + i + hw + 1] - cnt[row + i - hw];
        unseen += region[row + i + hw + 1] - region[row + i - hw];
        const double row_z = s1[row + i + hw + 1] - s1[row + i - hw];
        a += row_z;
        a2 += s2[row + i + hw + 1] - s2[row + i - hw];
        if (plane) {
          const int row_n = cnt[row + i + hw + 1] - cnt[row + i - hw];
          const double row_i = sx[row + i + hw + 1] - sx[row + i - hw];
          const double row_ii = sxx[row + i + hw + 1] - sxx[row + i - hw];
          const double row_iz = sxz[row + i + hw + 1] - sxz[row + i - hw];
          const double row_x = row_i - row_n * i;  // sum of (u - i) over the row
          mx += row_x;
          mxx += row_ii - 2.0 * i * row_i + static_cast<double>(row_n) * i * i;
          mxz += row_iz - i * row_z;
          my += b * row_n;
          myy += static_cast<double>(b) * b * row_n;
          mxy += b * row_x;
          myz += b * row_z;
        }
      }
      // Off the map, over an unmeasured region, or too little of it measured.
      if (!inside || unseen > 0 || n < min_cells) continue;
      if (!usable[k]) {
        gap[k] = 1;  // a gap in a measured footprint: no spot, no obstacle
        continue;
      }
      ++measured;
      const double z = g.height_m[k] - datum;
      // The sum over the usable cells, scaled to the whole footprint.
      double cost = std::max(0.0, a2 - 2 * z * a + n * z * z) * n_disc / n;
      bool unfit = false;  // plane: too steep, or a cell off the plane by more than the tolerance
      if (plane) {
        // Least squares z = alpha x + beta y + gamma over the footprint; its residual sum
        // of squares is the cost, its slope must not exceed max_slope_deg.
        Eigen::Matrix3d m;
        m << mxx, mxy, mx, mxy, myy, my, mx, my, n;
        const Eigen::Vector3d rhs(mxz, myz, a);
        const Eigen::Vector3d theta = m.ldlt().solve(rhs);
        cost = std::max(0.0, a2 - theta.dot(rhs)) * n_disc / n;
        unfit = std::hypot(theta.x(), theta.y()) / g.cell_m > max_gradient;
        // Every usable cell within height_tol_m of the plane: the legs touch it.
        for (int b = -reach; b <= reach && !unfit && cost < c_max; ++b) {
          const int hw = half[b + reach];
          for (int u = -hw; u <= hw && !unfit; ++u) {
            const std::size_t c = g.Index(i + u, j + b);
            if (!usable[c]) continue;
            const double fit = theta.x() * u + theta.y() * b + theta.z();
            unfit = std::abs(g.height_m[c] - datum - fit) > o.height_tol_m;
          }
        }
      }
      r->cost_map[k] = static_cast<float>(std::min(cost, c_max));
      r->safe_mask[k] = cost < c_max && !unfit ? 1 : 0;
    }
  }
  *gaps = std::move(gap);
  return measured;
}

void ForsterSpot(const io::ElevationGrid& g, const std::vector<std::uint8_t>& usable,
                 const LandingOptions& o, LandingResult* r) {
  std::vector<std::uint8_t> gaps;
  const std::size_t measured = ForsterCosts(g, usable, o, r, &gaps);
  std::vector<std::uint8_t> unsafe(r->safe_mask.size());
  for (std::size_t k = 0; k < unsafe.size(); ++k) {
    unsafe[k] = r->safe_mask[k] || gaps[k] ? 0 : 1;
    r->safe_cells += r->safe_mask[k];
  }
  if (measured == 0) {
    r->reason = "no footprint of radius " + internal::Metres(o.radius_m) +
                " lies on the map with enough of it measured";
    return;
  }
  if (r->safe_cells == 0) {
    r->reason = "all " + std::to_string(measured) + " measured footprints of radius " +
                internal::Metres(o.radius_m) + " are rougher than " +
                internal::Metres(0.5 * o.height_tol_m) +
                (o.method == LandingMethod::kPlane
                     ? " RMS about their plane, steeper than " +
                           std::to_string(static_cast<int>(std::lround(o.max_slope_deg))) +
                           " deg, or have a cell further than " + internal::Metres(o.height_tol_m) +
                           " from it"
                     : std::string(" RMS about their centre (Forster cost >= C_max)"));
    return;
  }
  const std::vector<double> d2 = SquaredDistanceTransform(unsafe, g.width, g.height, true);
  const Eigen::Vector2d near = internal::NearPoint(g, o);
  double best = -1, best_near = 0;
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const std::size_t k = g.Index(i, j);
      if (!r->safe_mask[k]) continue;
      const double dist_near = (g.CentreOf(i, j) - near).squaredNorm();
      if (d2[k] > best || (d2[k] == best && dist_near < best_near)) {
        best = d2[k];
        best_near = dist_near;
        r->cell = {i, j};
      }
    }
  }
  const std::size_t k = g.Index(r->cell.x(), r->cell.y());
  r->cost = r->cost_map[k];
  r->clearance_m = std::sqrt(best) * g.cell_m;
  if (r->clearance_m < o.landing_error_m - 1e-9) {
    r->reason = "the safest cell is only " + internal::Metres(r->clearance_m) +
                " from an unsafe one, less than the landing error " +
                internal::Metres(o.landing_error_m) + " (" + std::to_string(r->safe_cells) +
                " safe cells, in slivers)";
    r->cell = Eigen::Vector2i::Constant(-1);
    return;
  }
  r->found = true;
}

}  // namespace

LandingResult FindLandingSpot(const io::ElevationGrid& grid, const LandingOptions& options) {
  if (const std::string error = options.Check(); !error.empty()) throw InputError(error);
  if (const std::string error = grid.Check(); !error.empty()) throw InputError(error);
  const auto start = std::chrono::steady_clock::now();
  LandingResult r;
  r.method = options.method;
  const std::vector<std::uint8_t> usable = internal::UsableCells(grid, options.max_sigma_m);
  for (const auto u : usable) r.usable_cells += u;
  if (r.usable_cells == 0) {
    r.reason =
        "the map has no measured cell (sigma <= " + internal::Metres(options.max_sigma_m) + ")";
    r.safe_mask.assign(usable.size(), 0);
    r.cost_map.assign(usable.size(), kNaNf);
  } else if (options.method == LandingMethod::kForster || options.method == LandingMethod::kPlane) {
    ForsterSpot(grid, usable, options, &r);
  } else {
    internal::ShiftBoxSpot(grid, usable, options, &r);
  }
  if (r.found) {
    const Eigen::Vector2d xy = grid.CentreOf(r.cell.x(), r.cell.y());
    r.spot_m = Eigen::Vector3d(xy.x(), xy.y(), grid.height_m[grid.Index(r.cell.x(), r.cell.y())]);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace flue::plan
