#pragma once

// A smooth function s(theta, v) over the chimney wall, fitted to scattered
// samples on a periodic (theta, height) grid: s is bilinear between nodes and
// minimises
//   sum_k w_k (s(theta_k, v_k) - value_k)^2 + mu |grad s|^2   (grid Laplacian),
// a screened Poisson problem solved by conjugate gradients. After the first
// solve, samples further than `robust_threshold` from s get weight 0 and it is
// solved again, warm-started. The deviation layer uses it for the wall's
// low-frequency shape, the height-field mesher for the wall itself.

#include <cstddef>
#include <string>
#include <vector>

namespace flue::recon {

struct WallSurfaceFitOptions {
  double cell_m = 0.05;             // node spacing (theta spacing at `radius_m`)
  double smoothing_m = 0.2;         // shapes smoother than about this are followed
  double robust_threshold = 0.015;  // samples further from s do not shape it (value units)
  int robust_passes = 2;            // 1: no reweighting
  int max_cg_iterations = 2000;
  double cg_tolerance = 1e-5;  // relative residual
  // Grids with more nodes than this are solved coarse to fine without
  // assembling the system (SolveCoarseToFine), with at most this many
  // conjugate-gradient iterations per pass on the fine grid.
  double assembled_node_limit = 1'000'000;
  int fine_cg_iterations = 100;
  // Its relative residual: the coarse start leaves little, and below 1e-4 the
  // surface moved by less than 0.01 mm on the demo's dense wall.
  double fine_cg_tolerance = 1e-4;
  std::string Check() const;
};

struct WallSample {
  double theta = 0;  // radians, any turn
  double v = 0;      // height, metres
  double value = 0;
};

class WallSurfaceFit {
 public:
  // Throws flue::InputError for no samples, a radius <= 0 or invalid options.
  WallSurfaceFit(const std::vector<WallSample>& samples, double radius_m,
                 const WallSurfaceFitOptions& options);

  double At(double theta, double v) const;  // bilinear, v clamped to the grid
  // Sum of the bilinear weights the samples gave node (column, row), last pass.
  double Support(int column, int row) const;
  double NodeValue(int column, int row) const;
  double NodeTheta(int column) const;
  double NodeV(int row) const;
  int columns() const { return columns_; }
  int rows() const { return rows_; }
  int cg_iterations() const { return cg_iterations_; }
  std::size_t outliers() const { return outliers_; }  // weight 0 in the last pass

 private:
  void SolveAssembled(const std::vector<WallSample>& samples, const WallSurfaceFitOptions& o);
  void SolveCoarseToFine(const std::vector<WallSample>& samples, double radius_m,
                         const WallSurfaceFitOptions& o);
  // weight[k] = 0 for a sample further than `threshold` from the surface so
  // far, else 1; outliers_ counts them.
  void MarkOutliers(const std::vector<WallSample>& samples, double threshold,
                    std::vector<char>& weight);
  std::size_t Node(int column, int row) const;
  void Corners(double theta, double v, std::size_t node[4], double weight[4]) const;
  int columns_ = 0, rows_ = 0;
  double v_min_ = 0, row_m_ = 1;
  std::vector<double> values_, support_;
  int cg_iterations_ = 0;
  std::size_t outliers_ = 0;
};

struct SectionProfileOptions {
  double bin_m = 0.02;       // arc length per bin
  double window_m = 0.6;     // the moving median and averages the detail is taken against
  double threshold = 0.002;  // departures smaller than this are noise (value units)
  // The defaults for a smooth fit of `smoothing_m` after the profile: a window
  // three times as long, so what the fit cannot follow is all in the detail.
  static SectionProfileOptions ForSmoothing(double smoothing_m) {
    return {0.02, 3 * smoothing_m, 0.002};
  }
};

// What of a wall's section (its shape across theta, constant with height) a
// smooth grid cannot follow: a polygon's corners. Per bin of theta, the lower
// quartile of the samples' values over the whole height (the wall's face:
// joints, cracks and pockets lie deeper, so up to 3/4 of a bin may be those);
// minus its moving median over `window_m` averaged twice over as long; shrunk
// by `threshold` towards 0. A round chimney's profile is smooth and leaves 0.
// A feature at one theta over more than 3/4 of the height (a ladder's rail; a
// crack that long and straight) is taken as section too. Throws
// flue::InputError for no samples or a radius or bin <= 0.
class SectionProfile {
 public:
  SectionProfile(const std::vector<WallSample>& samples, double radius_m,
                 const SectionProfileOptions& options);
  double At(double theta) const;  // linear between bin centres, any turn
  int bins() const { return static_cast<int>(detail_.size()); }

 private:
  std::vector<double> detail_;
};

}  // namespace flue::recon
