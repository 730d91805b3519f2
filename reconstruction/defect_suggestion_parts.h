#pragma once

// The defect suggestions' own parts (defect_suggestions.cc, defect_cracks.cc),
// not for use elsewhere.

#include <limits>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "reconstruction/defect_suggestions.h"

namespace flue::recon::suggest_detail {

inline constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// 1.4826 MAD of the finite values, every `step`th sampled (a robust sigma).
double RobustSigma(const cv::Mat& m, int step = 7);
float Median(std::vector<float>* v);  // NaN for none

struct Region {
  std::vector<cv::Point> pixels;  // coarse
  cv::Rect box;
};
// The 8-connected components of `mask` with at least `min_pixels` pixels.
std::vector<Region> Components(const cv::Mat& mask, int min_pixels);

// Higher: more certain (sigmas times the size's log).
double Score(double sigmas, double size_m);

// Step 4: cracks in the full-resolution residual `r` (defect_cracks.cc).
void Cracks(const cv::Mat& r, const cv::Mat& valid, int pitch, const DefectSuggestOptions& o,
            std::vector<DefectCandidate>* out, DefectBlockSummary* summary);

}  // namespace flue::recon::suggest_detail
