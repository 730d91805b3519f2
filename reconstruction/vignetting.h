#pragma once

// Vignetting from how the same map points look in different images (Nieuwenhuisen
// et al., "Color and Vignetting Correction", eqs. 4-10): each observation of a
// point at pixel u gives a scale s_u = I_r / I(u) against the point's reference
// (median) intensity; a thin-plate spline f fitted to the scales, robustly (IRLS
// with Huber, then Tukey weights, each least-squares step by conjugate gradients
// warm-started from the last), is the inverse attenuation. The attenuation is
// A(u) = min f / f(u) (so A <= 1, vignetting being observable only up to scale),
// and the correction multiplies each pixel by the gain 1 / A(u).

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "reconstruction/thin_plate_spline.h"

namespace flue::recon {

struct VignettingObservation {
  Eigen::Vector2d pixel{0, 0};
  double scale = 1;  // I_r / I(u)
};

struct VignettingFitOptions {
  int rows = 5;  // control-point grid
  int cols = 7;
  int huber_iterations = 3;  // IRLS with Huber weights first (convex) ...
  int tukey_iterations = 5;  // ... then Tukey's biweight, which drops gross outliers
  double huber_k = 1.345;    // in robust standard deviations
  double tukey_c = 4.685;
  double smoothing = 1e-4;  // weight of the bending energy, relative to the data
  int cg_max_iterations = 500;
  double cg_tolerance = 1e-12;
  int min_observations_per_cell = 20;  // fewer in a grid cell: reported as extrapolated

  std::string Check() const;
};

struct VignettingFitSummary {
  std::size_t observations = 0;
  int cg_iterations = 0;                  // over all IRLS steps
  double robust_sigma = 0;                // of the scale residuals, last step
  double downweighted = 0;                // fraction of observations with weight < 0.5 at the end
  std::vector<std::string> extrapolated;  // grid cells with too few observations
  double seconds = 0;
};

class VignettingModel {
 public:
  explicit VignettingModel(ThinPlateSpline spline);

  const ThinPlateSpline& spline() const { return spline_; }
  // Normalised attenuation at a pixel, <= 1.
  double Attenuation(double u, double v) const;
  // Per-pixel gain 1 / A, CV_32FC1, computed once per camera.
  const cv::Mat& GainMap() const { return gain_; }
  // out = in * gain, per channel, saturated; 8-bit images of the model's size.
  void Apply(const cv::Mat& in, cv::Mat& out) const;

 private:
  ThinPlateSpline spline_;
  double min_f_ = 1;
  cv::Mat gain_;
  cv::Mat gain_q8_;  // fixed point (8.8), for Apply
};

// The model as JSON: image size, control grid, spline parameters (the free
// coefficients and the affine part) and the control-point coefficients c_i.
// flue::IoError when writing fails; flue::InputError for a malformed file.
void WriteVignettingJson(const std::string& path, const VignettingModel& model);
VignettingModel ReadVignettingJson(const std::string& path);
// The same JSON object as text, and back (`place` names it in errors).
std::string VignettingJsonText(const VignettingModel& model);
VignettingModel VignettingFromJsonText(const std::string& text, const std::string& place);

// The centred crop of an image that drops the darkest corners, scaled from the
// paper's 1920x1200 -> 1775x1100 to the image's size.
cv::Rect CentreCrop(int width, int height);

// Throws flue::InputError for no observations or invalid options.
VignettingModel FitVignetting(int width, int height,
                              const std::vector<VignettingObservation>& observations,
                              const VignettingFitOptions& options,
                              VignettingFitSummary* summary = nullptr);

}  // namespace flue::recon
