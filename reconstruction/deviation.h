#pragma once

// The depth-deviation layer of the unwrapped wall: each vertex's radial offset
// from the fitted surface, minus a smooth surface fitted to those offsets over
// the mesh (OpenMesh one-rings), so the low-frequency shape (ovality, octagonal
// panels, bulges) goes and bricks, joints and cracks stay.
//
// The smooth surface s solves the screened Poisson problem
//   (W + mu L) s = W r,   L = D - A (the umbrella graph Laplacian), mu = (smoothing / edge)^2,
// by conjugate gradients: one solve instead of thousands of explicit smoothing
// passes, and its response 1 / (1 + mu k^2 h^2) keeps features shorter than the
// smoothing length. W weights each vertex's offset r; after the first solve,
// vertices further than `robust_threshold_m` from s get weight 0 (re-solved,
// warm-started), so a ladder or a carved-out brick does not drag the surface and
// leave a false halo around itself.
//
// WallDeviation solves the same problem on the unwrapped wall: s is bilinear on
// a periodic (theta, height) grid of `grid_cell_m`, the smoothing term the grid
// Laplacian. A chimney wall is a height field over its axis, and the grid keeps
// the solve small (a 98 m chimney at 5 cm: 0.7 M unknowns) and independent of the
// mesh's size; DeviationLayer on the mesh's own graph suits shapes that are not
// a height field but costs hundreds of CG iterations over every vertex.

#include <cstddef>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "io/mesh.h"
#include "reconstruction/axis_fit.h"
#include "reconstruction/unwrap.h"
#include "reconstruction/wall_surface_fit.h"

namespace flue::recon {

struct DeviationOptions {
  double smoothing_m = 0.2;           // shapes smoother than about this are removed
  double robust_threshold_m = 0.015;  // offsets further from the surface do not shape it
  int robust_passes = 2;              // 1: no reweighting
  int max_cg_iterations = 2000;
  double cg_tolerance = 1e-5;  // relative residual
  double grid_cell_m = 0.05;   // WallDeviation's grid; at most smoothing_m / 2
  // WallDeviation: remove the section's profile first (recon::SectionProfile,
  // SectionProfileOptions::ForSmoothing(smoothing_m)), so that a polygonal
  // chimney's corners, sharper than the smoothing length, go too, while a
  // round chimney's layer is unchanged. A feature at one theta over more than
  // 3/4 of the height (a ladder's rail; a crack that long and straight) goes
  // with it.
  bool section_profile = true;
  std::string Check() const;
};

struct DeviationSummary {
  double mean_edge_m = 0;               // DeviationLayer
  int grid_columns = 0, grid_rows = 0;  // WallDeviation
  int profile_bins = 0;                 // WallDeviation, 0 without the profile
  int cg_iterations = 0;                // over all passes
  std::size_t outliers = 0;             // vertices with weight 0 in the last pass
  double seconds = 0;
};

// `radial_m`: per vertex of `mesh`, + outward (UnwrappedMesh::radial_m of the
// unwrapped mesh's source vertices). Returns the deviation per vertex, metres.
// Throws flue::InputError when the sizes differ, the mesh has no faces or the
// options are invalid.
std::vector<double> DeviationLayer(const io::Mesh& mesh, const std::vector<double>& radial_m,
                                   const DeviationOptions& options = {},
                                   DeviationSummary* summary = nullptr);

// The same per wall sample (a vertex's theta, height and radial offset from
// the fitted surface), on a grid whose theta spacing is `grid_cell_m` at
// `radius_m`; the samples are taken by value (move them in: the profile is
// removed in place). Throws flue::InputError for no samples or invalid options.
std::vector<double> WallDeviation(std::vector<WallSample> samples, double radius_m,
                                  const DeviationOptions& options = {},
                                  DeviationSummary* summary = nullptr);

// The deviation layer for the eye: CV_32FC1 millimetres to BGR with the turbo
// colour map over [-range_mm, +range_mm] (deeper = warmer), NaN (no wall) black.
// Throws flue::InputError for another type or a range <= 0.
cv::Mat TurboDeviation(const cv::Mat& deviation_mm, double range_mm);
// The colour ramp of TurboDeviation with its scale, `width` px wide (>= 240), white.
cv::Mat DeviationLegend(int width, double range_mm);
// TurboDeviation with DeviationLegend along the bottom.
cv::Mat FalseColourDeviation(const cv::Mat& deviation_mm, double range_mm);

}  // namespace flue::recon
