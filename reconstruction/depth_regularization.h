#pragma once

// The depth filter's seeds as a depth map on its block grid, and REMODE's
// regularisation of it (Pizzoli et al. 2014, sec. IV; Forster et al. 2015):
//   min_d  sum |grad d|_eps  +  lambda * sum w(u) |d(u) - f(u)|
// a Huber total variation with a weighted L1 data term, solved by Chambolle &
// Pock's primal-dual algorithm (2011, Alg. 1, theta = 1). f is the filter's mean
// depth, w its convergence confidence: the inlier probability times
// min(1, sigma2_threshold / sigma2), zero where a block has no seed. Blocks with
// no data take the smooth fill-in only inside the solver; the output keeps a
// depth only where the input had a seed the options accept (never in a block that
// was not measured) and the smoothing moved it by at most max_sigmas of the seed's
// sigma: isolated depths that disagree with their neighbours are dropped, not
// replaced (a hole seen through a few seeds must not be filled with the floor).

#include <string>

#include <opencv2/core/mat.hpp>

#include "reconstruction/depth_filter.h"

namespace flue::recon {

// One value per block of the reference frame (CV_32F, BlocksY x BlocksX); NaN where
// a block has no depth.
struct DepthMap {
  cv::Mat depth;             // z in the reference camera, m
  cv::Mat sigma2;            // the filter's variance, m^2
  cv::Mat confidence;        // w in [0, 1]
  cv::Mat converged;         // CV_8U, 255 where the seed converged
  cv::Mat pixel_x, pixel_y;  // the seed's pixel in the reference image
};

// From the filter's live seeds (converged or not); `converged_only` keeps only
// converged seeds.
DepthMap DepthMapFromSeeds(const DepthFilter& filter, bool converged_only);

struct RegularizationOptions {
  double lambda = 1.0;          // data weight against smoothness, > 0 (4 gave 0.62 cm RMS for 0.43)
  double huber_eps_m = 0.01;    // Huber's quadratic zone of the depth gradient, >= 0
  int iterations = 150;         // primal-dual iterations, >= 1
  double min_confidence = 0.5;  // output only blocks whose confidence reaches this, [0, 1]
  double max_sigmas = 2.0;      // and whose depth moved by at most this many of their sigma, > 0

  std::string Check() const;  // empty when usable
};

struct RegularizationSummary {
  int blocks_in = 0;   // blocks with a depth before
  int blocks_out = 0;  // blocks with a depth after
  double seconds = 0;
};

// Regularises map.depth in place. Throws flue::InputError when options.Check() fails.
RegularizationSummary RegularizeDepth(const RegularizationOptions& options, DepthMap& map);

}  // namespace flue::recon
